"""The simulations of the web checker: a bounded pool of worker processes and the jobs it runs.

Every simulation (and every figure or CSV file of a finished run) runs in one of ``workers``
processes (``concurrent.futures.ProcessPoolExecutor``, started by ``spawn`` so that no thread of the
server is copied into them), never in the server's event loop. At most ``workers + queue`` tasks
are waiting or running at once; one more is refused at once with :class:`QueueFull`, which the
API answers with 503 and a ``Retry-After`` estimate: a request never waits for a place.

Progress comes back from the workers through a multiprocessing queue, read by one thread. A
finished job keeps its answer and its run for the downloads; the oldest beyond
:data:`~dathc.web.limits.JOBS_KEPT`, or older than :data:`~dathc.web.limits.JOB_TTL`, are dropped.
A worker that dies (killed, out of memory) fails the jobs it held, and a fresh pool takes over.
"""

from __future__ import annotations

import math
import multiprocessing
import queue as queue_module
import secrets
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass, field
from typing import Any

from dathc.errors import one_line
from dathc.web import limits
from dathc.web.inputs import Rig
from dathc.web.worker import init_worker, render, run_simulation, warm


class QueueFull(Exception):
    """Every worker is busy and the queue is full; try again after :attr:`retry_after` seconds."""

    def __init__(self, retry_after: int) -> None:
        super().__init__(f"the simulation queue is full; try again in {retry_after} s")
        self.retry_after = retry_after


@dataclass
class Job:
    """One simulation and what became of it.

    Attributes
    ----------
    id : str
        Unguessable id (URL-safe).
    status : str
        ``queued``, ``running``, ``done`` or ``failed``.
    t, t_end : float
        Simulated time reached and the stop time [s].
    error : str or None
        One line, for a failed job.
    answer : bytes or None
        The page's answer (JSON), for a done job.
    stored : dict or None
        The run, for the downloads.
    files : dict
        Downloads made so far, by name.
    """

    id: str
    t_end: float
    status: str = "queued"
    t: float = 0.0
    error: str | None = None
    answer: bytes | None = None
    stored: dict[str, Any] | None = None
    created: float = field(default_factory=time.monotonic)
    finished: float | None = None
    files: dict[str, bytes] = field(default_factory=dict)
    pending: dict[str, Future[bytes]] = field(default_factory=dict)

    def status_dict(self) -> dict[str, Any]:
        """``id``, ``status``, ``t``, ``t_end``, ``fraction`` and ``error`` (the answer is sent apart)."""
        return {
            "id": self.id,
            "status": self.status,
            "t": self.t,
            "t_end": self.t_end,
            "fraction": min(1.0, self.t / self.t_end) if self.t_end > 0 else 0.0,
            "error": self.error,
        }


