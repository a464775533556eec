"""The envelope's margin band from the proof: derived on the training sample, checked on the held-out one.

:func:`derive_band` is the rule that gives :data:`dathc.model.envelope_band.MARGIN_BAND` from a two-stage
training sample (``dathc assess --proof``, the sample ``main``); :func:`banded` is the envelope's confusion
with the band (three calls: cannot float, marginal, may float) against the simulation. The margins are
pressures (:func:`dathc.model.envelope_band.pressure_margin`). docs/constraint.md section 11.7.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray


def pressure_margins(frame: Any) -> NDArray[np.float64] | None:
    """The envelope's margins of a two-stage sample's rows as pressures [Pa]
    (:func:`dathc.model.envelope_band.pressure_margin`: for two stages the worst seat is stage 2's, in the
    bore d3); None for a sample of N >= 3 stages."""
    if "cylinder.d3" not in frame.columns:
        return None
    bore = math.pi / 4 * frame["cylinder.d3"].to_numpy(dtype=float) ** 2
    return np.asarray(frame["envelope_margin"].to_numpy(dtype=float) / bore, dtype=float)


@dataclass(frozen=True)
class Banded:
    """The envelope with its margin band against the simulation: three calls by two outcomes.

    ``safe_*``: margin at or above the band ("cannot float"), ``marginal_*``: between zero and the band
    (decided by simulation), ``unsafe_*``: zero or below ("may float"); ``*_safe`` / ``*_fault``: the
    simulation finds it safe / with an overspeed descent. ``band`` [Pa].
    """

    band: float
    safe_safe: int
    safe_fault: int
    marginal_safe: int
    marginal_fault: int
    unsafe_safe: int
    unsafe_fault: int

    @property
    def total(self) -> int:
        """Runs compared."""
        return (
            self.safe_safe
            + self.safe_fault
            + self.marginal_safe
            + self.marginal_fault
            + self.unsafe_safe
            + (self.unsafe_fault)
        )


def banded(
    margin_pressure: Sequence[float] | NDArray[np.float64],
    fault: Sequence[bool] | NDArray[np.bool_],
    band: float | None = None,
) -> Banded:
    """The banded confusion of pressure margins [Pa] against the simulation's faults."""
    from dathc.model.envelope_band import MARGIN_BAND

    b = MARGIN_BAND if band is None else float(band)
    m, f = np.asarray(margin_pressure, dtype=float), np.asarray(fault, dtype=bool)
    safe, unsafe = m >= b, ~(m > 0.0)
    marginal = ~safe & ~unsafe
    counts = (
        [int(np.sum(c & ~f)) for c in (safe, marginal, unsafe)],
        [int(np.sum(c & f)) for c in (safe, marginal, unsafe)],
    )
    (ss, ms, us), (sf, mf, uf) = counts
    return Banded(b, ss, sf, ms, mf, us, uf)


BAND_HEADROOM = 1.5
"""The band is this many times the training sample's largest false "safe" pressure margin: that is a sample
maximum, and the rigs an engineer brings are not the training's (fixed before any held-out sample ran)."""
BAND_STEP = 0.1e6
"""The band is rounded up to a multiple of this [Pa]."""


def derive_band(frame: Any) -> dict[str, float]:
    """The margin band [Pa] a two-stage training sample's results give (:data:`BAND_HEADROOM`,
    :data:`BAND_STEP`): ``band``, ``largest`` (the largest pressure margin of a run the envelope calls safe
    that ran away [Pa]; 0 when none) and ``false_safe`` (their count).

    Raises
    ------
    ValueError
        A sample of N >= 3 stages (its store does not say which seat is the worst).
    """
    ok = frame[(frame["status"] == "ok") & frame["erected"].astype(bool) & frame["envelope_margin"].notna()]
    pm = pressure_margins(ok)
    if pm is None:
        raise ValueError("derive_band: a two-stage sample is needed (the cylinder.d3 column)")
    fault = ok["overspeed_descent"].astype(bool).to_numpy()
    wrong = pm[(pm > 0.0) & fault]
    largest = float(wrong.max()) if wrong.size else 0.0
    band = max(1, math.ceil(BAND_HEADROOM * largest / BAND_STEP - 1e-9)) * BAND_STEP
    return {"band": float(band), "largest": largest, "false_safe": float(wrong.size)}


def summary_line(label: str, result: dict[str, Any]) -> str:
    """One line per sample for ``assess --proof``: the envelope with no band, and with it (two stages)."""
    env, lam = result["envelope"], result["lambda"]
    line = (
        f"{label}: {env.total} erected runs, {result['faults']} ran away; lambda < -1 false safe {lam.safe_fault}, "
        f"false unsafe {lam.unsafe_safe}; envelope false safe {env.safe_fault}, false unsafe {env.unsafe_safe}"
    )
    b = result.get("banded")
    if b is not None:
        line += (
            f"; with its band {b.band / 1e6:.2f} MPa: false safe {b.safe_fault}, marginal {b.marginal_safe} safe + "
            f"{b.marginal_fault} ran away (decided by simulation), false unsafe {b.unsafe_safe}"
        )
    return line


def band_line(frame: Any) -> str:
    """What the training sample gives for the band, beside the declared one."""
    from dathc.model.envelope_band import MARGIN_BAND

    d = derive_band(frame)
    same = "the declared band" if math.isclose(d["band"], MARGIN_BAND) else f"declared: {MARGIN_BAND / 1e6:.2f} MPa"
    return (
        f"band from this training sample: {d['band'] / 1e6:.2f} MPa ({BAND_HEADROOM:g} x the largest false safe "
        f"{d['largest'] / 1e6:.3f} MPa of {d['false_safe']:.0f}; {same}, dathc.model.envelope_band)"
    )
