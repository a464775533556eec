"""One safety verdict for a rig, and the evidence behind it in words and numbers.

Levels (:data:`LEVELS`), first match wins:

1. **runs away**: the nominal simulation shows an overspeed descent;
2. **at risk**: the Monte Carlo over the declared uncertainties finds faults (the probability with
   its 95 % interval), or nothing proves the rig safe (the constraint fails, the envelope finds a
   state that can float, or the nominal run never erected the beam);
3. **safe by design**: the constraint holds (lambda < -1; C1 < ... < CN for N stages);
4. **safe for this rig**: the constraint fails, the envelope's margin is positive over the whole
   operating range, and the nominal simulation confirms it.

The simulation's verdict comes from the simulation alone; the envelope is computed from the system
alone (:mod:`dathc.model.envelope`); neither is derived from lambda.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from dathc.assess.uncertainty import MonteCarlo
from dathc.model.envelope import Envelope, start_thresholds
from dathc.model.system import SystemParameters

LEVELS = ("safe by design", "safe for this rig", "at risk", "runs away")
SAFE_LEVELS = LEVELS[:2]


@dataclass(frozen=True)
class Constraint:
    """The design constraint of the diameters.

    Attributes
    ----------
    meets : bool
        lambda < -1 (two stages) or C1 < ... < CN.
    lam : float or None
        lambda (two stages), else None.
    margins : tuple of float
        ``C_(k+1) - C_k`` for each adjacent pair [m^2] (``S4 - S2`` for two stages).
    """

    meets: bool
    lam: float | None
    margins: tuple[float, ...]


def constraint_of(sp: SystemParameters) -> Constraint:
    """The constraint's evidence for the rig's diameters."""
    from dathc.model.constraint import check
    from dathc.model.nstage import check_stages

    d = tuple(float(x) for x in sp.cylinder.diameters)
    ann = [float(c) for c in sp.cylinder.stage_areas.annulus]
    margins = tuple(ann[k + 1] - ann[k] for k in range(len(ann) - 1))
    if len(d) == 4:
        r = check(*d)
        return Constraint(bool(r.meets_constraint), float(r.lam), margins)
    return Constraint(bool(check_stages(list(d)).meets_constraint), None, margins)


@dataclass(frozen=True)
class Assessment:
    """A rig's verdict and its evidence.

    Attributes
    ----------
    level : str
        One of :data:`LEVELS`.
    why : str
        The headline's reason in one sentence.
    constraint : Constraint
    envelope : Envelope
    thresholds : tuple of float
        Cap pressure below which each stage starts to retract at the top [Pa]
        (:func:`dathc.model.envelope.start_thresholds`).
    nominal : dict
        The nominal run's summary (SI).
    monte_carlo : MonteCarlo or None
        None when no samples were asked for.
    """

    level: str
    why: str
    constraint: Constraint
    envelope: Envelope
    thresholds: tuple[float, ...]
    nominal: dict[str, Any]
    monte_carlo: MonteCarlo | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def safe(self) -> bool:
        """The level is one of the two safe ones."""
        return self.level in SAFE_LEVELS


def level_of(meets: bool, envelope: Envelope, nominal: Mapping[str, Any], mc: MonteCarlo | None) -> tuple[str, str]:
    """The level and its one-sentence reason (module docstring for the rules)."""
    if nominal.get("overspeed_descent"):
        onset = nominal.get("onset_time")
        at = f" at {onset:.2f} s" if isinstance(onset, int | float) else ""
        return "runs away", f"the nominal simulation shows an overspeed descent{at}"
    if mc is not None and mc.faults:
        return "at risk", (
            f"{mc.faults} of {mc.erected} erected Monte Carlo runs ran away "
            f"(p = {100 * mc.probability:.1f} %, 95 % interval {100 * mc.low:.1f}-{100 * mc.high:.1f} %)"
        )
    if not nominal.get("erected"):
        return "at risk", "the nominal simulation never erected the beam, so its descent was not tested"
    if meets:
        return "safe by design", "the constraint holds: no floating state can carry the load"
    if envelope.cannot_float:
        return "safe for this rig", (
            "the constraint fails, but on this rig no stage can leave its seat during the retraction "
            f"(envelope margin {envelope.margin / 1e3:+.1f} kN) and the nominal simulation confirms it"
        )
    return "at risk", (
        "the constraint fails and the envelope finds a seat that can open during the retraction "
        f"(margin {envelope.margin / 1e3:+.1f} kN), although the nominal simulation did not run away"
    )


def assess(
    sp: SystemParameters, nominal: Mapping[str, Any], mc: MonteCarlo | None = None, envelope: Envelope | None = None
) -> Assessment:
    """The assessment of a rig from its system, its nominal run's summary and a Monte Carlo."""
    from dathc.model.envelope import envelope as compute

    env = envelope if envelope is not None else compute(sp)
    con = constraint_of(sp)
    level, why = level_of(con.meets, env, nominal, mc)
    thr = tuple(float(x) for x in start_thresholds(sp))
    return Assessment(level, why, con, env, thr, dict(nominal), mc)


def _num(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def to_dict(a: Assessment) -> dict[str, Any]:
    """Everything of an assessment as JSON-ready SI values."""
    env: dict[str, Any] = {"margin": _num(a.envelope.margin), "cannot_float": a.envelope.cannot_float}
    for phase, w in a.envelope.worst.items():
        env[phase] = None if w is None else {k: _num(v) for k, v in w.__dict__.items()}
    mc = None
    if a.monte_carlo is not None:
        m = a.monte_carlo
        mc = {k: _num(v) for k, v in m.__dict__.items()}
        mc["factors"] = list(m.factors)
        mc["probability"] = _num(m.probability)
    nominal = {k: v for k, v in a.nominal.items() if k not in ("intervals",)}
    return {
        "level": a.level,
        "safe": a.safe,
        "why": a.why,
        "constraint": {"meets": a.constraint.meets, "lambda": a.constraint.lam, "margins": list(a.constraint.margins)},
        "envelope": env,
        "start_thresholds": list(a.thresholds),
        "nominal": nominal,
        "monte_carlo": mc,
    }
