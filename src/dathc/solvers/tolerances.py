"""The integrator's tolerance and sampling limits, declared where reading a system file or printing
help does not load the solver (numba, SUNDIALS, scipy); :mod:`dathc.solvers.driver` uses them.
"""

from __future__ import annotations

__all__ = ["BYTES_PER_SAMPLE", "DEFAULT_DT_OUT", "DEFAULT_RTOL", "MAX_SAMPLES", "RTOL_MAX", "RTOL_MIN"]

DEFAULT_RTOL = 1e-8
"""Default relative tolerance, safely inside the converged range: over the 48 runs of the study the
largest change of x2(t) against rtol 1e-9 is 0.005 mm at 1e-8, 0.09 mm at 1e-7 and 0.9 mm at 1e-6."""

RTOL_MIN = 1e-10
"""Tightest relative tolerance accepted [-] (tighter only costs time: rounding dominates)."""

RTOL_MAX = 1e-6
"""Loosest relative tolerance accepted [-]: the end of the converged range of the convergence sweep
in ``docs/solver.md`` (worst max |dx2| 0.87 mm over the 48 runs, no verdict changed); looser
tolerances flip verdicts (25 of 48 at 1e-2, 9 at 1e-3)."""

MAX_SAMPLES = 1_000_000
"""Most output samples of one run: 10 000 s at the default 10 ms. A result holds 25 time-series
columns of 8 bytes per sample (:data:`BYTES_PER_SAMPLE`, 200 MB at the limit); a longer run needs a
longer ``dt_out`` (up to 0.01 s) or a shorter ``t_end``."""

BYTES_PER_SAMPLE = 25 * 8
"""Memory of one output sample in a :class:`~dathc.simulation.result.SimulationResult` [bytes]."""

DEFAULT_DT_OUT = 0.01
"""Default output sampling [s]."""
