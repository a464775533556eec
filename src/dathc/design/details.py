"""One line per check that says what was compared, in engineering units (``dathc design --why``).

:func:`two_stage_detail` words the paper's two stages (S1-S4, x1max + x12max), :func:`stage_detail`
N >= 3; both read one row of the screen's columns and its :class:`~dathc.design.stages.StageLoads`
(SI units, :mod:`dathc.design.nscreen`).
"""

from __future__ import annotations

import math
import re

from dathc.design.requirements import Requirements
from dathc.design.stages import StageLoads

kN, MPa, mm, cm2 = 1e-3, 1e-6, 1e3, 1e4


def two_stage_detail(name: str, r: dict[str, float], req: Requirements, load: StageLoads) -> str:
    """The human detail of check ``name`` of a two-stage design (row ``r`` of the screen, SI units),
    in the paper's names (S1-S4, x1max + x12max); ``load`` is the N = 2 :class:`StageLoads`."""
    p = req.force.max_pressure
    deg = math.degrees
    switch = load.angles[1]  # stage 1 reaches x1max, stage 2 starts
    if name == "lambda":
        return f"lambda = {r['lambda']:.3f}, must be < {req.constraint.lambda_max:.2f}"
    if name == "float":
        return _float_detail(r)
    if name == "annulus":
        return (
            f"S4 - S2 = {r['S4'] * cm2:.1f} - {r['S2'] * cm2:.1f} = {r['annulus'] * cm2:+.1f} cm^2, "
            f"must be > {req.constraint.annulus_margin_min * cm2:.1f} cm^2"
        )
    if name == "push1":
        return (
            f"stage 1 pushes {r['thrust1'] * kN:.1f} kN at {p * MPa:g} MPa; largest load {load.push[0] * kN:.1f} kN "
            f"at {deg(load.phi_push[0]):.1f} deg (stage 1 moves 0-{deg(switch):.1f} deg)"
        )
    if name == "push2":
        if not load.moves(2):
            return "stage 2 does not move (the stroke ends within x1max)"
        return (
            f"stage 2 pushes {r['thrust2'] * kN:.1f} kN; largest load {load.push[1] * kN:.1f} kN at "
            f"{deg(load.phi_push[1]):.1f} deg (stage 2 moves {deg(switch):.1f}-{deg(req.beam.phi_max):.1f} deg)"
        )
    if name == "pull":
        if load.pull[0] > 0:  # a pull while stage 1 moves is held by its annulus S2: the per-stage words
            return _stage_force("pull", 0, r, req, load)
        if load.pull_max <= 0:
            return "the load never pulls"
        return (
            f"annulus S4 holds {r['hold'] * kN:.1f} kN; "
            f"largest pull {load.pull_max * kN:.1f} kN at {deg(load.phi_pull[1]):.1f} deg"
        )
    if name == "stroke":
        s1, s2 = load.used
        return (
            f"stroke needed L(phi_max) - L(0) = {load.L_top * mm:.0f} - {load.L0 * mm:.0f} "
            f"= {load.stroke * mm:.0f} mm, "
            f"available x1max + x12max = {sum(load.strokes) * mm:.0f} mm "
            f"(stage 1 {s1 * mm:.0f} mm, stage 2 {s2 * mm:.0f} mm)"
        )
    return _walls_and_times(name, r, req)


