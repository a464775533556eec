"""``--verify K``: simulate the screen's top designs with the full model, in parallel.

Each design is simulated on the rig the requirements describe (:func:`rig`), not on the paper's:
strokes, pump, relief pressure, beam and erecting time come from the requirements file, every
other value from the paper's rig (``docs/parameters.md``). For N >= 3 stages the cylinder has the
requirements' N strokes and the stage masses of the screen's steel estimate
(:func:`dathc.design.stages.stage_masses`). The verdict is the simulation's
(:func:`dathc.simulation.simulate`: ``erected`` and ``overspeed_descent``, from the motion alone).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from dathc.batch import pool_map
from dathc.design.requirements import Requirements
from dathc.design.screening import DesignVerdict
from dathc.design.stages import stage_masses
from dathc.errors import DesignError
from dathc.model.components.beam import cylinder_length, geometry
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.components.pump import PumpParameters
from dathc.model.components.supply import SupplyParameters
from dathc.model.system import CommandProfile, SystemParameters
from dathc.simulation import simulate
from dathc.simulation.summary import RunSummary

PAPER_COMMAND = CommandProfile()
"""The paper's scenario (§4.1): extend at +100 % to 50 s, retract at -20 % to 100 s."""


def command(req: Requirements) -> CommandProfile:
    """The PDCV command of the verification run [s, -].

    Extend at +100 % for ``times.erect_max`` (the time the requirements allow for erecting: a design
    still rising then fails them), then retract at the paper's -20 % for the paper's 50 s
    (the requirements' ``lowering_flow`` is a flow, not a valve command, so the paper's command
    amplitude is kept).
    """
    t_up = req.times.erect_max
    u_ext, u_ret = PAPER_COMMAND.values[0], PAPER_COMMAND.values[-1]
    t_ret = PAPER_COMMAND.times[-1] - PAPER_COMMAND.times[1]
    return CommandProfile(times=(0.0, t_up, t_up, t_up + t_ret), values=(u_ext, u_ext, u_ret, u_ret))


def stage_cylinder(req: Requirements, diameters: Sequence[float]) -> CylinderParameters:
    """The N-stage cylinder of the verification rig: the diameters [m], the requirements' strokes
    [m] and the steel mass of each stage [kg] (:func:`dathc.design.stages.stage_masses`, tube or
    rod as long as the closed length L(0)); friction, end stops and dead volumes: the defaults of
    :class:`~dathc.model.components.cylinder.CylinderParameters` (``docs/parameters.md``)."""
    g = geometry(req.beam_parameters())
    L0 = float(cylinder_length(0.0, g.l1, g.l2, g.alpha))
    masses = tuple(float(m) for m in stage_masses(diameters, L0, req.material.density))
    return CylinderParameters(diameters=tuple(diameters), strokes=req.strokes, masses=masses)


