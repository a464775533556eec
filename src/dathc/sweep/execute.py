"""Where the batches run: local processes (the default, no set-up) or a Dask cluster.

``scheduler`` is None (a pool of local processes, one per core or ``jobs``), ``"local:N"`` (a Dask
``LocalCluster`` of N single-threaded worker processes, started and stopped here) or the address of
a running Dask scheduler (``"tcp://HOST:8786"``). Each batch's rows come back through ``on_rows`` as
soon as the batch finishes, in the order batches finish.

A local worker that dies stops the pool (what finished is kept; the rest is run by the next
attempt). On a Dask cluster the scheduler runs a dead worker's batches again on the others; a batch
that has killed :data:`ALLOWED_FAILURES` workers is given up and reported in :attr:`Outcome.lost`.
Ctrl-C (KeyboardInterrupt) stops the workers at once and is raised again; rows already passed to
``on_rows`` are kept by the caller.
"""

from __future__ import annotations

import os
import re
import signal
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from dathc.sweep.worker import BatchJob, run_batch

ALLOWED_FAILURES = 3
"""Workers a Dask batch may lose (killed while running it) before it is given up (Dask's default)."""
CONNECT_TIMEOUT = 20.0
"""Seconds to wait for a Dask scheduler to answer [s]."""
_LOCAL = re.compile(r"^local:(\d{1,4})$")

OnRows = Callable[[list[dict[str, Any]]], None]


@dataclass
class Outcome:
    """What became of the batches.

    Attributes
    ----------
    lost : list of int
        Samples of batches given up (their workers died, or the pool broke); run again to finish them.
    problems : list of str
        One line per reason a batch was given up.
    """

    lost: list[int] = field(default_factory=list)
    problems: list[str] = field(default_factory=list)

    def give_up(self, job: BatchJob, why: str) -> None:
        """Record a batch that did not finish."""
        self.lost += [r.sample for r in job.runs]
        if why not in self.problems:
            self.problems.append(why)


def check_scheduler(text: str | None) -> str | None:
    """The ``--scheduler`` value, checked: None, ``local:N`` (N >= 1) or a scheduler address.

    Raises
    ------
    ValueError
        One line naming the option and the forms it takes.
    """
    if text is None:
        return None
    t = text.strip()
    m = _LOCAL.match(t)
    if m and int(m.group(1)) >= 1:
        return t
    if re.match(r"^(tcp|tls|ws|wss|inproc)://\S+$", t) or re.match(r"^[\w.\-]+:\d{1,5}$", t):
        return t
    raise ValueError(f"--scheduler: expected local:N (N workers on this machine) or tcp://HOST:PORT, got {text!r}")


def workers_of(scheduler: str | None, jobs: int | None) -> int:
    """How many workers a local scheduler has (for the batch size); a cluster is asked once connected."""
    if scheduler is not None and _LOCAL.match(scheduler):
        return int(scheduler.split(":")[1])
    return max(1, jobs or os.cpu_count() or 1)


def _worker_init(parent_fds: tuple[int, ...] = ()) -> None:
    """Local workers leave Ctrl-C and SIGTERM to the parent, which stops them, and close their copies
    of the parent's ``parent_fds`` (the store's lock): a worker orphaned by a killed parent, finishing
    its batch, must not hold the lock that the resumed study needs."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    for fd in parent_fds:
        try:
            os.close(fd)
        except OSError:
            pass


def run_local(jobs: Sequence[BatchJob], workers: int, on_rows: OnRows, parent_fds: tuple[int, ...] = ()) -> Outcome:
    """Run the batches over ``workers`` local processes (in this process for one worker); the workers
    close their copies of ``parent_fds`` (:func:`_worker_init`)."""
    outcome = Outcome()
    if workers <= 1:
        for job in jobs:
            on_rows(run_batch(job))
        return outcome
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    # only a forked worker holds copies of the parent's descriptors under the same numbers
    fds = parent_fds if multiprocessing.get_start_method() == "fork" else ()
    ex = ProcessPoolExecutor(max_workers=workers, initializer=_worker_init, initargs=(fds,))
    pending: dict[Future[list[dict[str, Any]]], BatchJob] = {}
    try:
        pending = {ex.submit(run_batch, job): job for job in jobs}
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in finished:
                job = pending.pop(fut)
                try:
                    rows = fut.result()
                except BrokenProcessPool:
                    outcome.give_up(job, "a worker process died (killed, or out of memory?)")
                    continue
                on_rows(rows)
    except KeyboardInterrupt:
        for proc in list((getattr(ex, "_processes", None) or {}).values()):
            proc.kill()
        raise
    finally:
        ex.shutdown(wait=True, cancel_futures=True)
    return outcome


class Cluster:
    """A Dask client on a scheduler address, or on a LocalCluster started for ``local:N``; closed on exit.

    Raises
    ------
    OSError
        When no scheduler answers at the address (one line naming it).
    """

    def __init__(self, scheduler: str) -> None:
        self.scheduler = scheduler
        self.cluster: Any = None
        self.client: Any = None

    def __enter__(self) -> Cluster:
        from distributed import Client, LocalCluster

        m = _LOCAL.match(self.scheduler)
        try:
            if m:
                self.cluster = LocalCluster(
                    n_workers=int(m.group(1)), threads_per_worker=1, processes=True, dashboard_address=None
                )
                self.client = Client(self.cluster)
            else:
                self.client = Client(self.scheduler, timeout=CONNECT_TIMEOUT)
        except (OSError, TimeoutError) as exc:
            self.__exit__()
            raise OSError(f"--scheduler {self.scheduler}: no Dask scheduler answered ({_line(exc)})") from None
        return self

    def workers(self) -> int:
        """Threads of all the cluster's workers now (at least 1)."""
        info = self.client.scheduler_info()
        return max(1, sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()))

    def __exit__(self, *exc: Any) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        if self.cluster is not None:
            self.cluster.close()
            self.cluster = None


def _line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def run_dask(jobs: Sequence[BatchJob], cluster: Cluster, on_rows: OnRows) -> Outcome:
    """Run the batches on the cluster; rows come back as batches finish."""
    from distributed import as_completed

    outcome = Outcome()
    client = cluster.client
    futures = [client.submit(run_batch, job, pure=False) for job in jobs]
    which = {f.key: job for f, job in zip(futures, jobs, strict=True)}
    try:
        for fut in as_completed(futures):
            job = which[fut.key]
            if fut.status == "error":
                exc = fut.exception()
                kind = type(exc).__name__
                why = (
                    f"its workers died {ALLOWED_FAILURES} times while running it"
                    if kind == "KilledWorker"
                    else f"{kind}: {_line(exc)}"
                )
                outcome.give_up(job, why)
            else:
                on_rows(fut.result())
            fut.release()
    except KeyboardInterrupt:
        client.cancel(futures)
        raise
    return outcome
