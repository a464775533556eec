"""The design screen: every nesting of standard diameters against every check, vectorised.

One screen for N = 2..6 stages: :func:`screen` evaluates the checks of
:func:`dathc.design.nscreen.stage_checks` on NumPy arrays at once (:func:`dathc.design.nscreen.evaluate`);
two stages (the paper's cylinder) are N = 2 of it, with the paper's column names S1-S4 besides
the stage-k ones. The candidates: for two stages every nesting of the standard series,
:func:`candidates` (d1, d3 from the bore series and d2, d4 from the rod series of GB/T 2348,
:mod:`dathc.model.standards`, ``d1 > d2 > d3 > d4`` with the minimum stage-1 tube wall); for
N >= 3 those the stage-by-stage tree of :mod:`dathc.design.tree` keeps. :func:`why` explains one
design. Margins are dimensionless and a check passes when its margin is >= 0 (> 0 for the two
overspeed checks, whose inequalities are strict).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.design import nscreen
from dathc.design.details import stage_detail, two_stage_detail
from dathc.design.margins import CheckSpec, passes
from dathc.design.objectives import OBJECTIVES
from dathc.design.requirements import Requirements
from dathc.design.stages import StageLoads, column_segments, stage_loads
from dathc.errors import DesignError
from dathc.model import nstage, standards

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


CHECKS: tuple[CheckSpec, ...] = nscreen.stage_checks(2, closed_length=False)
"""The checks of a two-stage design (the paper's cylinder): N = 2 of :func:`~dathc.design.nscreen.stage_checks`."""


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

    ``load`` is the :class:`~dathc.design.stages.StageLoads` (the stage ranges and their extreme
    loads); ``checks`` are the checks screened; ``space`` says, for N >= 3, what the candidate tree
    held (None for two stages and for given diameters).
    """

    requirements: Requirements
    load: StageLoads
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
        return passes(spec, m) | np.isnan(m)  # NaN: not evaluated (the float check, dathc.design.float_check)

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
        if self.n_stages == 2:  # the paper's wording for its two stages (S1-S4, x1max + x12max)
            return two_stage_detail(name, row, req, load)
        segments = column_segments(load.strokes, load.L0, req.buckling.rod_extra)
        return stage_detail(name, row, req, load, segments)

    def verdict(self, i: int) -> DesignVerdict:
        """All checks of candidate ``i``, each with its margin and detail."""
        row = {k: float(v[i]) for k, v in self.columns.items()}
        outcomes = tuple(
            CheckOutcome(
                name=c.name,
                concern=c.concern,
                passed=bool(passes(c, np.asarray(row[f"margin_{c.name}"]))),
                margin=row[f"margin_{c.name}"],
                detail=self._detail(c.name, row),
            )
            for c in self.checks
        )
        d = tuple(row[f"d{k}"] for k in range(1, 2 * self.n_stages + 1))
        warn = nstage.series_warnings(d)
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


def screen(req: Requirements, *diameters: Any, near: int | None = None) -> Screen:
    """Screen designs against every check.

    Parameters
    ----------
    req : Requirements
        The erecting system's requirements (N = ``req.n_stages`` stages).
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
    DesignError
        ``constraint.overspeed = "envelope"`` with N >= 3 stages.
    """
    n = req.n_stages
    if diameters and len(diameters) != 2 * n:
        raise ValueError(f"diameters: expected {2 * n} arrays (d1 .. d{2 * n}) for {n} stages, got {len(diameters)}")
    envelope = req.constraint.overspeed == "envelope"
    if envelope and n != 2:  # the envelope's rig (dathc.design.verify.rig) is evaluated for two stages only
        raise DesignError(
            f'constraint.overspeed: "envelope" takes two stages (stages = {n}); use "constraint", and '
            "`dathc assess` on the rig of a chosen design"
        )
    loads = stage_loads(req.beam_parameters(), req.strokes)
    space = None
    if diameters:
        cols = tuple(np.atleast_1d(np.asarray(v, dtype=float)) for v in diameters)
    elif n == 2:  # every two-stage nesting (38,644) is screened, the infeasible ones too (the closest designs)
        cols = candidates(req.walls.tube_min)
    else:
        cols, space = nscreen.candidates(req, near or req.objective.top)
    columns = nscreen.evaluate(req, loads, cols, req.strokes, req.dead_length)
    checks = nscreen.stage_checks(n, closed_length=req.dead_length is not None)
    s = Screen(req, loads, columns, checks=checks, space=space)
    if envelope:
        from dathc.design.float_check import with_envelope

        return with_envelope(req, s)
    return s


def why(req: Requirements, *diameters: float) -> DesignVerdict:
    """Which checks one design passes and which it fails, by how much.

    Parameters
    ----------
    req : Requirements
        The requirements (N = ``req.n_stages`` stages).
    *diameters : float
        ``d1 .. d2N`` [m], outer to inner.

    Raises
    ------
    DesignError
        When there are not 2N diameters or they are not nested ``d1 > d2 > ... > d2N``
        (:func:`dathc.model.nstage.validate_diameters`).
    """
    n = req.n_stages
    if len(diameters) != 2 * n:
        raise DesignError(f"diameters: expected {2 * n} (d1 .. d{2 * n}) for stages = {n}, got {len(diameters)}")
    nstage.validate_diameters(diameters)
    return screen(req, *([d] for d in diameters)).verdict(0)
