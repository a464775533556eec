"""The N-stage candidate tree: nestings of standard diameters built stage by stage, pruned early.

A stage is a *state* ``(bore, outer diameter)``: its bore ``d(2k-1)`` from the GB/T 2348 bore series,
its tube's (or, for stage N, its rod's) outer diameter ``d(2k)`` from the rod series, ``d(2k) <
d(2k-1)`` (:mod:`dathc.model.standards`). State ``t`` may sit inside state ``s`` when its bore is
smaller than the outer diameter of ``s`` by at least two walls, ``(d_out(s) - d_bore(t))/2 >=
walls.tube_min`` (the nesting rule of :func:`dathc.model.nstage.validate_diameters` with the
minimum tube wall). A design is a chain of N states, outer to inner.

The overspeed constraint (D11 in ``docs/constraint.md``) is a condition on adjacent states only:
``C_k < C_(k+1)`` with margin, and ``lambda_(k,k+1) < lambda_max`` (D8). So the tree keeps an edge
``s -> t`` only when that pair term holds, and a state at depth k only when some chain of the
remaining ``N - k`` stages continues it. The number of chains from every state is one matrix-vector
product per level (:func:`chain_counts`), so the enumeration (:func:`enumerate_chains`) visits only
branches that end in a whole design, and counts of the unpruned space cost the same.

When no chain meets the constraint, :func:`relaxed_edges` and :func:`best_score` find the designs
nearest to meeting it: the largest smallest relative pair margin
``min_k (C_(k+1) - C_k - annulus_margin_min) / C_(k+1)`` over all chains, by dynamic programming.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from dathc.model import standards
from dathc.model.nstage import pair_lambda

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
IntArray = NDArray[np.int64]

ROUND_OFF = 1e-12
"""Tolerance of the pruning tests: a pair term within round-off of its bound is kept, and the
screen's own check decides (no design that passes a check is ever cut)."""
ENUMERATION_MAX = 5_000_000
"""Most designs :func:`enumerate_chains` builds at once (each one row of 2N diameters)."""


@dataclass(frozen=True)
class StageGrid:
    """Every state of one stage and which may nest in which, for the standard series.

    Attributes
    ----------
    bore, outer : ndarray
        ``d(2k-1)`` and ``d(2k)`` of each state [m].
    tube_min : float
        The least tube wall ``(d(2k) - d(2k+1))/2`` [m].
    """

    bore: FloatArray
    outer: FloatArray
    tube_min: float

    @cached_property
    def B(self) -> FloatArray:
        """``B = pi d(2k-1)^2 / 4`` of each state [m^2] (the bore the stage slides in)."""
        return np.asarray(np.pi / 4.0 * self.bore**2, dtype=float)

    @cached_property
    def C(self) -> FloatArray:
        """``C = pi (d(2k-1)^2 - d(2k)^2) / 4`` of each state [m^2] (its annulus)."""
        return np.asarray(np.pi / 4.0 * (self.bore**2 - self.outer**2), dtype=float)

    @cached_property
    def nests(self) -> BoolArray:
        """``nests[s, t]``: state t may be the stage inside state s (smaller bore, wall >= tube_min)."""
        inner_bore = self.bore[None, :]
        outer = self.outer[:, None]
        return np.asarray((inner_bore < outer) & (0.5 * (outer - inner_bore) >= self.tube_min - ROUND_OFF))

    def pair_score(self, annulus_margin_min: float) -> FloatArray:
        """``[s, t]``: the relative pair margin ``(C_t - C_s - min) / C_t`` [-] of state t inside s.

        Positive exactly when the pair term of the constraint holds with ``annulus_margin_min`` [m^2];
        for N = 2 the screen's ``margin_annulus``.
        """
        C = self.C
        return np.asarray((C[None, :] - C[:, None] - annulus_margin_min) / C[None, :], dtype=float)

    def pair_lambda(self) -> FloatArray:
        """``[s, t]``: the generalised structural parameter ``lambda`` of the pair (D8) [-]."""
        return np.asarray(pair_lambda(self.B[:, None], self.B[None, :], self.C[:, None], self.C[None, :]), dtype=float)


def stage_grid(tube_min: float) -> StageGrid:
    """Every standard ``(bore, outer)`` state with ``outer < bore``, bores ascending."""
    B, R = standards.bores(), standards.rods()
    ib, jr = np.nonzero(R[None, :] < B[:, None])
    return StageGrid(bore=B[ib], outer=R[jr], tube_min=float(tube_min))


