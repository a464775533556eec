"""The web checker's limits: what one request may ask of the server (sizes, times, samples, queue).

Every limit is checked before any simulation starts, so no request can exhaust the server's memory
or keep a worker busy for long; a request beyond a limit gets 422 (or 413 for a body beyond
:data:`MAX_BODY`) naming the field and the limit.
"""

from __future__ import annotations

MAX_BODY = 256 * 1024
"""Largest request body read [bytes]; a longer body is answered 413 before it is parsed."""

MAX_SYSTEM_TEXT = 64 * 1024
"""Longest system or requirements file accepted in a request [characters] (``dathc init`` writes about 9000)."""

MAX_DIAMETERS = 64
"""Most items read from a ``diameters`` list (the rule itself, 4 to 12, is the library's)."""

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

RESULT_KEPT = 600.0
"""Every finished job (done or failed) stays readable at least this long after it finished [s],
read or not: the server answers new work 503 rather than drop an unread result sooner."""

READ_GRACE = 120.0
"""A job whose result was read may be dropped for room this long after the first read [s] (the
page's downloads follow the read)."""

JOB_TTL = 3600.0
"""Seconds a finished job is kept at most [s]."""

RESULTS_BYTES = 256 * 1024 * 1024
"""Memory the server keeps for results, their runs and their downloads, the jobs waiting or running
included (an estimate from their samples until they finish) [bytes]: past it, new work gets 503."""

JOBS_MAX = 1000
"""Most jobs kept at once (finished, waiting and running)."""

MAX_JSON_DEPTH = 32
"""Deepest nesting of arrays and objects read in a request body (a request needs 3)."""

MAX_INT_DIGITS = 100
"""Most digits of an integer in a request body (a diameter in mm has 4)."""

HEADER_TIMEOUT = 10.0
"""Seconds a connection may take to send a request's headers (from its opening, or from the end of
the previous response); then it is closed (slow clients, slowloris) [s]."""

BODY_TIMEOUT = 30.0
"""Seconds a request may take to send its body (at most :data:`MAX_BODY` bytes); then 408 [s]."""

MAX_CONNECTIONS = 1000
"""Open connections at most (``dathc serve --max-connections``; fewer where the process may open
fewer files): one more closes the oldest connection still waiting for its headers, or is refused."""

TASK_GRACE = 60.0
"""Seconds a worker may run past a task's budget (:data:`MAX_WALL_TIME` for a simulation) before it
is killed and replaced [s]: a worker that hangs never holds its place for good."""
