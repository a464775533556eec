"""The checks of the design screen for a cylinder of N = 2..6 stages, per stage, on NumPy arrays.

:func:`evaluate` computes every check's margin for all candidates at once; two stages are N = 2 of
the same checks (the paper's cylinder). For N >= 3 the candidates come from the stage-by-stage tree
of :mod:`dathc.design.tree` (nestings of standard diameters that meet the overspeed constraint,
:func:`candidates`). The physics is that of :mod:`dathc.design.checks` and :mod:`dathc.design.stages`;
``docs/design.md`` gives the derivation and sources. Column names: diameters ``d1 .. d2N``, bores
``B1 .. BN`` and annuli ``C1 .. CN`` [m^2], per-pair ``dC_12``, ``lambda_12``, per-stage
``thrust1``, ``hold1``, ``mass1``, per-tube ``tube_wall1``, ``sigma_tube1`` (:func:`tube_name`: for
two stages, which have one tube, ``tube_wall``, ``sigma_tube``), and ``margin_<check>`` for every
check of :func:`stage_checks`. Two stages also get the paper's names ``S1 .. S4`` and ``hold``
(:func:`paper_columns`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from dathc.design import checks as ck
from dathc.design import tree
from dathc.design.margins import CheckSpec, FloatArray, ratio_margin
from dathc.design.requirements import Requirements
from dathc.design.stages import StageLoads, column_segments, stage_masses
from dathc.model.nstage import pair_lambda

Q = math.pi / 4.0
RELAXED_POOL = 20_000
"""When no nesting meets the constraint: how many of the nearest the screen evaluates, so that the
closest designs (fewest failed checks, least shortfall) are chosen from a wide pool."""


def tube_name(base: str, k: int, n: int) -> str:
    """The name of a per-tube check or column: ``tube2``, ``sigma_tube2``; ``tube`` for two stages.

    A two-stage cylinder has one tube, stage 1's: its checks keep the names the README, docs/design.md
    and the tables of ``dathc design --out`` have always used (``tube``, ``tube_wall``).
    """
    return base if n == 2 else f"{base}{k}"  # one tube: the two-stage names users have always seen


def stage_checks(n: int, closed_length: bool = True) -> tuple[CheckSpec, ...]:
    """The checks of an N-stage design, in the order of the tables (N >= 2).

    ``closed_length``: whether the requirements give a ``dead_length`` to check the closed length
    against (files of three or more stages do; a two-stage file's ``[stroke]`` has no such key).
    """
    out = [
        CheckSpec(
            "lambda", "overspeed", "lambda_(k,k+1) < lambda_max for every k (D8, D11); margin at the worst", True
        ),
        CheckSpec(
            "annulus", "overspeed", "C_(k+1) - C_k > annulus_margin_min for every k; least (dC - min)/C_(k+1)", True
        ),
    ]
    out += [CheckSpec(f"push{k}", "force", f"eta p B{k} >= largest F while stage {k} moves") for k in range(1, n + 1)]
    out += [
        CheckSpec("pull", "force", "p C_k >= largest pulling load while stage k moves, every k"),
        CheckSpec("stroke", "stroke", "sum of the stage strokes >= L(phi_max) - L(0)"),
    ]
    if closed_length:
        out.append(
            CheckSpec("closed_length", "stroke", "largest stage stroke + dead_length <= L(0), the closed length")
        )
    out += [
        CheckSpec("barrel", "walls", "barrel hoop stress at p <= yield / SF"),
        CheckSpec("envelope", "walls", "barrel outer diameter <= barrel_outer_max"),
    ]
    for k in range(1, n):
        out += [
            CheckSpec(
                tube_name("tube", k, n),
                "walls",
                f"stage-{k} tube (d{2 * k + 1} in d{2 * k}) hoop stress at p <= yield / SF",
            ),
            CheckSpec(
                tube_name("tube_wall", k, n), "walls", f"stage-{k} tube wall (d{2 * k} - d{2 * k + 1})/2 >= tube_min"
            ),
        ]
    out += [
        CheckSpec("buckling", "buckling", f"{n}-segment stepped-column Euler load >= SF x compressive load"),
        CheckSpec("erect_time", "times", "erecting time at the pump flow <= erect_max"),
        CheckSpec("lower_time", "times", "lowering time at the commanded flow <= lower_max"),
    ]
    return tuple(out)


@dataclass(frozen=True)
class TreeSpace:
    """What the candidate tree held (:func:`candidates`).

    Attributes
    ----------
    n_stages : int
        N.
    nestings : int
        Every nesting of standard diameters with the least tube wall, before the constraint.
    meeting : int
        Those that meet the constraint (every pair term; the screened designs unless ``relaxed``).
    best_score : float
        The largest smallest relative pair margin any nesting reaches [-] (> 0 where some meets it).
    relaxed : bool
        True when none meets the constraint and the candidates are the nestings nearest to it.
    threshold : float or None
        With ``relaxed``: the least relative pair margin of those candidates [-].
    """

    n_stages: int
    nestings: int
    meeting: int
    best_score: float
    relaxed: bool = False
    threshold: float | None = None

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary (counts, and margins as fractions)."""
        return {
            "nestings": self.nestings,
            "meeting_constraint": self.meeting,
            "best_pair_margin": self.best_score if math.isfinite(self.best_score) else None,
            "relaxed": self.relaxed,
            "threshold": self.threshold,
        }


def candidates(req: Requirements, near: int = 10) -> tuple[tuple[FloatArray, ...], TreeSpace]:
    """The N-stage candidates: every standard nesting that meets the constraint, from the tree.

    When none does, the nestings nearest to meeting it, by their smallest relative pair margin
    (:func:`dathc.design.tree.nearest_threshold`): at least ``max(near, RELAXED_POOL)`` of them
    (a few more on ties), or every nesting where there are fewer.

    Returns
    -------
    diameters, space : tuple of ndarray, TreeSpace
        The 2N diameter columns [m] and what the tree held.
    """
    n = req.n_stages
    c = req.constraint
    grid = tree.stage_grid(req.walls.tube_min)
    edges = tree.constraint_edges(grid, c.lambda_max, c.annulus_margin_min)
    meeting = tree.count_chains(edges, n)
    nestings = tree.count_chains(grid.nests, n)
    best = tree.best_score(grid, c.annulus_margin_min, n)
    if meeting > 0:
        chains = tree.enumerate_chains(edges, n)
        return tree.chain_diameters(grid, chains), TreeSpace(n, nestings, meeting, best)
    if nestings == 0:  # tube walls so thick that no stage fits in another
        return tree.chain_diameters(grid, np.zeros((0, n), dtype=np.int64)), TreeSpace(n, 0, 0, best, relaxed=True)
    t = tree.nearest_threshold(grid, c.annulus_margin_min, n, min(max(near, RELAXED_POOL), nestings))
    chains = tree.enumerate_chains(tree.relaxed_edges(grid, c.annulus_margin_min, t), n)
    space = TreeSpace(n, nestings, 0, best, relaxed=True, threshold=t if math.isfinite(t) else None)
    return tree.chain_diameters(grid, chains), space


def _constraint(c: dict[str, FloatArray], req: Requirements, n: int) -> None:
    """Areas and the pair terms of the constraint (D8, D10, D11)."""
    d = [c[f"d{i}"] for i in range(1, 2 * n + 1)]
    for k in range(1, n + 1):
        c[f"B{k}"] = Q * d[2 * k - 2] ** 2
        c[f"C{k}"] = Q * (d[2 * k - 2] ** 2 - d[2 * k - 1] ** 2)
    rel, lam = [], []
    for k in range(1, n):
        Ca, Cc = c[f"C{k}"], c[f"C{k + 1}"]
        c[f"dC_{k}{k + 1}"] = Cc - Ca
        c[f"lambda_{k}{k + 1}"] = np.asarray(pair_lambda(c[f"B{k}"], c[f"B{k + 1}"], Ca, Cc), dtype=float)
        rel.append((Cc - Ca - req.constraint.annulus_margin_min) / Cc)
        lam.append(c[f"lambda_{k}{k + 1}"])
    rel_all = np.stack(rel)
    worst = np.argmin(rel_all, axis=0)
    c["lambda"] = np.max(np.stack(lam), axis=0)
    c["annulus"] = np.min(np.stack([c[f"dC_{k}{k + 1}"] for k in range(1, n)]), axis=0)
    c["worst_pair"] = (worst + 1).astype(float)
    c["margin_lambda"] = req.constraint.lambda_max - c["lambda"]
    c["margin_annulus"] = np.min(rel_all, axis=0)


def _forces(c: dict[str, FloatArray], req: Requirements, loads: StageLoads, n: int) -> None:
    """Thrust of each stage over its own angle range; the annulus that holds each stage's pull."""
    p, eta = req.force.max_pressure, req.force.efficiency
    pulls = []
    for k in range(1, n + 1):
        c[f"thrust{k}"] = eta * p * c[f"B{k}"]
        c[f"margin_push{k}"] = ratio_margin(c[f"thrust{k}"], loads.push[k - 1])
        c[f"hold{k}"] = p * c[f"C{k}"]
        pulls.append(ratio_margin(c[f"hold{k}"], loads.pull[k - 1]))
    c["margin_pull"] = np.min(np.stack(pulls), axis=0)


def _strokes(c: dict[str, FloatArray], strokes: Sequence[float], dead: float | None, loads: StageLoads) -> None:
    """Stroke and closed length: design-independent, one value for every candidate (no closed
    length without a dead length: a two-stage file gives none)."""
    ones = np.ones_like(c["d1"])
    total = float(sum(strokes))
    c["margin_stroke"] = ones * (total / loads.stroke - 1.0 if loads.stroke > 0 else np.inf)
    if dead is not None:
        closed = max(strokes) + dead
        c["closed_length"] = ones * closed
        c["margin_closed_length"] = ones * (loads.L0 / closed - 1.0)


def _walls(c: dict[str, FloatArray], req: Requirements, n: int) -> None:
    """The barrel sized by Lamé (as for two stages) and every stage tube's hoop stress and wall."""
    p, s = req.force.max_pressure, req.walls
    sigma_a = req.material.yield_strength / s.safety_factor
    t_b, D = ck.barrel_outer_diameter(p, c["d1"], sigma_a, s.barrel_min, s.barrel_step)
    c["barrel_wall"], c["barrel_outer"] = t_b, D
    c["sigma_barrel"] = ck.hoop_stress(p, c["d1"], D)
    c["margin_barrel"] = sigma_a / c["sigma_barrel"] - 1.0
    lim = s.barrel_outer_max
    c["margin_envelope"] = lim / D - 1.0 if lim is not None else np.full_like(D, np.inf)
    for k in range(1, n):
        outer, bore = c[f"d{2 * k}"], c[f"d{2 * k + 1}"]
        wall, sigma = tube_name("tube_wall", k, n), tube_name("sigma_tube", k, n)
        c[wall] = 0.5 * (outer - bore)
        c[sigma] = ck.hoop_stress(p, bore, outer)
        c[f"margin_{tube_name('tube', k, n)}"] = sigma_a / c[sigma] - 1.0
        c[f"margin_{wall}"] = c[wall] / s.tube_min - 1.0


def _buckling(c: dict[str, FloatArray], req: Requirements, loads: StageLoads, strokes: Sequence[float], n: int) -> None:
    """The fully extended N-segment stepped column (:func:`dathc.design.stages.column_segments`)."""
    E = req.material.elastic_modulus
    lengths = column_segments(strokes, loads.L0, req.buckling.rod_extra)
    EI = [E * ck.tube_second_moment(c[f"d{2 * k}"], c[f"d{2 * k + 1}"]) for k in range(1, n)]
    EI.append(E * ck.tube_second_moment(c[f"d{2 * n}"], 0.0))
    c["P_cr"] = ck.stepped_column_critical_load_n(EI, lengths)
    thrust = c[f"thrust{n}"] / req.force.efficiency
    demand = thrust if req.buckling.load == "thrust" else np.full_like(c["d1"], loads.push_max)
    c["buckling_load"] = demand
    c["margin_buckling"] = ratio_margin(c["P_cr"] / req.buckling.safety_factor, demand)


def _times_and_mass(c: dict[str, FloatArray], req: Requirements, loads: StageLoads, n: int) -> None:
    """Erecting and lowering times over the used strokes; the steel mass, stage by stage."""
    u = loads.used
    swept_cap = np.sum([u[k - 1] * c[f"B{k}"] for k in range(1, n + 1)], axis=0)
    swept_rod = np.sum([u[k - 1] * c[f"C{k}"] for k in range(1, n + 1)], axis=0)
    c["t_erect"] = np.asarray(swept_cap / req.pump.flow, dtype=float)
    c["t_lower"] = np.asarray(swept_rod / req.lowering_flow, dtype=float)
    c["margin_erect_time"] = req.times.erect_max / c["t_erect"] - 1.0
    c["margin_lower_time"] = req.times.lower_max / c["t_lower"] - 1.0
    rho = req.material.density
    c["mass_barrel"] = rho * loads.L0 * Q * (c["barrel_outer"] ** 2 - c["d1"] ** 2)
    diameters = [c[f"d{i}"] for i in range(1, 2 * n + 1)]
    for k, m in enumerate(stage_masses(diameters, loads.L0, rho), 1):
        c[f"mass{k}"] = m
    c["mass"] = c["mass_barrel"] + np.sum([c[f"mass{k}"] for k in range(1, n + 1)], axis=0)


def evaluate(
    req: Requirements,
    loads: StageLoads,
    diameters: Sequence[FloatArray],
    strokes: Sequence[float],
    dead_length: float | None,
) -> dict[str, FloatArray]:
    """Every column of the N-stage screen (SI units), one entry per candidate.

    Parameters
    ----------
    req : Requirements
        Force, walls, material, buckling, times and constraint settings.
    loads : StageLoads
        The stage ranges and their extreme loads (:func:`dathc.design.stages.stage_loads`).
    diameters : sequence of ndarray
        ``d1 .. d2N`` [m], each with one entry per candidate.
    strokes : sequence of float
        ``s_1 .. s_N`` [m].
    dead_length : float or None
        The closed length that is not stroke [m]; None: no closed-length columns (no limit).
    """
    n = len(diameters) // 2
    c: dict[str, FloatArray] = {f"d{i + 1}": np.asarray(d, dtype=float) for i, d in enumerate(diameters)}
    _constraint(c, req, n)
    _forces(c, req, loads, n)
    _strokes(c, strokes, dead_length, loads)
    _walls(c, req, n)
    _buckling(c, req, loads, strokes, n)
    _times_and_mass(c, req, loads, n)
    if n == 2:  # the paper's S1-S4 exist only for two stages
        c.update(paper_columns(c))
    return c


def paper_columns(c: dict[str, FloatArray]) -> dict[str, FloatArray]:
    """The paper's names of a two-stage screen's columns (D13): ``S1 = B1 - B2``, ``S2 = C1``,
    ``S3 = B2``, ``S4 = C2`` [m^2] and ``hold = hold2`` [N], the pull the stage-2 annulus S4 holds."""
    return {"S1": c["B1"] - c["B2"], "S2": c["C1"], "S3": c["B2"], "S4": c["C2"], "hold": c["hold2"]}