class SimulationPool:
    """A bounded pool of worker processes running simulations and downloads.

    Parameters
    ----------
    workers : int
        Worker processes (at least 1).
    queue : int
        Tasks that may wait for a worker beyond the running ones (at least 0).
    max_wall_time : float
        Wall-time budget of one simulation [s].
    """

    def __init__(self, workers: int, queue: int, max_wall_time: float = limits.MAX_WALL_TIME) -> None:
        if workers < 1 or queue < 0:
            raise ValueError(f"workers: {workers} must be at least 1 and queue: {queue} at least 0")
        self.workers, self.queue, self.max_wall_time = workers, queue, max_wall_time
        self._ctx = multiprocessing.get_context("spawn")
        self._lock = threading.Lock()
        self._jobs: dict[str, Job] = {}
        self._busy = 0
        self._durations: deque[float] = deque([1.0], maxlen=20)
        self._progress: Any = None
        self._executor: ProcessPoolExecutor | None = None
        self._stop = threading.Event()
        self._relay: threading.Thread | None = None

    # ------------------------------------------------------------------ life

    def start(self) -> None:
        """Start the workers (each loads the model's compiled code) and the progress reader."""
        self._progress = self._ctx.Queue()
        self._executor = self._new_executor()
        for _ in range(self.workers):
            self._executor.submit(warm)
        self._relay = threading.Thread(target=self._read_progress, name="dathc-web-progress", daemon=True)
        self._relay.start()

    def close(self) -> None:
        """Stop: cancel what waits, end the workers at once, stop the progress reader."""
        self._stop.set()
        ex, self._executor = self._executor, None
        if ex is not None:
            processes = list((getattr(ex, "_processes", None) or {}).values())
            ex.shutdown(wait=False, cancel_futures=True)
            for proc in processes:
                proc.terminate()
            for proc in processes:
                proc.join(timeout=5)
        if self._relay is not None:
            self._relay.join(timeout=5)
        if self._progress is not None:
            self._progress.cancel_join_thread()
            self._progress.close()

    def _new_executor(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(
            max_workers=self.workers, mp_context=self._ctx, initializer=init_worker, initargs=(self._progress,)
        )

    # ------------------------------------------------------------------ tasks

    @property
    def capacity(self) -> int:
        """Tasks waiting or running at most."""
        return self.workers + self.queue

    def stats(self) -> dict[str, Any]:
        """``workers``, ``capacity``, ``busy`` (tasks waiting or running) and ``jobs`` kept."""
        with self._lock:
            return {"workers": self.workers, "capacity": self.capacity, "busy": self._busy, "jobs": len(self._jobs)}

    def retry_after(self) -> int:
        """Seconds until a place is likely free: the recent mean task time per round of workers."""
        mean = sum(self._durations) / len(self._durations)
        rounds = max(1, math.ceil(self._busy / self.workers))
        return max(1, min(60, math.ceil(mean * rounds)))

    def _submit(self, fn: Callable[..., Any], *args: Any) -> tuple[Future[Any], ProcessPoolExecutor]:
        """Submit a task if there is room (the caller holds the lock)."""
        if self._executor is None:
            raise RuntimeError("the simulation pool is not running")
        if self._busy >= self.capacity:
            raise QueueFull(self.retry_after())
        ex = self._executor
        fut = ex.submit(fn, *args)
        self._busy += 1
        return fut, ex

    def submit(self, rig: Rig) -> Job:
        """Queue a simulation of ``rig``.

        Raises
        ------
        QueueFull
            When ``capacity`` tasks are waiting or running.
        """
        job = Job(id=secrets.token_urlsafe(12), t_end=rig.t_end)
        settings = rig.settings
        args = (job.id, rig.system, settings, rig.origin, rig.source, self.max_wall_time, limits.PLOT_POINTS)
        with self._lock:
            self._evict()
            fut, ex = self._submit(run_simulation, *args)
            self._jobs[job.id] = job
        started = time.monotonic()
        fut.add_done_callback(lambda f: self._finished(job, f, ex, started))
        return job

    def job(self, job_id: str) -> Job | None:
        """The job of this id, None when unknown or dropped."""
        with self._lock:
            return self._jobs.get(job_id)

    def download(self, job: Job, name: str) -> Future[bytes]:
        """A download of a done job (``timeseries.csv``, ``figure.png``, ``figure.svg``), made once.

        Raises
        ------
        QueueFull
            When the file is still to be made and there is no room.
        """
        with self._lock:
            if name in job.files:
                done: Future[bytes] = Future()
                done.set_result(job.files[name])
                return done
            if name in job.pending:
                return job.pending[name]
            fut, ex = self._submit(render, name, job.stored)
            job.pending[name] = fut
        started = time.monotonic()
        fut.add_done_callback(lambda f: self._rendered(job, name, f, ex, started))
        return fut

    # ------------------------------------------------------------------ callbacks (pool threads)

    def _done(self, ex: ProcessPoolExecutor, started: float, fut: Future[Any]) -> None:
        with self._lock:
            self._busy -= 1
            self._durations.append(time.monotonic() - started)
            if fut.exception() is not None and isinstance(fut.exception(), BrokenProcessPool):
                if self._executor is ex and not self._stop.is_set():
                    self._executor = self._new_executor()

    def _finished(self, job: Job, fut: Future[Any], ex: ProcessPoolExecutor, started: float) -> None:
        if fut.cancelled():
            with self._lock:
                self._busy -= 1
                job.status, job.error = "failed", "the server stopped before the simulation ran"
                job.finished = time.monotonic()
            return
        self._done(ex, started, fut)
        exc = fut.exception()
        with self._lock:
            if isinstance(exc, BrokenProcessPool):
                job.status, job.error = "failed", "a worker process died (killed, or out of memory?); simulate again"
            elif exc is not None:
                text = str(exc).strip()
                job.status, job.error = "failed", one_line(text.splitlines()[0] if text else type(exc).__name__)
            else:
                job.answer, job.stored = fut.result()
                job.t, job.status = job.t_end, "done"
            job.finished = time.monotonic()

    def _rendered(self, job: Job, name: str, fut: Future[bytes], ex: ProcessPoolExecutor, started: float) -> None:
        if fut.cancelled():
            with self._lock:
                self._busy -= 1
                job.pending.pop(name, None)
            return
        self._done(ex, started, fut)
        with self._lock:
            job.pending.pop(name, None)
            if fut.exception() is None:
                job.files[name] = fut.result()

    def _evict(self) -> None:
        """Drop finished jobs beyond the number kept or past their time (the caller holds the lock)."""
        now = time.monotonic()
        finished = sorted((j for j in self._jobs.values() if j.finished is not None), key=lambda j: j.finished or 0.0)
        excess = len(finished) - limits.JOBS_KEPT
        for i, j in enumerate(finished):
            if i < excess or now - (j.finished or now) > limits.JOB_TTL:
                del self._jobs[j.id]

    def _read_progress(self) -> None:
        while not self._stop.is_set():
            try:
                job_id, t, t_end = self._progress.get(timeout=0.25)
            except queue_module.Empty:
                continue
            except (EOFError, OSError, ValueError):  # the queue was closed
                return
            with self._lock:
                job = self._jobs.get(job_id)
                if job is not None and job.status in ("queued", "running"):
                    job.status, job.t, job.t_end = "running", float(t), float(t_end)
