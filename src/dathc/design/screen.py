"""The design screen: every nesting of standard diameters against every check, vectorised.

:func:`candidates` enumerates d1, d3 from the bore series and d2, d4 from the rod series
(GB/T 2348, :mod:`dathc.model.standards`) with ``d1 > d2 > d3 > d4`` and the minimum stage-1 tube wall;
:func:`screen` evaluates all checks of :data:`CHECKS` on NumPy arrays at once; :func:`why`
explains one design. Margins are dimensionless and a check passes when its margin is >= 0
(> 0 for the two overspeed checks, whose inequalities are strict).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from dathc.design import checks as ck
from dathc.design.requirements import Requirements
from dathc.model import constraint, standards
from dathc.model.constraint import Areas

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CheckSpec:
    """One check of the screen: its name (``margin_<name>`` in the table), concern and rule."""

    name: str
    concern: str
    rule: str
    strict: bool = False


CHECKS: tuple[CheckSpec, ...] = (
    CheckSpec("lambda", "overspeed", "lambda < lambda_max (Eq. 8-9); margin lambda_max - lambda", strict=True),
    CheckSpec("annulus", "overspeed", "S4 - S2 > annulus_margin_min; margin (S4 - S2 - min)/S4", strict=True),
    CheckSpec("push1", "force", "eta p pi d1^2/4 >= largest F while stage 1 moves"),
    CheckSpec("push2", "force", "eta p pi d3^2/4 >= largest F while stage 2 moves"),
    CheckSpec("pull", "force", "p S4 >= largest pulling load"),
    CheckSpec("stroke", "stroke", "x1max + x12max >= L(phi_max) - L(0)"),
    CheckSpec("barrel", "walls", "barrel hoop stress at p <= yield / SF"),
    CheckSpec("envelope", "walls", "barrel outer diameter <= barrel_outer_max"),
    CheckSpec("tube", "walls", "stage-1 tube (d3 in d2) hoop stress at p <= yield / SF"),
    CheckSpec("tube_wall", "walls", "stage-1 tube wall (d2 - d3)/2 >= tube_min"),
    CheckSpec("buckling", "buckling", "stepped-column Euler load >= SF x compressive load"),
    CheckSpec("erect_time", "times", "erecting time at the pump flow <= erect_max"),
    CheckSpec("lower_time", "times", "lowering time at the commanded flow <= lower_max"),
)
CHECK_NAMES = tuple(c.name for c in CHECKS)
OBJECTIVES = {"mass": "mass", "outer_diameter": "barrel_outer", "erect_time": "t_erect"}
"""Objective name -> table column [kg, m, s]; smaller is better."""


def candidates(tube_min: float = 0.0) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Every nesting ``d1 > d2 > d3 > d4`` of standard diameters [m] with ``(d2 - d3)/2 >= tube_min``.

    ``d1``, ``d3`` from :func:`dathc.model.standards.bores`, ``d2``, ``d4`` from :func:`dathc.model.standards.rods`.
    """
    B, R = standards.bores(), standards.rods()
    i1, j2, i3, j4 = np.meshgrid(
        np.arange(B.size), np.arange(R.size), np.arange(B.size), np.arange(R.size), indexing="ij"
    )
    d1, d2, d3, d4 = B[i1.ravel()], R[j2.ravel()], B[i3.ravel()], R[j4.ravel()]
    ok = (d1 > d2) & (d2 > d3) & (d3 > d4) & (0.5 * (d2 - d3) >= tube_min - 1e-12)
    return d1[ok], d2[ok], d3[ok], d4[ok]


