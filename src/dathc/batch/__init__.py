"""The one batch engine: every batch of runs in dathc goes through :func:`run_pool`.

A layer between :mod:`dathc.io` and its users (:mod:`dathc.paper`, :mod:`dathc.design`,
:mod:`dathc.sweep`, :mod:`dathc.assess`, the report and the CLI): the sweep engine's local
executor (:func:`dathc.sweep.execute.run_local`), the paper's study (:func:`dathc.paper.study`),
``dathc reproduce``, ``dathc design --verify``, the report's figures and, through the sweep
engine, ``dathc assess`` (its Monte Carlo and its proof) all submit their work to it, so every
pool's workers die with their parent and stop at once on Ctrl-C (:mod:`dathc.children`).
:mod:`~dathc.batch.journal` is the one resumable journal (JSON lines, a torn last line ignored).

The web server's pool (:mod:`dathc.web.pool`) is the one pool apart: it is a long-lived, supervised
pool that serves requests one at a time, restarts a dead worker and bounds a queue, not a batch.
"""

from __future__ import annotations

from dathc.batch.executor import Getter, OnDone, pool_map, run_pool

__all__ = ["Getter", "OnDone", "pool_map", "run_pool"]
