"""The plan of a sweep: every run, its factor values [SI] and its ``run_id``.

The plan follows from the sweep file alone (the seed included), so the same file always gives the
same runs in the same order; a store is resumed by the runs' ``sample`` numbers, and each row's
``run_id`` (a hash of the base, the run's values and the dathc version) says which parameters it ran.
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from dathc.sweep.factors import MAX_LEVELS, Factor
from dathc.sweep.sampling import grid_points, saltelli_base, saltelli_points, unit_points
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
    return _values(sweep.method, sweep.samples, sweep.seed, sweep.factors)


def _values(method: str, samples: int, seed: int, factors: Sequence[Factor]) -> np.ndarray:
    if method == "list":
        return np.column_stack([np.asarray(f.values, dtype=float) for f in factors])
    if method == "grid":
        return np.asarray(grid_points([f.grid() for f in factors]), dtype=float).reshape(samples, len(factors))
    if method == "saltelli":  # samples counts the runs: base (d + 2)
        u = saltelli_points(saltelli_base(samples, len(factors)), len(factors), seed)
    else:
        u = unit_points(method, samples, len(factors), seed)
    cols = [f.at(u[:, j]) for j, f in enumerate(factors)]
    return np.column_stack(cols) if cols else np.empty((samples, 0))


def make_plan(sweep: Sweep) -> list[Run]:
    """Every run of the sweep, in order."""
    from dathc._version import __version__

    values = design_values(sweep)
    keys, base = sweep.keys, sweep.base_hash
    return [Run(i, run_id(__version__, base, keys, row), tuple(float(v) for v in row)) for i, row in enumerate(values)]


def planned_ids(settings: dict[str, Any]) -> dict[int, str]:
    """The plan of a store's resolved sweep (its marker's settings): sample -> run_id.

    Made from the settings alone (the factors, method, samples, seed, the base's hash and the dathc
    version that wrote the store), so a store's plan is known without its sweep or base file.

    Raises
    ------
    ConfigError
        Settings that do not describe a sweep (an edited marker), naming the key.
    """
    from dathc.errors import ConfigError
    from dathc.sweep.factors import read_factor
    from dathc.sweep.keys import parse_key
    from dathc.sweep.sampling import MAX_RUNS

    def text(key: str) -> str:
        v = settings.get(key)
        if not isinstance(v, str):
            raise ConfigError(f"{key}: the store's marker holds {v!r}, not a text (an edited marker?)")
        return v

    def whole(key: str, most: int) -> int:
        v = settings.get(key)
        if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= most:
            raise ConfigError(f"{key}: the store's marker holds {v!r}, not a sweep's {key} (an edited marker?)")
        return v

    table = settings.get("factors")
    if not isinstance(table, dict) or not table:
        raise ConfigError("factors: the store's marker holds no factors (an edited marker?)")
    method, version, base = text("method"), text("dathc"), text("base_sha256")
    samples, seed = whole("samples", MAX_RUNS), whole("seed", 2**63 - 1)
    most = MAX_RUNS if method == "list" else MAX_LEVELS
    factors = [read_factor(parse_key(k), spec, most_values=most) for k, spec in table.items()]
    values = _values(method, samples, seed, factors)
    keys = [f.key for f in factors]
    return {i: run_id(version, base, keys, row) for i, row in enumerate(values)}


def batches(runs: Sequence[Run], size: int) -> Iterator[list[Run]]:
    """The runs in consecutive batches of ``size`` (the last may be smaller)."""
    for i in range(0, len(runs), size):
        yield list(runs[i : i + size])


def batch_size(n_runs: int, workers: int, most: int = 200) -> int:
    """Runs per batch: about 8 batches per worker (load balance, little lost to a kill), at most ``most``."""
    return max(1, min(most, -(-n_runs // max(1, 8 * workers))))
