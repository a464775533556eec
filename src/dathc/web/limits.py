"""The web checker's limits: what one request may ask of the server (sizes, times, samples, queue).

Every limit is checked before any simulation starts, so no request can exhaust the server's memory
or keep a worker busy for long; a request beyond a limit gets 422 (or 413 for a body beyond
:data:`MAX_BODY`) naming the field and the limit.
"""

from __future__ import annotations

from dathc.model.nstage import STAGES_MAX

MAX_BODY = 256 * 1024
"""Largest request body read [bytes]; a longer body is answered 413 before it is parsed."""

MAX_SYSTEM_TEXT = 64 * 1024
"""Longest system or requirements file accepted in a request [characters] (``dathc init`` writes about 9000)."""

MAX_DIAMETERS = 64
"""Most items read from a ``diameters`` list (the rule itself, 4 to 12, is the library's)."""

MAX_STAGES = STAGES_MAX
"""Most stages of a cylinder: 6, as everywhere in dathc."""

T_END_MAX = 600.0
"""Longest simulated time of one run [s] (the paper's runs take 100 s, the three-stage rig 200 s)."""

MAX_SAMPLES = 60_001
"""Most output samples of one run: 600 s at the default 10 ms (about 10 MB of time series)."""

MAX_WALL_TIME = 60.0
"""Wall-time budget of one simulation in a worker [s]; the paper's runs take well under a second."""

PLOT_POINTS = 1500
"""About how many samples of each curve the page gets (each column's extremes are always kept)."""

DEFAULT_WORKERS = 2
"""Worker processes of ``dathc serve`` unless ``--workers`` says otherwise."""

DEFAULT_QUEUE = 8
"""Jobs that may wait for a free worker (beyond the running ones) before the API answers 503."""

JOBS_KEPT = 16
"""Finished jobs whose results are kept for the page and its downloads (the oldest go first)."""

JOB_TTL = 3600.0
"""Seconds a finished job is kept at most [s]."""
