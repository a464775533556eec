"""What two runs of one rig must share when the solver's tolerance changes: the quantities that converge.

A run whose raising holds a limit cycle (the counterbalance valve as built, docs/model.md) does not
converge point by point: the cycle's phase drifts with the step sizes, so x2(t) differs by up to its
amplitude. Its verdicts, onset, peak lowering speed and the cycle's amplitude converge; those are
compared here (issue 20).
"""

from __future__ import annotations

from typing import Any

import numpy as np

VERDICTS = ("erected", "overspeed_descent", "stage_reversal", "flow_excess", "reversal_stage")
"""The summary's verdicts, which must be equal."""
ONSET_TOLERANCE = 0.05
"""Onset times agree within 50 ms [s] (five output samples)."""
PEAK_TOLERANCE = 0.01
"""Peak lowering speeds agree within 1 % [-]."""
AMPLITUDE_TOLERANCE = 0.10
"""The raising's peak-to-peak speed (the limit cycle's amplitude) agrees within 10 % [-]; rtol ten times
tighter moved it by at most 6 % on the 48 paper runs."""
MEAN_TOLERANCE = 1e-3
"""The motion averaged over one second (the cycle's phase averaged out) agrees within 1 mm [m]: where the
cycle meets a stage's end stop its phase still shifts the moment the next stage starts (0.4 mm seen
between CVODE and LSODA on case 8, F1; the cycle itself is about 2 mm peak to peak in position)."""


def raising_amplitude(res: Any, start: float = 5.0, end: float = 45.0) -> float:
    """Peak-to-peak speed of the innermost stage between ``start`` and ``end`` of the raising [m/s]."""
    d = res.data
    n = sum(1 for k in d if k.startswith("x") and k[1:].isdigit())
    m = (d["t"] > start) & (d["t"] < end)
    v = d[f"v{n}"][m]
    return float(v.max() - v.min())


def mean_motion(x: np.ndarray, samples: int = 100) -> np.ndarray:
    """``x`` averaged over a sliding window of ``samples`` output samples (1 s at 10 ms)."""
    return np.convolve(x, np.ones(samples) / samples, mode="valid")


def converged(a: Any, b: Any) -> list[str]:
    """What differs between runs ``a`` and ``b`` beyond the tolerances above (empty: converged)."""
    sa, sb = a.summary, b.summary
    out = [f"{k}: {sa[k]} vs {sb[k]}" for k in VERDICTS if sa.get(k) != sb.get(k)]
    oa, ob = sa["onset_time"], sb["onset_time"]
    if (oa is None) != (ob is None) or (oa is not None and abs(oa - ob) > ONSET_TOLERANCE):
        out.append(f"onset {oa} vs {ob}")
    va, vb = sa["peak_retraction_speed"], sb["peak_retraction_speed"]
    if abs(va - vb) > PEAK_TOLERANCE * max(va, vb):
        out.append(f"peak lowering speed {va:.4f} vs {vb:.4f} m/s")
    ra, rb = raising_amplitude(a), raising_amplitude(b)
    if abs(ra - rb) > AMPLITUDE_TOLERANCE * max(ra, rb, 1e-3):
        out.append(f"raising peak-to-peak speed {ra * 1e3:.1f} vs {rb * 1e3:.1f} mm/s")
    return out
