"""Parameter studies and Monte Carlo: many runs of one system, described in a sweep file.

A sweep file (docs/sweep.md) names a base system file, a sampling method (grid, random, lhs,
sobol, saltelli, list) and the factors that vary; :func:`run` runs it on local cores or a Dask
cluster into a resumable store (``STORE/results/``, a Parquet dataset), and :func:`load` reads a
store back.

Modules: :mod:`~dathc.sweep.keys` (factor keys and how a value [SI] enters a run's system),
:mod:`~dathc.sweep.factors` (discrete, range, distribution, series), :mod:`~dathc.sweep.sampling`
(the designs), :mod:`~dathc.sweep.spec` (the sweep file), :mod:`~dathc.sweep.plan` (runs and their
ids), :mod:`~dathc.sweep.worker` (a batch on a worker), :mod:`~dathc.sweep.store` (the store),
:mod:`~dathc.sweep.execute` (local processes through :mod:`dathc.batch`, or Dask),
:mod:`~dathc.sweep.study` (the engine), :mod:`~dathc.sweep.summary` (what the results say) and
:mod:`~dathc.sweep.sensitivity` (a saltelli sweep's Sobol' indices, SALib).
"""

from __future__ import annotations

import os
from typing import Any

__all__ = ["load", "run"]


def run(
    sweep_file: str | os.PathLike[str],
    out: str | os.PathLike[str],
    *,
    scheduler: str | None = None,
    jobs: int | None = None,
    batch: int | None = None,
    allow_large: bool = False,
) -> Any:
    """Run a sweep file into the store ``out`` (resuming it) and return the store's results.

    Parameters
    ----------
    sweep_file : path
        The sweep file.
    out : path
        The store.
    scheduler : str, optional
        None (local processes), ``"local:N"`` (a Dask LocalCluster) or ``"tcp://HOST:PORT"``.
    jobs : int, optional
        Local processes (default: all cores).
    batch : int, optional
        Runs per batch.
    allow_large : bool
        Run a sweep past the size budget (:func:`dathc.sweep.spec.check_size`), refused without it.

    Returns
    -------
    pandas.DataFrame
        One row per run (:func:`load`).
    """
    from dathc.sweep.store import load as load_store
    from dathc.sweep.study import run_sweep

    run_sweep(sweep_file, out, scheduler=scheduler, jobs=jobs, batch=batch, allow_large=allow_large)
    return load_store(out)


def load(store: str | os.PathLike[str]) -> Any:
    """The results of a store as a DataFrame, one row per finished run, ordered by ``sample``."""
    from dathc.sweep.store import load as load_store

    return load_store(store)
