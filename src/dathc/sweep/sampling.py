"""Sampling designs: points in the unit hypercube, and the full grid.

``random`` draws independent uniform points; ``lhs`` is a Latin hypercube (each factor's range cut
into ``n`` equal strata, one point in each); ``sobol`` a scrambled Sobol' sequence (balanced best
when ``n`` is a power of two); ``saltelli`` Saltelli's design for Sobol' sensitivity indices (SALib's
``SALib.sample.sobol``: ``n`` base points, ``n (d + 2)`` runs, :func:`saltelli_points`). The same seed
gives the same points; nothing global is touched (each design has its own generator).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

METHODS = ("grid", "random", "lhs", "sobol", "saltelli", "list")
"""The sampling methods of a sweep file: ``list`` runs the rows of the factors' value lists as given."""
MAX_RUNS = 10_000_000
"""Most runs in one sweep (a hard limit: the plan of 10 million runs alone holds about 5 GB)."""
RUN_BUDGET = 1_000_000
"""Most runs planned without ``allow_large`` (``dathc sweep --allow-large``): the plan then holds about
0.5 GB and takes about 8 s to make (:func:`dathc.sweep.spec.check_size`)."""


def _qmc(cls: Any, d: int, seed: int) -> Any:
    """A scipy.stats.qmc engine with its own generator (the keyword is ``rng`` from scipy 1.15 on)."""
    rng = np.random.default_rng(seed)
    try:
        return cls(d=d, scramble=True, rng=rng)
    except TypeError:  # pragma: no cover - scipy before 1.15
        return cls(d=d, scramble=True, seed=rng)


def unit_points(method: str, n: int, d: int, seed: int) -> NDArray[np.float64]:
    """``n`` points in [0, 1)^d of the design ``method`` (``random``, ``lhs`` or ``sobol``).

    Parameters
    ----------
    method : str
        The design.
    n, d : int
        Number of points and of factors.
    seed : int
        Seed of the design's own generator.

    Returns
    -------
    ndarray
        Shape ``(n, d)``.
    """
    if method == "random":
        return np.random.default_rng(seed).random((n, d))
    from scipy.stats import qmc

    if method == "lhs":
        return np.asarray(_qmc(qmc.LatinHypercube, d, seed).random(n), dtype=float)
    if method == "sobol":
        # the first n points of the 2^m-point sequence (m the least with 2^m >= n): the same points that
        # random(n) draws, without its warning that balance is best at a power of two
        m = (n - 1).bit_length() if n > 0 else 0
        return np.asarray(_qmc(qmc.Sobol, d, seed).random_base2(m)[:n], dtype=float)
    raise ValueError(f"method: {method!r} is not a sampling design (choose random, lhs or sobol)")


def saltelli_runs(base: int, d: int) -> int:
    """Runs of a Saltelli design of ``base`` base points over ``d`` factors: ``base (d + 2)``.

    Each base point is a block of ``d + 2`` runs: A, the ``d`` points of A with one factor taken from
    B, and B (first-order and total indices; no second-order ones).
    """
    return base * (d + 2)


def saltelli_base(runs: int, d: int) -> int:
    """The base points of a Saltelli design of ``runs`` runs over ``d`` factors (the inverse of
    :func:`saltelli_runs`)."""
    return runs // (d + 2)


def saltelli_points(base: int, d: int, seed: int) -> NDArray[np.float64]:
    """Saltelli's design in [0, 1)^d: SALib's ``SALib.sample.sobol.sample`` (scrambled Sobol' base
    sequence of ``2 d`` dimensions, no second-order rows), in the order ``SALib.analyze.sobol`` reads.

    Parameters
    ----------
    base : int
        Base points ``N``, a power of two (the Sobol' sequence's balance).
    d : int
        Number of factors.
    seed : int
        Seed of the scrambling's own generator.

    Returns
    -------
    ndarray
        Shape ``(base (d + 2), d)``.
    """
    from SALib.sample import sobol

    problem = {"num_vars": d, "names": [f"x{j}" for j in range(d)], "bounds": [[0.0, 1.0]] * d}
    u = sobol.sample(problem, base, calc_second_order=False, scramble=True, seed=np.random.default_rng(seed))
    return np.asarray(u, dtype=float).reshape(saltelli_runs(base, d), d)


def grid_size(levels: Sequence[Sequence[float]]) -> int:
    """Number of points of the full grid over ``levels``."""
    size = 1
    for lv in levels:
        size *= len(lv)
    return size


def grid_points(levels: Sequence[Sequence[float]]) -> list[tuple[float, ...]]:
    """Every combination of the levels, the last factor varying fastest."""
    return [tuple(p) for p in itertools.product(*levels)]