def constraint_edges(grid: StageGrid, lambda_max: float, annulus_margin_min: float) -> BoolArray:
    """``[s, t]``: t may nest in s and the pair meets the constraint (margin > min, lambda < lambda_max)."""
    ok = grid.nests & (grid.pair_score(annulus_margin_min) > -ROUND_OFF)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = grid.pair_lambda()
    return np.asarray(ok & (lam < lambda_max + ROUND_OFF), dtype=bool)


def relaxed_edges(grid: StageGrid, annulus_margin_min: float, threshold: float) -> BoolArray:
    """``[s, t]``: t may nest in s and the relative pair margin is at least ``threshold`` [-]."""
    return np.asarray(grid.nests & (grid.pair_score(annulus_margin_min) >= threshold), dtype=bool)


def chain_counts(edges: BoolArray, n_stages: int) -> list[IntArray]:
    """``counts[k][s]``: the chains of stages ``k+1 .. N`` (0-based k) that begin with state s.

    ``counts[N-1] = 1``; ``counts[k] = edges @ counts[k+1]``: one matrix-vector product per level.
    """
    e = edges.astype(np.int64)
    counts = [np.ones(edges.shape[0], dtype=np.int64)]
    for _ in range(n_stages - 1):
        counts.insert(0, np.asarray(e @ counts[0], dtype=np.int64))
    return counts


def count_chains(edges: BoolArray, n_stages: int) -> int:
    """How many N-stage designs the edges allow."""
    return int(chain_counts(edges, n_stages)[0].sum())


def enumerate_chains(edges: BoolArray, n_stages: int, limit: int = ENUMERATION_MAX) -> IntArray:
    """Every chain of N states the edges allow, as rows of state indices, outer to inner.

    The tree is built level by level on NumPy arrays; a branch is expanded only into states from
    which the remaining stages can still be completed (``chain_counts > 0``), so no work is spent on
    branches that die.

    Raises
    ------
    ValueError
        When the chains number more than ``limit``.
    """
    counts = chain_counts(edges, n_stages)
    total = int(counts[0].sum())
    if total > limit:
        raise ValueError(f"{total} designs: more than the {limit} the screen builds at once")
    paths = np.flatnonzero(counts[0] > 0).astype(np.int64)[:, None]
    for k in range(1, n_stages):
        live = edges[paths[:, -1]] & (counts[k] > 0)[None, :]
        row, nxt = np.nonzero(live)
        paths = np.column_stack([paths[row], nxt.astype(np.int64)])
    return np.asarray(paths, dtype=np.int64)


def best_score(grid: StageGrid, annulus_margin_min: float, n_stages: int) -> float:
    """The largest smallest relative pair margin any N-stage nesting reaches [-] (``-inf``: none nests).

    Dynamic programming on ``V_k(s) = max_t min(score(s, t), V_(k+1)(t))`` over the nesting edges,
    ``V_N = +inf``.
    """
    score = np.where(grid.nests, grid.pair_score(annulus_margin_min), -np.inf)
    v = np.full(grid.bore.size, np.inf)
    for _ in range(n_stages - 1):
        v = np.max(np.minimum(score, v[None, :]), axis=1)
    return float(np.max(v))


def nearest_threshold(grid: StageGrid, annulus_margin_min: float, n_stages: int, want: int) -> float:
    """The largest threshold [-] at which at least ``want`` nestings reach that relative pair margin.

    Bisection on the threshold between the lowest pair score and :func:`best_score` (the count is
    monotone in it); returns ``-inf`` when fewer than ``want`` nestings exist at all.
    """
    if count_chains(grid.nests, n_stages) < want:
        return -np.inf
    score = grid.pair_score(annulus_margin_min)
    hi = best_score(grid, annulus_margin_min, n_stages)
    lo = float(np.min(score[grid.nests]))
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if count_chains(relaxed_edges(grid, annulus_margin_min, mid), n_stages) >= want:
            lo = mid
        else:
            hi = mid
    return lo


def chain_diameters(grid: StageGrid, chains: IntArray) -> tuple[FloatArray, ...]:
    """The 2N diameter columns ``d1 .. d2N`` [m] of the chains (rows of state indices)."""
    cols: list[FloatArray] = []
    for k in range(chains.shape[1]):
        cols += [grid.bore[chains[:, k]], grid.outer[chains[:, k]]]
    return tuple(np.asarray(c, dtype=float) for c in cols)
