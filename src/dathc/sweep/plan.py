"""The plan of a sweep: every run, its factor values [SI] and its ``run_id``.

The plan follows from the sweep file alone (the seed included), so the same file always gives the
same runs in the same order; a store is resumed by the runs' ``sample`` numbers, and each row's
``run_id`` (a hash of the base, the run's values and the dathc version) says which parameters it ran.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from dathc.sweep.sampling import grid_points, unit_points
from dathc.sweep.spec import Sweep


@dataclass(frozen=True)
class Run:
    """One planned run.

    Attributes
    ----------
    sample : int
        Its number in the plan, from 0.
    run_id : str
        16 hex digits: a hash of the dathc version, the base system and the values.
    values : tuple of float
        The factors' values [SI], in the sweep's factor order.
    """

    sample: int
    run_id: str
    values: tuple[float, ...]


def run_id(version: str, base_hash: str, keys: Sequence[str], values: Sequence[float]) -> str:
    """The hash that names a run's parameters (exact: each value by its bits)."""
    text = "\n".join([version, base_hash, *(f"{k}={float(v).hex()}" for k, v in zip(keys, values, strict=True))])
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def design_values(sweep: Sweep) -> np.ndarray:
    """The factors' values of every run [SI], shape ``(samples, factors)``."""
    if sweep.method == "list":
        return np.column_stack([np.asarray(f.values, dtype=float) for f in sweep.factors])
    if sweep.method == "grid":
        return np.asarray(grid_points([f.grid() for f in sweep.factors]), dtype=float).reshape(
            sweep.samples, len(sweep.factors)
        )
    u = unit_points(sweep.method, sweep.samples, len(sweep.factors), sweep.seed)
    cols = [f.at(u[:, j]) for j, f in enumerate(sweep.factors)]
    return np.column_stack(cols) if cols else np.empty((sweep.samples, 0))


def make_plan(sweep: Sweep) -> list[Run]:
    """Every run of the sweep, in order."""
    from dathc._version import __version__

    values = design_values(sweep)
    keys, base = sweep.keys, sweep.base_hash
    return [Run(i, run_id(__version__, base, keys, row), tuple(float(v) for v in row)) for i, row in enumerate(values)]


def batches(runs: Sequence[Run], size: int) -> Iterator[list[Run]]:
    """The runs in consecutive batches of ``size`` (the last may be smaller)."""
    for i in range(0, len(runs), size):
        yield list(runs[i : i + size])


def batch_size(n_runs: int, workers: int, most: int = 200) -> int:
    """Runs per batch: about 8 batches per worker (load balance, little lost to a kill), at most ``most``."""
    return max(1, min(most, -(-n_runs // max(1, 8 * workers))))
