"""The envelope rule of the design screen: ``[constraint] overspeed = "envelope"``.

With the default ``overspeed = "constraint"`` a design must meet lambda < lambda_max and the annulus
margin (the paper's constraint). With ``"envelope"`` those two are shown but no longer required;
instead the **float** check asks the envelope criterion (docs/constraint.md §11) on the rig the
requirements describe (:func:`dathc.design.verify.rig`): no stage may leave its seat at any angle of
the retraction, with the envelope's margin band (:mod:`dathc.model.envelope_band`). A design whose
margin, as a pressure on its seat's bore, is at or above the band passes; one at zero or below fails;
one in the band (above zero, below the band) is **marginal**: the envelope cannot decide it (the start
of the lowering can unseat a stage the steady margin holds), so it is simulated on the requirements'
rig and passes only if that run erects the beam and lowers it without an overspeed descent
(docs/design.md). The criterion takes about 20 ms a design, so it is evaluated only for the
candidates that pass every other check; the rest show NaN ("not evaluated") and fail on another check
anyway. Two stages only.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from dathc.design.margins import CheckSpec, passes

if TYPE_CHECKING:
    from dathc.design.requirements import Requirements
    from dathc.design.screening import Screen

FLOAT = CheckSpec(
    "float",
    "overspeed",
    "envelope criterion on the requirements' rig (docs/constraint.md section 11): the retraction's smallest "
    "contact force over its seat's bore at or above the margin band; in the band, the simulation decides; "
    "margin: that pressure / band - 1 (0 for a marginal design its simulation passed)",
)
ADVISORY = ("lambda", "annulus")
"""The constraint's checks, shown but not required under the envelope rule."""

SIMULATED = {1.0: "passed", 0.0: "failed"}
"""``float_simulated``: the simulation of a marginal design (1 passed, 0 failed: ran away, did not erect or
the run failed; NaN: not marginal, or not simulated)."""

MARGINAL_WALL_TIME = 120.0
"""Wall-time budget of the simulation of one marginal design [s] (a run takes about a second)."""


def with_envelope(req: Requirements, s: Screen, simulate_marginal: bool = True) -> Screen:
    """The screen under the envelope rule: the constraint's checks dropped, the float check added.

    Columns added: ``float_force`` (the retraction's smallest contact force [N]), ``float_pressure``
    (it over its seat's bore [Pa]), ``float_simulated`` (:data:`SIMULATED`) and ``margin_float``.
    With ``simulate_marginal`` (the default) every marginal design that passes the other checks is
    simulated on the requirements' rig, in parallel; without, a marginal design fails the check.
    """
    from dathc.design.verify import rig
    from dathc.model.envelope import envelope
    from dathc.model.envelope_band import MARGIN_BAND, pressure_margin

    checks = tuple(c for c in s.checks if c.name not in ADVISORY) + (FLOAT,)
    cols = dict(s.columns)
    ok = np.ones(len(s), dtype=bool)
    for c in checks[:-1]:
        ok &= passes(c, cols[f"margin_{c.name}"])
    force, pressure, simulated = (np.full(len(s), np.nan) for _ in range(3))
    for i in np.flatnonzero(ok):
        sp = rig(req, *(float(cols[k][i]) for k in ("d1", "d2", "d3", "d4")))
        env = envelope(sp)
        force[i], pressure[i] = env.margin, pressure_margin(env, sp)
    margin = pressure / MARGIN_BAND - 1.0
    marginal = np.flatnonzero((pressure > 0.0) & (pressure < MARGIN_BAND))
    if simulate_marginal and marginal.size:
        simulated[marginal] = simulate_designs(
            req, [tuple(float(cols[k][i]) for k in ("d1", "d2", "d3", "d4")) for i in marginal]
        )
        margin[marginal[simulated[marginal] == 1.0]] = 0.0  # passes: decided by its simulation
    cols["float_force"], cols["float_pressure"], cols["float_simulated"] = force, pressure, simulated
    cols["margin_float"] = margin
    return replace(s, columns=cols, checks=checks)


def simulate_designs(req: Requirements, designs: list[tuple[float, ...]], workers: int | None = None) -> np.ndarray:
    """Simulate designs on the requirements' rig (:func:`dathc.design.verify.rig`), in parallel: 1.0 where
    the beam erects and lowers without an overspeed descent, else 0.0 (a failed run too)."""
    from dathc.batch import pool_map
    from dathc.design.verify import _simulate_task, rig

    n = workers or max(1, min(len(designs), os.cpu_count() or 1))
    results = pool_map(_simulate_task, [(rig(req, *d), MARGINAL_WALL_TIME) for d in designs], n)
    return np.array([1.0 if r.get("erected") and r.get("overspeed_descent") is False else 0.0 for r in results])