def _walls_and_times(name: str, r: dict[str, float], req: Requirements) -> str:
    """The two-stage details that read no load: barrel, envelope, stage-1 tube, buckling, times."""
    kN, MPa, mm = 1e-3, 1e-6, 1e3
    p = req.force.max_pressure
    sa = req.material.yield_strength / req.walls.safety_factor
    if name == "barrel":
        if not math.isfinite(r["barrel_outer"]):
            return f"no barrel wall holds {p * MPa:g} MPa below the allowable {sa * MPa:.1f} MPa"
        return (
            f"barrel wall {r['barrel_wall'] * mm:.1f} mm (outer diameter {r['barrel_outer'] * mm:.1f} mm): hoop "
            f"{r['sigma_barrel'] * MPa:.1f} MPa, allowable {sa * MPa:.1f} MPa"
        )
    if name == "envelope":
        if req.walls.barrel_outer_max is None:
            return "no envelope limit given"
        return f"barrel outer diameter {r['barrel_outer'] * mm:.1f} mm, limit {req.walls.barrel_outer_max * mm:.1f} mm"
    if name == "tube":
        return (
            f"stage-1 tube {r['d2'] * mm:g}/{r['d3'] * mm:g} mm: hoop {r['sigma_tube'] * MPa:.1f} MPa, "
            f"allowable {sa * MPa:.1f} MPa"
        )
    if name == "tube_wall":
        return f"tube wall {r['tube_wall'] * mm:.1f} mm, minimum {req.walls.tube_min * mm:.1f} mm"
    if name == "buckling":
        what = "thrust of stage 2 at max pressure" if req.buckling.load == "thrust" else "largest load"
        return (
            f"Euler load of the extended stepped column {r['P_cr'] * kN:.1f} kN = "
            f"{r['P_cr'] / r['buckling_load']:.2f} x {what} {r['buckling_load'] * kN:.1f} kN, "
            f"required {req.buckling.safety_factor:g} x"
            if r["buckling_load"] > 0
            else "the cylinder is never compressed"
        )
    if name == "erect_time":
        return (
            f"erects in {r['t_erect']:.1f} s at {req.pump.flow * 6e4:.1f} L/min, "
            f"required <= {req.times.erect_max:.1f} s"
        )
    if name == "lower_time":
        return (
            f"lowers in {r['t_lower']:.1f} s at {req.lowering_flow * 6e4:.1f} L/min, "
            f"required <= {req.times.lower_max:.1f} s"
        )
    raise KeyError(name)


def _stage_constraint(base: str, r: dict[str, float], req: Requirements, n: int) -> str:
    c = req.constraint
    if base == "lambda":
        terms = ", ".join(f"lambda_{k}{k + 1} = {r[f'lambda_{k}{k + 1}']:.3f}" for k in range(1, n))
        return f"{terms} (Eq. 9 on each window of four diameters, D8), each must be < {c.lambda_max:.2f}"
    areas = ", ".join(f"C{k} = {r[f'C{k}'] * cm2:.1f}" for k in range(1, n + 1))
    pairs = ", ".join(f"C{k + 1} - C{k} = {r[f'dC_{k}{k + 1}'] * cm2:+.1f}" for k in range(1, n))
    return f"{areas} cm^2: {pairs} cm^2, each must be > {c.annulus_margin_min * cm2:.1f} cm^2"


def _stage_force(base: str, k: int, r: dict[str, float], req: Requirements, loads: StageLoads) -> str:
    deg = math.degrees
    n = loads.n_stages
    if base == "push":
        if not loads.moves(k):
            return f"stage {k} does not move (the stroke ends in stage {k - 1})"
        lo, hi = loads.angles[k - 1], loads.angles[k]
        return (
            f"stage {k} pushes {r[f'thrust{k}'] * kN:.1f} kN at {req.force.max_pressure * MPa:g} MPa on B{k}; "
            f"largest load {loads.push[k - 1] * kN:.1f} kN at {deg(loads.phi_push[k - 1]):.1f} deg "
            f"(stage {k} moves {deg(lo):.1f}-{deg(hi):.1f} deg)"
        )
    held = [
        f"stage {j}: C{j} holds {r[f'hold{j}'] * kN:.1f} kN against {loads.pull[j - 1] * kN:.1f} kN at "
        f"{deg(loads.phi_pull[j - 1]):.1f} deg"
        for j in range(1, n + 1)
        if loads.pull[j - 1] > 0
    ]
    return "; ".join(held) if held else "the load never pulls"


def _stage_stroke(base: str, r: dict[str, float], req: Requirements, loads: StageLoads) -> str:
    s = " + ".join(f"{x * mm:.0f}" for x in loads.strokes)
    if base == "stroke":
        used = " + ".join(f"{x * mm:.0f}" for x in loads.used)
        return (
            f"stroke needed L(phi_max) - L(0) = {loads.L_top * mm:.0f} - {loads.L0 * mm:.0f} = {loads.stroke * mm:.0f} "
            f"mm, available {s} = {sum(loads.strokes) * mm:.0f} mm (used {used} mm)"
        )
    closed = r["closed_length"]
    dead = closed - max(loads.strokes)
    return (
        f"closed length: largest stage stroke {max(loads.strokes) * mm:.0f} + dead length {dead * mm:.0f} = "
        f"{closed * mm:.0f} mm, hinge distance with the beam horizontal L(0) = {loads.L0 * mm:.0f} mm"
    )