def rig(req: Requirements, *diameters: float) -> SystemParameters:
    """The erecting system the requirements describe, with the cylinder ``d1 > d2 > ... > d2N`` [m].

    For N >= 3 stages the cylinder is :func:`stage_cylinder` (the requirements' strokes, the stage
    masses of the steel estimate); everything else as for two stages, below.

    Field by field (everything not listed takes the paper's rig, ``docs/parameters.md``):

    * ``cylinder``: the diameters ``d1``-``d4``; ``x1max = stroke.x1max``, ``x12max = stroke.x12max``
      [m] (Table 1 in the shipped example). Masses, seal friction and end stops: the paper's rig
      (``force.efficiency`` enters the screen's force checks only; the simulation has its own
      seal friction, Eqs. 27-28).
    * ``beam``: hinges ``x_o1 .. y_g`` [m], weight ``G`` [N] and upright stop ``phi_max`` [rad] of
      ``[beam]`` (Table 2 in the example); moment of inertia and stop contacts: the paper's rig.
    * ``pump``: ``displacement`` [m^3/rev], ``speed`` [rev/s] and ``volumetric_efficiency`` [-] of
      ``[pump]``; the rated pressure, where that efficiency holds, is the relief setting
      ``force.max_pressure`` (the paper's rig does the same with its 21 MPa).
    * ``supply``: relief cracking pressure ``p_k3 = force.max_pressure`` [Pa]; check valve, relief
      gradient and volume: the paper's rig.
    * ``pdcv``, ``counterbalance``, ``fluid``: the paper's rig (counterbalance setting 21 MPa).
    * ``command``: :func:`command` (extend for ``times.erect_max``, then the paper's retraction).

    Raises
    ------
    DesignError
        When the diameters or the requirements make no valid rig (naming the field).
    """
    pump = PumpParameters(
        displacement=req.pump.displacement,
        speed=req.pump.speed,
        volumetric_efficiency=req.pump.volumetric_efficiency,
        rated_pressure=req.force.max_pressure,
    )
    if len(diameters) != 2 * req.n_stages:
        raise DesignError(
            f"diameters: expected {2 * req.n_stages} (d1 .. d{2 * req.n_stages}) for stages = {req.n_stages}, "
            f"got {len(diameters)}"
        )
    if req.n_stages == 2:  # the paper's rig has stage masses (its defaults); N >= 3: the steel estimate
        cylinder = CylinderParameters(diameters=tuple(diameters), strokes=req.strokes)
    else:
        cylinder = stage_cylinder(req, diameters)
    return SystemParameters(
        cylinder=cylinder,
        beam=req.beam_parameters(),
        pump=pump,
        supply=SupplyParameters(p_k3=req.force.max_pressure),
        command=command(req),
    )


def describe(req: Requirements) -> str:
    """One line saying what ``--verify`` simulates, in engineering units.

    ``simulated the requirements' rig: strokes 911 + 848 mm, pump 45 mL x 1500 rpm, relief 21 MPa,
    beam G = 58.4 kN, extend command 60 s (times.erect_max); other values: the paper's rig
    (docs/parameters.md)``; for N >= 3 stages ``3 stages, strokes 650 + 650 + 650 mm, stage masses
    of the screen's steel estimate (docs/design.md)`` in place of the strokes.
    """
    pu = req.pump
    eta = "" if pu.volumetric_efficiency == 1.0 else f" at eta_v {pu.volumetric_efficiency:g}"
    strokes = " + ".join(f"{s * 1e3:.0f}" for s in req.strokes)
    cylinder = f"strokes {strokes} mm"
    if req.n_stages > 2:  # the N-stage rig's masses are the steel estimate: say so (two stages: the paper's)
        cylinder = f"{req.n_stages} stages, {cylinder}, stage masses of the screen's steel estimate (docs/design.md)"
    return (
        f"simulated the requirements' rig: {cylinder}, "
        f"pump {pu.displacement * 1e6:.3g} mL x {pu.speed * 60:.0f} rpm{eta}, "
        f"relief {req.force.max_pressure / 1e6:.3g} MPa, "
        f"beam G = {req.beam.G / 1e3:.1f} kN, extend command {req.times.erect_max:g} s (times.erect_max); "
        "other values: the paper's rig (docs/parameters.md)"
    )


