"""Overspeed-descent detector: judges a run from its simulated motion alone.

It never looks at lambda. Two signatures of uncommanded motion are checked while the
PDCV commands retraction (``u < 0``):

1. **Stage-1 reversal** — stage 1 moves outward, against the command, by more than
   ``reversal_distance`` from the lowest position it had reached in the retraction.
   (An end-stop impact makes it rebound by well under a millimetre; that does not count.)
2. **Flow excess** — the cylinder shortens faster than the oil entering port 2 can make it in
   any normal sequence. In a normal retraction either stage 2 moves alone (``-v2 = q2/S4``) or
   stage 1 carries the nested stage 2 (``-v2 = q2/S2``), so ``-v2 <= q2 / min(S2, S4)``; a
   shortening speed above ``excess_ratio`` times that bound, and above ``min_speed``, means the
   load, not the pump, drives the descent. A healthy stage-2-alone retraction is several times
   faster than a both-stages one; this bound accounts for that, a bare speed ratio would not.

A run shows overspeed descent when either signature holds for at least ``min_duration``
while the beam descends. The onset is the first sample of the first such interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray


@dataclass(frozen=True)
class DetectorSettings:
    """Thresholds of the detector (one set for every run).

    Attributes
    ----------
    reversal_distance : float
        Outward travel of stage 1 during retraction that counts as reversal [m]. Chosen: 5 mm, ten
        times the rebound of an end-stop impact seen in healthy runs (< 0.5 mm).
    excess_ratio : float
        Factor on the normal-sequence speed bound ``q2 / min(S2, S4)`` [-]. Chosen: 1.5, room for
        decompression of the rod-side volume.
    min_speed : float
        Shortening speed below which no flow excess is flagged [m/s]. Chosen: 0.01, below any
        commanded retraction speed.
    min_duration : float
        Shortest interval that counts [s]. Chosen: 0.1, ten output samples.
    upright_tolerance : float
        The beam counts as erected within this angle of the upright stop [rad]. Chosen: 0.5 deg.
    """

    reversal_distance: float = 5e-3
    excess_ratio: float = 1.5
    min_speed: float = 0.01
    min_duration: float = 0.1
    upright_tolerance: float = math.radians(0.5)


def _intervals(mask: NDArray[np.bool_], t: NDArray[np.float64], min_duration: float) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    if not mask.any():
        return out
    d = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts, ends = np.where(d == 1)[0], np.where(d == -1)[0] - 1
    for s, e in zip(starts, ends, strict=True):
        if t[e] - t[s] >= min_duration - 1e-12:
            out.append((float(t[s]), float(t[e])))
    return out


def detect(
    data: dict[str, NDArray[np.float64]],
    S2: float,
    S4: float,
    phi_max: float,
    settings: DetectorSettings | None = None,
) -> dict[str, Any]:
    """Judge one run.

    Parameters
    ----------
    data : dict
        Time series with at least ``t, x1, v2, u, q2, phi`` (SI).
    S2, S4 : float
        Stage-1 and stage-2 annulus areas [m^2] (geometry only).
    phi_max : float
        Upright stop [rad].

    Returns
    -------
    dict
        ``erected``, ``max_angle_deg``, ``overspeed_descent``, ``onset_time``, ``stage1_reversal``,
        ``stage1_reversal_distance`` [m], ``stage1_reversal_start`` [s, when stage 1 began to move
        against the command], ``flow_excess``, ``peak_retraction_speed``,
        ``steady_retraction_speed`` [m/s, positive], ``retract_start`` [s], ``intervals``.
    """
    s = settings or DetectorSettings()
    t, x1, v2, u, q2, phi = data["t"], data["x1"], data["v2"], data["u"], data["q2"], data["phi"]
    retract = u < 0.0
    extend_phase = ~retract & (t < (t[retract][0] if retract.any() else np.inf))
    max_phi = float(np.max(phi[extend_phase])) if extend_phase.any() else float(np.max(phi))
    erected = max_phi >= phi_max - s.upright_tolerance
    out: dict[str, Any] = {
        "erected": bool(erected),
        "max_angle_deg": math.degrees(max_phi),
        "overspeed_descent": False,
        "onset_time": None,
        "stage1_reversal": False,
        "stage1_reversal_distance": 0.0,
        "stage1_reversal_start": None,
        "flow_excess": False,
        "peak_retraction_speed": 0.0,
        "steady_retraction_speed": 0.0,
        "retract_start": float(t[retract][0]) if retract.any() else None,
        "intervals": [],
    }
    if not retract.any():
        return out
    idx = np.where(retract)[0]
    tr, x1r, v2r = t[idx], x1[idx], v2[idx]
    rise = x1r - np.minimum.accumulate(x1r)
    out["stage1_reversal_distance"] = float(rise.max())
    descending = v2r < -1e-3
    reversal = (rise > s.reversal_distance) & descending
    bound = np.maximum(q2[idx], 0.0) / min(S2, S4)
    excess = (-v2r > s.excess_ratio * bound) & (-v2r > s.min_speed)
    rev_iv = _intervals(reversal, tr, s.min_duration)
    exc_iv = _intervals(excess, tr, s.min_duration)
    out["stage1_reversal"] = bool(rev_iv)
    if rev_iv:
        # when stage 1 left its lowest position, for the first reversal that counts
        k = int(np.searchsorted(tr, rev_iv[0][0]))
        j = k - int(np.argmax((rise[: k + 1] == 0.0)[::-1]))
        out["stage1_reversal_start"] = float(tr[j])
    out["flow_excess"] = bool(exc_iv)
    intervals = sorted(rev_iv + exc_iv)
    out["intervals"] = [list(iv) for iv in intervals]
    if intervals:
        out["overspeed_descent"] = True
        out["onset_time"] = intervals[0][0]
    speed = -v2r
    out["peak_retraction_speed"] = float(max(0.0, speed.max()))
    moving = speed > 1e-3
    out["steady_retraction_speed"] = float(np.median(speed[moving])) if moving.any() else 0.0
    return out
