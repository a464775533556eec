"""What removes a self-excited raising on a rig, each change verified by a run before it is suggested.

A raising that oscillates while the rod-side load-holding valve meters a resistive load
(:func:`dathc.simulation.oscillation.cause`) is quietened by keeping that valve from metering:
saturated open, it passes the rod side's oil freely and the valve's negative damping is gone. The
candidates, on the rig's counterbalance valves (the rig has one parameter set for both valves, so
each change acts on the cap-side valve too, and that valve meters the lowering):

* the pilot ratio ``kappa`` raised to 8 and to 10 (the opening range ``dp_open`` following it,
  ``kappa x 0.7 MPa``, as a system file's derived default does);
* the main-stage setting ``p_mk`` lowered to 1.3 times the largest tension the load puts on the rod
  side (``-F / C_min`` of the run's load, impacts filtered out by a 1 s running median), when that
  is below the present setting.

Each candidate is simulated on the same rig with the same solver settings; it is **suggested** only
when its raising shows no sustained oscillation (:func:`dathc.simulation.oscillation.detect_oscillation`)
and its lowering verdict (overspeed descent or not) is the rig's. A load-side restrictor is not in the
model, so no run can verify it and it is never suggested. Costs one run per candidate (three). All SI.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from dathc.model.system import SystemParameters
from dathc.simulation.result import SimulationResult

PILOT_RATIOS = (8.0, 10.0)
"""Pilot ratios tried [-]."""
SETTING_FACTOR = 1.3
"""The setting tried, as a multiple of the largest rod-side tension pressure [-]."""
OPENING_PER_RATIO = 0.7e6
"""Pilot rise to full opening of Table 1's valve [Pa]: ``dp_open = kappa x 0.7 MPa``."""


@dataclass(frozen=True)
class Fix:
    """One candidate change and what its run showed.

    Attributes
    ----------
    change : str
        The change in words, with the system-file keys (``counterbalance.kappa = 8 (dp_open 5.6 MPa)``).
    amplitude : float
        Largest amplitude of a sustained raising oscillation in its run [m/s], 0 if none.
    overspeed_descent : bool
        Its run's lowering verdict.
    suggested : bool
        No raising oscillation and the rig's lowering verdict.
    """

    change: str
    amplitude: float
    overspeed_descent: bool
    suggested: bool

    def to_dict(self) -> dict[str, Any]:
        """``{"change", "amplitude", "overspeed_descent", "suggested"}``."""
        return {
            "change": self.change,
            "amplitude": self.amplitude,
            "overspeed_descent": self.overspeed_descent,
            "suggested": self.suggested,
        }


def tension_pressure(sp: SystemParameters, res: SimulationResult) -> float:
    """Largest rod-side pressure the load's tension asks for [Pa]: ``max(-F) / min_k C_k`` with ``F`` the
    run's load after a 1 s running median (the stops' impacts are not the load); 0 without tension."""
    from scipy.ndimage import median_filter

    t, F = res.data["t"], res.data["F"]
    width = max(1, int(round(1.0 / float(t[1] - t[0])))) if t.size > 1 else 1
    pull = float(np.max(-median_filter(F, size=width, mode="nearest")))
    return max(0.0, pull) / float(min(sp.cylinder.stage_areas.annulus))


def candidates(sp: SystemParameters, res: SimulationResult) -> list[tuple[str, SystemParameters]]:
    """The changes tried on ``sp`` (module docstring), each in words with its system."""
    if sp.holding != "counterbalance":
        return []
    cb = sp.counterbalance
    out = []
    for kappa in PILOT_RATIOS:
        dp = kappa * OPENING_PER_RATIO
        text = f"counterbalance.kappa = {kappa:g} (dp_open {dp / 1e6:.1f} MPa)"
        out.append((text, replace(sp, counterbalance=replace(cb, kappa=kappa, dp_open=dp))))
    setting = SETTING_FACTOR * tension_pressure(sp, res)
    if 0.0 < setting < cb.p_mk:
        text = (
            f"counterbalance.p_mk = {setting / 1e6:.1f} MPa ({SETTING_FACTOR:g} x the largest rod-side tension "
            f"pressure, {setting / SETTING_FACTOR / 1e6:.1f} MPa)"
        )
        out.append((text, replace(sp, counterbalance=replace(cb, p_mk=setting))))
    return out


def verify_fixes(
    sp: SystemParameters, res: SimulationResult, run: Callable[[SystemParameters], SimulationResult]
) -> list[Fix]:
    """Each candidate of :func:`candidates` run by ``run`` (the rig's own solver settings) and judged.

    Returns an empty list when the rig's raising shows no sustained oscillation: nothing to fix.
    """
    if not any(o.get("phase") == "raising" for o in res.summary.get("oscillations", ())):
        return []
    verdict = bool(res.summary["overspeed_descent"])
    out = []
    for text, changed in candidates(sp, res):
        after = run(changed)
        amp = max((o["amplitude"] for o in after.summary["oscillations"] if o["phase"] == "raising"), default=0.0)
        descent = bool(after.summary["overspeed_descent"])
        out.append(Fix(text, amp, descent, amp == 0.0 and descent == verdict))
    return out