@dataclass(frozen=True)
class Verification:
    """The simulated verdict of one design next to the screen's.

    ``ok`` is the simulation's verdict: the beam erected and no overspeed descent occurred.
    ``agrees`` compares it with the screen's ``screen_feasible``; ``error`` is set when the run failed.
    ``reason`` says why the beam was not erected; ``warnings`` are the run's plausibility warnings
    (:func:`dathc.simulation.plausibility.check`). ``diameters`` are d1 .. d2N [m]; ``masses`` the
    simulated stage masses [kg] of an N >= 3-stage cylinder (empty for two stages: the paper's).
    """

    diameters: tuple[float, ...]
    screen_feasible: bool
    screen_constraint: bool
    erected: bool | None
    overspeed_descent: bool | None
    max_angle_deg: float | None
    error: str | None = None
    reason: str | None = None
    warnings: tuple[str, ...] = ()
    masses: tuple[float, ...] = ()

    d1 = property(lambda self: self.diameters[0], doc="Barrel bore [m].")
    d2 = property(lambda self: self.diameters[1], doc="Stage-1 outer diameter [m].")
    d3 = property(lambda self: self.diameters[2], doc="Stage-1 bore [m].")
    d4 = property(lambda self: self.diameters[3], doc="Stage-2 outer diameter [m].")

    @property
    def ok(self) -> bool | None:
        if self.erected is None or self.overspeed_descent is None:
            return None
        return self.erected and not self.overspeed_descent

    @property
    def agrees(self) -> bool | None:
        return None if self.ok is None else self.ok == self.screen_feasible

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary, SI units."""
        out: dict[str, Any] = {f"d{i + 1}": d for i, d in enumerate(self.diameters)}
        if self.masses:
            out["masses"] = list(self.masses)
        return out | {
            "screen_feasible": self.screen_feasible,
            "screen_constraint": self.screen_constraint,
            "erected": self.erected,
            "overspeed_descent": self.overspeed_descent,
            "max_angle_deg": self.max_angle_deg,
            "simulated_ok": self.ok,
            "agrees": self.agrees,
            "error": self.error,
            "not_erected_reason": self.reason,
            "warnings": list(self.warnings),
        }


def _simulate(sp: SystemParameters, max_wall_time: float | None) -> dict[str, Any]:
    try:
        s = RunSummary.from_dict(simulate(sp, max_wall_time=max_wall_time).summary)
        return {
            "erected": s.erected,
            "overspeed_descent": s.overspeed_descent,
            "max_angle_deg": math.degrees(s.max_angle),  # this record's (and --verify's JSON) unit
            "reason": s.not_erected_reason,
            "warnings": s.warnings,
        }
    except Exception as exc:  # a failed run is reported next to the others, not raised
        return {"error": f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"}


def _simulate_task(sp: SystemParameters, max_wall_time: float | None) -> dict[str, Any]:
    """:func:`_simulate` on a worker (looked up there, so a stand-in set on the module is used)."""
    return _simulate(sp, max_wall_time)


def verify(
    verdicts: Sequence[DesignVerdict],
    req: Requirements,
    workers: int | None = None,
    max_wall_time: float | None = None,
) -> list[Verification]:
    """Simulate each design on the requirements' rig (in parallel processes) next to the screen's verdict.

    Parameters
    ----------
    verdicts : sequence of DesignVerdict
        The screened designs to simulate.
    req : Requirements
        The requirements: each design runs on :func:`rig` ``(req, *diameters)``.
    workers : int, optional
        Number of processes (default: one per design, at most the CPU count).
    max_wall_time : float, optional
        Wall-time budget of each run [s] (default: none); a run over it is reported as an error.
    """
    if not verdicts:
        return []
    if max_wall_time is not None and not (math.isfinite(max_wall_time) and max_wall_time > 0):
        raise ValueError(f"max_wall_time = {max_wall_time:g} s must be positive")
    rigs = [rig(req, *v.diameters) for v in verdicts]
    n = workers or max(1, min(len(verdicts), os.cpu_count() or 1))
    # the one executor: the workers leave Ctrl-C to this process, which stops them, and die with it
    results = pool_map(_simulate_task, [(sp, max_wall_time) for sp in rigs], n)
    out = []
    for v, r, sp in zip(verdicts, results, rigs, strict=True):
        lam = next((c for c in v.checks if c.name == "lambda"), None)
        meets = lam.passed if lam is not None else bool(v.metrics["margin_lambda"] > 0)  # envelope rule
        out.append(
            Verification(
                v.diameters,
                screen_feasible=v.feasible,
                screen_constraint=meets,
                erected=r.get("erected"),
                overspeed_descent=r.get("overspeed_descent"),
                max_angle_deg=r.get("max_angle_deg"),
                error=r.get("error"),
                reason=r.get("reason"),
                warnings=r.get("warnings", ()),
                masses=sp.cylinder.masses if req.n_stages > 2 else (),  # estimated masses only (not the paper's)
            )
        )
    return out