def _ratio_margin(capacity: FloatArray, demand: float | FloatArray) -> FloatArray:
    dem = np.asarray(demand, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        m = capacity / dem - 1.0
    return np.asarray(np.where(dem > 0, m, np.inf), dtype=float)


def _evaluate(
    req: Requirements, load: ck.LoadCase, d1: FloatArray, d2: FloatArray, d3: FloatArray, d4: FloatArray
) -> dict[str, FloatArray]:
    p = req.force.max_pressure
    eta = req.force.efficiency
    q = math.pi / 4.0
    S1, S2, S3, S4 = q * (d1**2 - d3**2), q * (d1**2 - d2**2), q * d3**2, q * (d3**2 - d4**2)
    # reuse the constraint module's identities on array-valued areas
    a = Areas(S1=cast(float, S1), S2=cast(float, S2), S3=cast(float, S3), S4=cast(float, S4))
    lam = np.asarray(constraint.lambda_plus_one_from_areas(a), dtype=float) - 1.0
    annulus = np.asarray(constraint.annulus_margin(a), dtype=float)
    c: dict[str, FloatArray] = {"d1": d1, "d2": d2, "d3": d3, "d4": d4, "S1": S1, "S2": S2, "S3": S3, "S4": S4}
    c["lambda"] = lam
    c["annulus"] = annulus
    c["margin_lambda"] = req.constraint.lambda_max - lam
    c["margin_annulus"] = (annulus - req.constraint.annulus_margin_min) / S4
    # force (quasi-static, stage 1 moves first)
    c["thrust1"] = eta * p * q * d1**2
    c["thrust2"] = eta * p * q * d3**2
    c["hold"] = p * S4
    c["margin_push1"] = _ratio_margin(c["thrust1"], load.push1)
    c["margin_push2"] = _ratio_margin(c["thrust2"], load.push2)
    c["margin_pull"] = _ratio_margin(c["hold"], load.pull)
    # stroke (design-independent)
    total = req.stroke.x1max + req.stroke.x12max
    c["margin_stroke"] = np.full_like(d1, total / load.stroke - 1.0 if load.stroke > 0 else np.inf)
    # walls
    s = req.walls
    sigma_a = req.material.yield_strength / s.safety_factor
    t_b, D = ck.barrel_outer_diameter(p, d1, sigma_a, s.barrel_min, s.barrel_step)
    c["barrel_wall"] = t_b
    c["barrel_outer"] = D
    c["sigma_barrel"] = ck.hoop_stress(p, d1, D)
    c["margin_barrel"] = sigma_a / c["sigma_barrel"] - 1.0
    c["margin_envelope"] = s.barrel_outer_max / D - 1.0 if s.barrel_outer_max is not None else np.full_like(d1, np.inf)
    c["tube_wall"] = 0.5 * (d2 - d3)
    c["sigma_tube"] = ck.hoop_stress(p, d3, d2)
    c["margin_tube"] = sigma_a / c["sigma_tube"] - 1.0
    c["margin_tube_wall"] = c["tube_wall"] / s.tube_min - 1.0
    # buckling of the fully extended column: stage-1 tube (d2/d3) then rod 2 (d4)
    E = req.material.elastic_modulus
    L_ext = load.L0 + total
    b = min(req.stroke.x12max + req.buckling.rod_extra, L_ext)
    c["P_cr"] = ck.stepped_column_critical_load(
        E * ck.tube_second_moment(d2, d3), E * ck.tube_second_moment(d4, 0.0), L_ext - b, b
    )
    demand = c["thrust2"] / eta if req.buckling.load == "thrust" else np.full_like(d1, load.push)
    c["buckling_load"] = demand
    c["margin_buckling"] = _ratio_margin(c["P_cr"] / req.buckling.safety_factor, demand)
    # times
    c["t_erect"] = ck.erecting_time(load.s1, load.s2, d1, d3, req.pump.flow)
    c["t_lower"] = ck.lowering_time(load.s1, load.s2, S2, S4, req.lowering_flow)
    c["margin_erect_time"] = req.times.erect_max / c["t_erect"] - 1.0
    c["margin_lower_time"] = req.times.lower_max / c["t_lower"] - 1.0
    c["mass"] = ck.steel_mass(load.L0, D, d1, d2, d3, d4, req.material.density)
    return c


def _passes(spec: CheckSpec, margin: FloatArray) -> NDArray[np.bool_]:
    # non-strict checks tolerate round-off (a tube wall of exactly tube_min passes)
    return np.asarray(margin > 0 if spec.strict else margin >= -1e-12, dtype=bool)


@dataclass(frozen=True)
class CheckOutcome:
    """One check of one design: ``margin`` [-] (see :data:`CHECKS`) and a human ``detail``."""

    name: str
    concern: str
    passed: bool
    margin: float
    detail: str


@dataclass(frozen=True)
class DesignVerdict:
    """All checks of one design; ``metrics`` holds the table row (SI units)."""

    d1: float
    d2: float
    d3: float
    d4: float
    feasible: bool
    checks: tuple[CheckOutcome, ...]
    metrics: dict[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def failed(self) -> tuple[CheckOutcome, ...]:
        """The checks that fail."""
        return tuple(c for c in self.checks if not c.passed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary, SI units; infinite margins (no demand) become ``None``."""

        def fin(v: float) -> float | None:
            return v if math.isfinite(v) else None

        return {
            "d1": self.d1,
            "d2": self.d2,
            "d3": self.d3,
            "d4": self.d4,
            "feasible": self.feasible,
            "checks": {
                c.name: {"passed": c.passed, "margin": fin(c.margin), "concern": c.concern, "detail": c.detail}
                for c in self.checks
            },
            "metrics": {k: fin(v) for k, v in self.metrics.items()},
            "warnings": list(self.warnings),
        }


def _detail(name: str, r: dict[str, float], req: Requirements, load: ck.LoadCase) -> str:
    kN, MPa, mm, cm2 = 1e-3, 1e-6, 1e3, 1e4
    p = req.force.max_pressure
    sa = req.material.yield_strength / req.walls.safety_factor
    deg = math.degrees
    if name == "lambda":
        return f"lambda = {r['lambda']:.3f}, must be < {req.constraint.lambda_max:.2f}"
    if name == "annulus":
        return (
            f"S4 - S2 = {r['S4'] * cm2:.1f} - {r['S2'] * cm2:.1f} = {r['annulus'] * cm2:+.1f} cm^2, "
            f"must be > {req.constraint.annulus_margin_min * cm2:.1f} cm^2"
        )
    if name == "push1":
        return (
            f"stage 1 pushes {r['thrust1'] * kN:.1f} kN at {p * MPa:g} MPa; largest load {load.push1 * kN:.1f} kN "
            f"at {deg(load.phi_push1):.1f} deg (stage 1 moves 0-{deg(load.phi_switch):.1f} deg)"
        )
    if name == "push2":
        if load.s2 <= 0:
            return "stage 2 does not move (the stroke ends within x1max)"
        return (
            f"stage 2 pushes {r['thrust2'] * kN:.1f} kN; largest load {load.push2 * kN:.1f} kN at "
            f"{deg(load.phi_push2):.1f} deg (stage 2 moves {deg(load.phi_switch):.1f}-{deg(req.beam.phi_max):.1f} deg)"
        )
    if name == "pull":
        if load.pull <= 0:
            return "the load never pulls"
        return (
            f"annulus S4 holds {r['hold'] * kN:.1f} kN; "
            f"largest pull {load.pull * kN:.1f} kN at {deg(load.phi_pull):.1f} deg"
        )
    if name == "stroke":
        return (
            f"stroke needed L(phi_max) - L(0) = {load.L_top * mm:.0f} - {load.L0 * mm:.0f} "
            f"= {load.stroke * mm:.0f} mm, "
            f"available x1max + x12max = {(req.stroke.x1max + req.stroke.x12max) * mm:.0f} mm "
            f"(stage 1 {load.s1 * mm:.0f} mm, stage 2 {load.s2 * mm:.0f} mm)"
        )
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


@dataclass(frozen=True)
class Screen:
    """Result of :func:`screen`: one entry per candidate in every column (SI units)."""

    requirements: Requirements
    load: ck.LoadCase
    columns: dict[str, FloatArray]

    def __len__(self) -> int:
        return int(self.columns["d1"].size)

    def passes(self, name: str) -> NDArray[np.bool_]:
        """Boolean mask: candidates that pass check ``name``."""
        spec = next(c for c in CHECKS if c.name == name)
        return _passes(spec, self.columns[f"margin_{name}"])

    @property
    def n_failed(self) -> NDArray[np.int64]:
        """Number of failed checks per candidate."""
        return np.sum([~self.passes(n) for n in CHECK_NAMES], axis=0).astype(np.int64)

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Candidates that pass every check."""
        return np.asarray(self.n_failed == 0, dtype=bool)

    @property
    def shortfall(self) -> FloatArray:
        """Sum of the failed checks' margins below zero [-]: how far a design is from feasible."""
        m = np.stack([np.minimum(self.columns[f"margin_{n}"], 0.0) for n in CHECK_NAMES])
        return np.asarray(-np.sum(m, axis=0), dtype=float)

    def ranked(self, objective: str | None = None) -> NDArray[np.int64]:
        """Indices of the feasible candidates, best first (smallest ``objective``, ties: larger lambda margin)."""
        key = OBJECTIVES[objective or self.requirements.objective.rank_by]
        idx = np.flatnonzero(self.feasible)
        order = np.lexsort((-self.columns["margin_lambda"][idx], self.columns[key][idx]))
        return np.asarray(idx[order], dtype=np.int64)

    def closest(self, n: int = 5) -> NDArray[np.int64]:
        """Indices of the ``n`` infeasible candidates nearest to feasible (fewest failures, least shortfall)."""
        idx = np.flatnonzero(~self.feasible)
        order = np.lexsort((self.shortfall[idx], self.n_failed[idx]))
        return np.asarray(idx[order][:n], dtype=np.int64)

    def verdict(self, i: int) -> DesignVerdict:
        """All checks of candidate ``i``, each with its margin and detail."""
        row = {k: float(v[i]) for k, v in self.columns.items()}
        outcomes = tuple(
            CheckOutcome(
                name=c.name,
                concern=c.concern,
                passed=bool(_passes(c, np.asarray(row[f"margin_{c.name}"]))),
                margin=row[f"margin_{c.name}"],
                detail=_detail(c.name, row, self.requirements, self.load),
            )
            for c in CHECKS
        )
        d = (row["d1"], row["d2"], row["d3"], row["d4"])
        return DesignVerdict(
            *d,
            feasible=all(o.passed for o in outcomes),
            checks=outcomes,
            metrics=row,
            warnings=tuple(standards.series_warnings(*d)),
        )

    def to_frame(self) -> Any:
        """A pandas DataFrame of every candidate, with ``feasible``, ``n_failed`` and ``rank`` (0 = best)."""
        import pandas as pd

        df = pd.DataFrame(self.columns)
        df["feasible"] = self.feasible
        df["n_failed"] = self.n_failed
        rank = np.full(len(self), -1, dtype=np.int64)
        rank[self.ranked()] = np.arange(int(self.feasible.sum()))
        df["rank"] = rank
        return df


def screen(
    req: Requirements,
    d1: Any = None,
    d2: Any = None,
    d3: Any = None,
    d4: Any = None,
) -> Screen:
    """Screen designs against every check.

    Parameters
    ----------
    req : Requirements
        The erecting system's requirements.
    d1, d2, d3, d4 : array_like, optional
        Diameters [m] of the designs to screen; by default every candidate of :func:`candidates`.
    """
    if d1 is None:
        arrays = candidates(req.walls.tube_min)
    else:
        arrays = tuple(np.atleast_1d(np.asarray(v, dtype=float)) for v in (d1, d2, d3, d4))  # type: ignore[assignment]
    load = ck.load_case(req.beam_parameters(), req.stroke.x1max)
    return Screen(requirements=req, load=load, columns=_evaluate(req, load, *arrays))


def why(req: Requirements, d1: float, d2: float, d3: float, d4: float) -> DesignVerdict:
    """Which checks one design passes and which it fails, by how much.

    Raises
    ------
    DesignError
        When the diameters are not nested ``d1 > d2 > d3 > d4`` (see :func:`dathc.model.constraint.validate_diameters`).
    """
    constraint.validate_diameters(d1, d2, d3, d4)
    return screen(req, [d1], [d2], [d3], [d4]).verdict(0)
