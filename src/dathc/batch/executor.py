"""Run a batch of tasks in this process or over local worker processes that die with their parent.

:func:`run_pool` is the one executor: it calls ``fn(*args)`` for each task, in this process for one
worker, else over a :class:`~concurrent.futures.ProcessPoolExecutor` whose workers ignore Ctrl-C and
SIGTERM and die with this process (:func:`dathc.children.worker_init`), and hands each task's
outcome to ``on_done`` as soon as it finishes, in the order tasks finish. Ctrl-C, SIGTERM or an
exception of ``on_done`` kills the workers at once and is raised again; what ``on_done`` was given
before is the caller's to keep.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from dathc.children import kill_workers, pool_args, signals_held, worker_init

R = TypeVar("R")

WORKERS_PER_CORE = 4
"""Local workers (``--jobs``, ``local:N``) allowed per core of this machine: at most
``WORKERS_PER_CORE * os.cpu_count()`` (more only queue behind each other, each with its memory)."""

Getter = Callable[[], Any]
"""A finished task's outcome: returns its result, or raises what the task raised (a
:class:`~concurrent.futures.process.BrokenProcessPool` when its worker died)."""
OnDone = Callable[[int, Getter], None]
"""Called with a task's index and its :data:`Getter` as each task finishes."""


def max_workers() -> int:
    """The most local workers this machine takes: :data:`WORKERS_PER_CORE` per core."""
    return WORKERS_PER_CORE * max(1, os.cpu_count() or 1)


def check_workers(n: int, option: str) -> int:
    """A local worker count, checked: 1 to :func:`max_workers`.

    Raises
    ------
    ValueError
        One line naming ``option``, the range and the cores.
    """
    most, cores = max_workers(), max(1, os.cpu_count() or 1)
    if not 1 <= n <= most:
        raise ValueError(
            f"{option}: {n} workers; give 1 to {most} ({WORKERS_PER_CORE} per core, this machine has {cores})"
        )
    return n


def run_pool(
    fn: Callable[..., Any],
    tasks: Sequence[tuple[Any, ...]],
    workers: int,
    on_done: OnDone,
    *,
    parent_fds: tuple[int, ...] = (),
) -> None:
    """Run ``fn(*args)`` for each ``args`` of ``tasks`` over ``workers`` processes.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled by name for the workers).
    tasks : sequence of tuple
        The arguments of each call.
    workers : int
        Worker processes; one (or fewer) runs every task here, in order.
    on_done : callable
        ``on_done(index, get)`` as each task finishes: ``get()`` returns its result or raises its error.
    parent_fds : tuple of int
        Descriptors of this process that a forked worker closes (:func:`dathc.children.worker_init`).
    """
    if not tasks:
        return
    if workers <= 1:
        for i, args in enumerate(tasks):
            on_done(i, _call(fn, args))
        return
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

    # only a forked worker holds copies of the parent's descriptors under the same numbers
    fds = parent_fds if multiprocessing.get_start_method() == "fork" else ()
    ex = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), initializer=worker_init, initargs=pool_args(fds))
    pending: dict[Future[Any], int] = {}
    try:
        with signals_held():  # the workers are forked here; a Ctrl-C meanwhile is raised after
            pending = {ex.submit(fn, *args): i for i, args in enumerate(tasks)}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                on_done(pending.pop(fut), fut.result)
    except BaseException:  # Ctrl-C, SIGTERM, or on_done failed: the workers stop now
        kill_workers(ex)
        raise
    finally:
        with signals_held():  # a second Ctrl-C must not break the shutdown into a traceback
            ex.shutdown(wait=True, cancel_futures=True)


def _call(fn: Callable[..., Any], args: tuple[Any, ...]) -> Getter:
    """The :data:`Getter` of a task run here: it runs when asked."""

    def get() -> Any:
        return fn(*args)

    return get


def pool_map(fn: Callable[..., R], tasks: Sequence[tuple[Any, ...]], workers: int) -> list[R]:
    """Every task's result, in the order of ``tasks`` (:func:`run_pool`); the first error raised stops
    the rest and is raised."""
    out: dict[int, R] = {}

    def done(i: int, get: Getter) -> None:
        out[i] = get()

    run_pool(fn, tasks, workers, done)
    return [out[i] for i in range(len(tasks))]