def _stage_walls(base: str, k: int, r: dict[str, float], req: Requirements, loads: StageLoads) -> str:
    sa = req.material.yield_strength / req.walls.safety_factor
    if base == "tube":
        return (
            f"stage-{k} tube {r[f'd{2 * k}'] * mm:g}/{r[f'd{2 * k + 1}'] * mm:g} mm: hoop "
            f"{r[f'sigma_tube{k}'] * MPa:.1f} MPa, allowable {sa * MPa:.1f} MPa"
        )
    if base == "tube_wall":
        return f"stage-{k} tube wall {r[f'tube_wall{k}'] * mm:.1f} mm, minimum {req.walls.tube_min * mm:.1f} mm"
    return _walls_and_times(base, r, req)  # barrel, envelope: as for two stages


def _stage_buckling(r: dict[str, float], req: Requirements, loads: StageLoads, segments: tuple[float, ...]) -> str:
    if r["buckling_load"] <= 0:
        return "the cylinder is never compressed"
    n = loads.n_stages
    what = f"thrust of stage {n} at max pressure" if req.buckling.load == "thrust" else "largest load"
    segs = "/".join(f"{x * mm:.0f}" for x in segments)
    return (
        f"Euler load of the extended {n}-segment column ({segs} mm from the barrel end) {r['P_cr'] * kN:.1f} kN = "
        f"{r['P_cr'] / r['buckling_load']:.2f} x {what} {r['buckling_load'] * kN:.1f} kN, "
        f"required {req.buckling.safety_factor:g} x"
    )


def stage_detail(
    name: str, r: dict[str, float], req: Requirements, loads: StageLoads, segments: tuple[float, ...]
) -> str:
    """The human detail of check ``name`` of an N-stage design (row ``r`` of the screen, SI units).

    ``segments`` are the column's segment lengths [m] (:func:`dathc.design.stages.column_segments`).
    """
    m = re.fullmatch(r"([a-z_]+?)(\d*)", name)
    if m is None:
        raise KeyError(name)
    base, k = m.group(1), int(m.group(2) or 0)
    if base in ("lambda", "annulus"):
        return _stage_constraint(base, r, req, loads.n_stages)
    if base in ("push", "pull"):
        return _stage_force(base, k, r, req, loads)
    if base in ("stroke", "closed_length"):
        return _stage_stroke(base, r, req, loads)
    if base in ("barrel", "envelope", "tube", "tube_wall"):
        return _stage_walls(base, k, r, req, loads)
    if base == "buckling":
        return _stage_buckling(r, req, loads, segments)
    if base in ("erect_time", "lower_time"):
        return _walls_and_times(base, r, req)
    raise KeyError(name)


def _float_detail(r: dict[str, float]) -> str:
    """The envelope rule's words: the contact force, it as a pressure against the band, and for a marginal
    design its simulation (:mod:`dathc.design.float_check`)."""
    from dathc.model.envelope_band import MARGIN_BAND

    if math.isnan(r["float_force"]):
        return "not evaluated: the design fails another check"
    head = (
        f"envelope: smallest contact force of the retraction {r['float_force'] * kN:+.1f} kN, "
        f"{r['float_pressure'] * MPa:+.2f} MPa on its seat's bore"
    )
    if not r["float_force"] > 0:
        return f"{head}: a seat can open"
    if r["float_pressure"] >= MARGIN_BAND:
        return f"{head}, at or above the margin band {MARGIN_BAND * MPa:g} MPa: no stage can leave its seat"
    sim = r.get("float_simulated", math.nan)
    verdict = (
        "not simulated"
        if math.isnan(sim)
        else "simulated on the requirements' rig: " + ("passed" if sim == 1.0 else "ran away or did not erect")
    )
    return f"{head}, below the margin band {MARGIN_BAND * MPa:g} MPa: marginal, decided by simulation: {verdict}"
