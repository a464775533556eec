"""The web checker (``dathc serve``): a page and a JSON API for checking a design and watching its rig.

:mod:`dathc.web.app` builds the FastAPI application (``create_app``); :mod:`dathc.web.inputs` turns
requests into library calls with the CLI's one-line messages; :mod:`dathc.web.views` makes the
answers; :mod:`dathc.web.pool` runs simulations in a bounded pool of worker processes
(:mod:`dathc.web.worker`); :mod:`dathc.web.server` bounds connections and the time to send headers;
:mod:`dathc.web.limits` holds every limit a request meets. The page and
its scripts are in ``static/``; its charts use plotly.min.js from the installed ``plotly`` package,
so nothing is loaded from outside the server. See ``docs/web.md``.
"""
