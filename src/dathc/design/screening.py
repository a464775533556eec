"""The design screen: every nesting of standard diameters against every check, vectorised.

Two stages (the paper's): :func:`candidates` enumerates d1, d3 from the bore series and d2, d4 from
the rod series (GB/T 2348, :mod:`dathc.model.standards`) with ``d1 > d2 > d3 > d4`` and the minimum
stage-1 tube wall, and :func:`screen` evaluates all checks of :data:`CHECKS` on NumPy arrays at once.
N >= 3 stages (``stages = N``): the candidates come from the stage-by-stage tree of
:mod:`dathc.design.tree` and the checks of :func:`dathc.design.nscreen.stage_checks`.
:func:`why` explains one design. Margins are dimensionless and a check passes when its margin is
>= 0 (> 0 for the two overspeed checks, whose inequalities are strict).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray

from dathc.design import checks as ck
from dathc.design import nscreen
from dathc.design.details import stage_detail, two_stage_detail
from dathc.design.margins import CheckSpec, passes, ratio_margin
from dathc.design.objectives import OBJECTIVES
from dathc.design.requirements import Requirements, StageRequirements
from dathc.design.stages import StageLoads, column_segments, stage_loads
from dathc.errors import DesignError
from dathc.model import constraint, nstage, standards
from dathc.model.constraint import Areas

FloatArray = NDArray[np.float64]
__all__ = [
    "CHECKS",
    "OBJECTIVES",
    "CheckOutcome",
    "CheckSpec",
    "DesignVerdict",
    "Screen",
    "candidates",
    "screen",
    "why",
]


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


_ratio_margin = ratio_margin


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


_passes = passes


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
    """All checks of one design; ``metrics`` holds the table row (SI units).

    ``diameters`` are d1 .. d2N [m], outer to inner (for two stages the paper's d1-d4).
    """

    diameters: tuple[float, ...]
    feasible: bool
    checks: tuple[CheckOutcome, ...]
    metrics: dict[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def n_stages(self) -> int:
        """N, the number of stages."""
        return len(self.diameters) // 2

    d1 = property(lambda self: self.diameters[0], doc="Barrel bore [m].")
    d2 = property(lambda self: self.diameters[1], doc="Stage-1 outer diameter [m].")
    d3 = property(lambda self: self.diameters[2], doc="Stage-1 bore [m].")
    d4 = property(lambda self: self.diameters[3], doc="Stage-2 outer diameter [m] (for two stages rod 2).")

    @property
    def failed(self) -> tuple[CheckOutcome, ...]:
        """The checks that fail."""
        return tuple(c for c in self.checks if not c.passed)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dictionary, SI units; infinite margins (no demand) become ``None``."""

        def fin(v: float) -> float | None:
            return v if math.isfinite(v) else None

        out: dict[str, Any] = {f"d{i + 1}": d for i, d in enumerate(self.diameters)}
        out["feasible"] = self.feasible
        out["checks"] = {
            c.name: {"passed": c.passed, "margin": fin(c.margin), "concern": c.concern, "detail": c.detail}
            for c in self.checks
        }
        out["metrics"] = {k: fin(v) for k, v in self.metrics.items()}
        out["warnings"] = list(self.warnings)
        return out


@dataclass(frozen=True)
class Screen:
    """Result of :func:`screen`: one entry per candidate in every column (SI units).

    ``load`` is the two-stage :class:`~dathc.design.checks.LoadCase`, or for N >= 3 stages the
    :class:`~dathc.design.stages.StageLoads`; ``checks`` are the checks screened; ``space`` says,
    for N >= 3, what the candidate tree held (None for two stages and for given diameters).
    """

    requirements: Requirements
    load: ck.LoadCase | StageLoads
    columns: dict[str, FloatArray]
    checks: tuple[CheckSpec, ...] = CHECKS
    space: nscreen.TreeSpace | None = None

    def __len__(self) -> int:
        return int(self.columns["d1"].size)

    @property
    def n_stages(self) -> int:
        """N, the number of stages."""
        return self.requirements.n_stages

    @property
    def check_names(self) -> tuple[str, ...]:
        """The names of the checks, in table order."""
        return tuple(c.name for c in self.checks)

    def passes(self, name: str) -> NDArray[np.bool_]:
        """Boolean mask: candidates that pass check ``name``."""
        spec = next(c for c in self.checks if c.name == name)
        m = self.columns[f"margin_{name}"]
        return _passes(spec, m) | np.isnan(m)  # NaN: not evaluated (the float check, dathc.design.float_check)

    @property
    def n_failed(self) -> NDArray[np.int64]:
        """Number of failed checks per candidate."""
        if len(self) == 0:
            return np.zeros(0, dtype=np.int64)
        return np.sum([~self.passes(n) for n in self.check_names], axis=0).astype(np.int64)

    @property
    def feasible(self) -> NDArray[np.bool_]:
        """Candidates that pass every check."""
        return np.asarray(self.n_failed == 0, dtype=bool)

    @property
    def shortfall(self) -> FloatArray:
        """Sum of the failed checks' margins below zero [-]: how far a design is from feasible."""
        if len(self) == 0:
            return np.zeros(0)
        m = np.stack([np.fmin(self.columns[f"margin_{n}"], 0.0) for n in self.check_names])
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

    def _detail(self, name: str, row: dict[str, float]) -> str:
        req, load = self.requirements, self.load
        if isinstance(load, StageLoads):
            segments = column_segments(load.strokes, load.L0, req.buckling.rod_extra)
            return stage_detail(name, row, req, load, segments)
        return two_stage_detail(name, row, req, load)

    def verdict(self, i: int) -> DesignVerdict:
        """All checks of candidate ``i``, each with its margin and detail."""
        row = {k: float(v[i]) for k, v in self.columns.items()}
        outcomes = tuple(
            CheckOutcome(
                name=c.name,
                concern=c.concern,
                passed=bool(_passes(c, np.asarray(row[f"margin_{c.name}"]))),
                margin=row[f"margin_{c.name}"],
                detail=self._detail(c.name, row),
            )
            for c in self.checks
        )
        d = tuple(row[f"d{k}"] for k in range(1, 2 * self.n_stages + 1))
        warn = standards.series_warnings(*d) if len(d) == 4 else nstage.series_warnings(d)
        return DesignVerdict(
            d, feasible=all(o.passed for o in outcomes), checks=outcomes, metrics=row, warnings=tuple(warn)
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


def _stage_screen(req: StageRequirements, diameters: tuple[Any, ...], near: int | None) -> Screen:
    """The N-stage screen of the given diameters, or of the candidate tree's designs."""
    loads = stage_loads(req.beam_parameters(), req.strokes)
    space = None
    if diameters:
        cols = tuple(np.atleast_1d(np.asarray(v, dtype=float)) for v in diameters)
    else:
        cols, space = nscreen.candidates(req, near or req.objective.top)
    columns = nscreen.evaluate(req, loads, cols, req.strokes, req.dead_length)
    return Screen(req, loads, columns, checks=nscreen.stage_checks(req.n_stages), space=space)


def screen(req: Requirements, *diameters: Any, near: int | None = None) -> Screen:
    """Screen designs against every check.

    Parameters
    ----------
    req : Requirements
        The erecting system's requirements (:class:`~dathc.design.requirements.StageRequirements`
        for N >= 3 stages).
    *diameters : array_like, optional
        ``d1 .. d2N`` [m] of the designs to screen, one array each; by default every candidate:
        :func:`candidates` for two stages, the tree of :func:`dathc.design.nscreen.candidates` for N >= 3.
    near : int, optional
        N >= 3: when no standard nesting meets the overspeed constraint, screen this many nearest
        to it (default ``objective.top``).

    Raises
    ------
    ValueError
        When ``diameters`` are given but not 2N arrays.
    """
    n = req.n_stages
    if diameters and len(diameters) != 2 * n:
        raise ValueError(f"diameters: expected {2 * n} arrays (d1 .. d{2 * n}) for {n} stages, got {len(diameters)}")
    if isinstance(req, StageRequirements):
        if req.constraint.overspeed == "envelope":
            raise DesignError(
                f'constraint.overspeed: "envelope" takes two stages (stages = {n}); use "constraint", and '
                "`dathc assess` on the rig of a chosen design"
            )
        return _stage_screen(req, diameters, near)
    if not diameters:
        arrays = candidates(req.walls.tube_min)
    else:
        arrays = tuple(np.atleast_1d(np.asarray(v, dtype=float)) for v in diameters)  # type: ignore[assignment]
    load = ck.load_case(req.beam_parameters(), req.stroke.x1max)
    s = Screen(requirements=req, load=load, columns=_evaluate(req, load, *arrays))
    if req.constraint.overspeed == "envelope":
        from dathc.design.float_check import with_envelope

        return with_envelope(req, s)
    return s


def why(req: Requirements, *diameters: float) -> DesignVerdict:
    """Which checks one design passes and which it fails, by how much.

    Parameters
    ----------
    req : Requirements
        The requirements (two stages, or N with ``stages = N``).
    *diameters : float
        ``d1 .. d2N`` [m], outer to inner.

    Raises
    ------
    DesignError
        When there are not 2N diameters or they are not nested ``d1 > d2 > ... > d2N``
        (:func:`dathc.model.constraint.validate_diameters`, :func:`dathc.model.nstage.validate_diameters`).
    """
    n = req.n_stages
    if len(diameters) != 2 * n:
        raise DesignError(f"diameters: expected {2 * n} (d1 .. d{2 * n}) for stages = {n}, got {len(diameters)}")
    if n == 2:
        constraint.validate_diameters(*diameters)
    else:
        nstage.validate_diameters(diameters)
    return screen(req, *([d] for d in diameters)).verdict(0)
