"""The simulations of the web checker: a bounded pool of worker processes and the jobs it runs.

Every simulation (and every figure or CSV file of a finished run) runs in one of ``workers``
processes (started by ``spawn`` so that no thread of the server is copied into them), never in
the server's event loop. Each worker has a thread of the server's that hands it one task at a time
over a pipe and watches the process: a worker that dies (killed, out of memory) or hangs past its
task's budget fails only the task it held, with a message, and a fresh worker takes its place;
the other workers and the tasks waiting go on. Every worker ends with the server, even after a
``kill -9`` of the server (:func:`dathc.children.die_with_parent`).

At most ``workers + queue`` tasks are waiting or running at once; one more is refused at once
with :class:`QueueFull`, which the API answers with 503 and a ``Retry-After`` estimate: a request
never waits for a place. An accepted job is never dropped before its client could read it: a
finished job stays readable for :data:`~dathc.web.limits.RESULT_KEPT` seconds (or
:data:`~dathc.web.limits.READ_GRACE` seconds after its result was read), and the memory of the
results kept (an estimate for the jobs not finished yet) stays within
:data:`~dathc.web.limits.RESULTS_BYTES`: when no kept job may go yet, new work gets 503.

Progress comes back from the workers through a multiprocessing queue, read by one thread.

This is the one pool of dathc apart from the batch engine (:mod:`dathc.batch`): a batch runs a
known list of tasks to its end, whereas this pool lives as long as the server, serves requests one
at a time as they come, supervises each worker (a hung or dead one is replaced, its task alone
fails) and bounds its queue.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import queue as queue_module
import secrets
import threading
import time
from collections import deque
from collections.abc import Callable
from concurrent.futures import Future
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any

from dathc.errors import one_line
from dathc.web import limits
from dathc.web.inputs import Rig
from dathc.web.worker import render, run_simulation, worker_main

_COLUMNS_FIXED = 12
"""Time-series columns of a run besides the 2N stage positions and speeds (t, phi, F, pressures, ...)."""


class QueueFull(Exception):
    """No room for more work; try again after :attr:`retry_after` seconds."""

    def __init__(self, retry_after: int, why: str = "the simulation queue is full") -> None:
        super().__init__(f"{why}; try again in {retry_after} s")
        self.retry_after = retry_after


class WorkerDied(RuntimeError):
    """The worker process that ran a task ended (killed, out of memory) or hung and was killed."""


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
    size : int
        Memory the job holds [bytes]: an estimate until it finishes, then what it keeps.
    read : float or None
        When its finished state was first read (``time.monotonic()``).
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
    size: int = 0
    read: float | None = None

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

    def droppable_at(self) -> float:
        """When the job may be dropped for room (``inf`` while it is not finished)."""
        if self.finished is None:
            return math.inf
        at = self.finished + limits.RESULT_KEPT
        return min(at, self.read + limits.READ_GRACE) if self.read is not None else at


def estimate(rig: Rig) -> int:
    """Memory a finished run of ``rig`` will hold [bytes]: its time series, the page's answer
    (decimated series as JSON text) and the resolved system file."""
    cols = _COLUMNS_FIXED + 2 * rig.system.cylinder.n_stages
    shown = min(rig.samples, 2 * limits.PLOT_POINTS + 2 * cols)
    return rig.samples * cols * 8 + shown * cols * 24 + 64 * 1024


def _stored_size(answer: bytes, stored: dict[str, Any]) -> int:
    data = stored.get("data", {})
    return len(answer) + sum(int(getattr(v, "nbytes", 0)) for v in data.values()) + len(stored.get("system_toml", ""))


@dataclass
class _Task:
    future: Future[Any]
    fn: Callable[..., Any]
    args: tuple[Any, ...]
    budget: float


class _Worker:
    """One worker process and the server thread that feeds it."""

    def __init__(self, pool: SimulationPool, index: int) -> None:
        self.pool, self.index = pool, index
        self.proc: Any = None
        self.conn: Connection | None = None
        self.thread = threading.Thread(target=self._serve, name=f"dathc-web-worker-{index}", daemon=True)

    def alive(self) -> bool:
        proc = self.proc
        return proc is not None and proc.is_alive()

    def _spawn(self) -> None:
        ctx = self.pool._ctx
        ours, theirs = ctx.Pipe()
        proc = ctx.Process(
            target=worker_main,
            args=(theirs, self.pool._progress, os.getpid()),
            name=f"dathc-web-worker-{self.index}",
            daemon=True,
        )
        proc.start()
        theirs.close()
        self.proc, self.conn = proc, ours

    def _end(self) -> None:
        """End the process (if it still runs) and forget it."""
        proc, conn, self.proc, self.conn = self.proc, self.conn, None, None
        if conn is not None:
            conn.close()
        if proc is not None:
            if proc.is_alive():
                proc.kill()
            proc.join(timeout=5)

    def _serve(self) -> None:
        pool = self.pool
        spawned = 0.0
        while not pool._stop.is_set():
            if not self.alive():
                self._end()
                if spawned:
                    with pool._lock:
                        pool._restarts += 1
                    # a worker that dies at once again and again must not spin the server
                    if time.monotonic() - spawned < 2.0:
                        pool._stop.wait(1.0)
                        if pool._stop.is_set():
                            break
                spawned = time.monotonic()
                self._spawn()
            task = pool._next_task()
            if task is None:
                continue
            if not task.future.set_running_or_notify_cancel():
                pool._task_ended(None)
                continue
            began = time.monotonic()
            try:
                outcome = self._run(task)
            except BaseException as exc:  # noqa: BLE001 - never lose a task's future
                outcome = WorkerDied(f"a worker failed ({type(exc).__name__}); simulate again")
            pool._task_ended(time.monotonic() - began)
            if isinstance(outcome, BaseException):
                task.future.set_exception(outcome)
            else:
                task.future.set_result(outcome)
        self._end()

    def _run(self, task: _Task) -> Any:
        """Run one task in the worker: its result, or the exception to set."""
        conn, proc = self.conn, self.proc
        assert conn is not None and proc is not None
        try:
            conn.send((task.fn, task.args))
        except (OSError, ValueError):
            self._end()
            return WorkerDied("a worker process died (killed, or out of memory?); simulate again")
        deadline = time.monotonic() + task.budget
        while True:
            left = deadline - time.monotonic()
            ready = wait([conn, proc.sentinel], timeout=max(0.0, min(left, 0.5)))
            if conn in ready:
                try:
                    reply = conn.recv()
                except (EOFError, OSError):
                    break
                if reply[0] == "ok":
                    return reply[1]
                return RuntimeError(reply[2])
            if ready or not proc.is_alive():
                break
            if self.pool._stop.is_set():
                self._end()
                return WorkerDied("the server stopped during the simulation")
            if left <= 0:
                self._end()
                return WorkerDied(
                    f"the task ran past {task.budget:g} s and its worker was stopped; try a shorter t_end"
                )
        self._end()
        if self.pool._stop.is_set():
            return WorkerDied("the server stopped during the simulation")
        return WorkerDied("a worker process died (killed, or out of memory?); simulate again")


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
    results_bytes : int
        Memory kept for results at most [bytes] (:data:`~dathc.web.limits.RESULTS_BYTES`).
    """

    def __init__(
        self,
        workers: int,
        queue: int,
        max_wall_time: float = limits.MAX_WALL_TIME,
        results_bytes: int = limits.RESULTS_BYTES,
    ) -> None:
        if workers < 1 or queue < 0:
            raise ValueError(f"workers: {workers} must be at least 1 and queue: {queue} at least 0")
        self.workers, self.queue, self.max_wall_time = workers, queue, max_wall_time
        self.results_bytes = results_bytes
        self._ctx = multiprocessing.get_context("spawn")
        self._lock = threading.Lock()
        self._ready = threading.Condition(self._lock)
        self._tasks: deque[_Task] = deque()
        self._jobs: dict[str, Job] = {}
        self._busy = 0
        self._restarts = 0
        self._durations: deque[float] = deque([1.0], maxlen=20)
        self._progress: Any = None
        self._pool: list[_Worker] = []
        self._stop = threading.Event()
        self._relay: threading.Thread | None = None
        self._running = False

    # ------------------------------------------------------------------ life

    def start(self) -> None:
        """Start the workers (each loads the model's compiled code) and the progress reader."""
        self._progress = self._ctx.Queue()
        self._pool = [_Worker(self, i) for i in range(self.workers)]
        for w in self._pool:
            w.thread.start()
        self._relay = threading.Thread(target=self._read_progress, name="dathc-web-progress", daemon=True)
        self._relay.start()
        self._running = True

    def close(self) -> None:
        """Stop: cancel what waits, end the workers at once, stop the progress reader."""
        self._stop.set()
        self._running = False
        with self._ready:
            waiting = list(self._tasks)
            self._tasks.clear()
            self._ready.notify_all()
        for task in waiting:
            task.future.cancel()
        for w in self._pool:
            proc = w.proc
            if proc is not None and proc.is_alive():
                proc.terminate()
        for w in self._pool:
            w.thread.join(timeout=10)
        if self._relay is not None:
            self._relay.join(timeout=5)
        if self._progress is not None:
            self._progress.cancel_join_thread()
            self._progress.close()

    # ------------------------------------------------------------------ worker threads

    def _next_task(self) -> _Task | None:
        """The next task, or None after a short wait (the worker thread then looks at its process)."""
        with self._ready:
            if not self._tasks and not self._stop.is_set():
                self._ready.wait(timeout=0.25)
            return self._tasks.popleft() if self._tasks and not self._stop.is_set() else None

    def _task_ended(self, took: float | None) -> None:
        """A task left its worker (done, failed or cancelled) after ``took`` seconds in it [s]: its
        place is free."""
        with self._lock:
            self._busy -= 1
            if took is not None:
                self._durations.append(took)

    # ------------------------------------------------------------------ tasks

    @property
    def capacity(self) -> int:
        """Tasks waiting or running at most."""
        return self.workers + self.queue

    def stats(self) -> dict[str, Any]:
        """``workers`` (alive now), ``workers_wanted``, ``restarts``, ``capacity``, ``busy`` (tasks
        waiting or running), ``jobs`` kept and ``kept_bytes`` (their memory, estimates included)."""
        alive = sum(w.alive() for w in self._pool)
        with self._lock:
            return {
                "workers": alive,
                "workers_wanted": self.workers,
                "restarts": self._restarts,
                "capacity": self.capacity,
                "busy": self._busy,
                "jobs": len(self._jobs),
                "kept_bytes": sum(j.size for j in self._jobs.values()),
                "kept_bytes_max": self.results_bytes,
            }

    def retry_after(self) -> int:
        """Seconds until a place is likely free: the recent mean time of a task in a worker, times the
        rounds of workers the tasks waiting or running need."""
        mean = sum(self._durations) / len(self._durations)
        rounds = max(1, math.ceil(self._busy / self.workers))
        return max(1, min(60, math.ceil(mean * rounds)))

    def _submit(self, fn: Callable[..., Any], *args: Any, budget: float) -> Future[Any]:
        """Queue a task if there is room (the caller holds the lock)."""
        if not self._running:
            raise RuntimeError("the simulation pool is not running")
        if self._busy >= self.capacity:
            raise QueueFull(self.retry_after())
        fut: Future[Any] = Future()
        self._tasks.append(_Task(fut, fn, args, budget))
        self._busy += 1
        self._ready.notify()
        return fut

    def _room(self, need: int, now: float) -> None:
        """Make room for ``need`` bytes and one job, dropping jobs that may go (oldest first); the
        caller holds the lock.

        Raises
        ------
        QueueFull
            When the jobs that may not go yet leave no room.
        """
        for j in [j for j in self._jobs.values() if j.finished is not None and now - j.finished > limits.JOB_TTL]:
            del self._jobs[j.id]
        used = sum(j.size for j in self._jobs.values())
        if used + need <= self.results_bytes and len(self._jobs) < limits.JOBS_MAX:
            return
        for j in sorted((j for j in self._jobs.values() if j.finished is not None), key=Job.droppable_at):
            if j.droppable_at() > now:
                break
            del self._jobs[j.id]
            used -= j.size
            if used + need <= self.results_bytes and len(self._jobs) < limits.JOBS_MAX:
                return
        unread = sum(1 for j in self._jobs.values() if j.finished is not None and j.read is None)
        soonest = min((j.droppable_at() for j in self._jobs.values()), default=now + 60.0)
        wait_s = max(1, min(60, math.ceil(soonest - now) if math.isfinite(soonest) else self.retry_after()))
        raise QueueFull(wait_s, f"the server keeps the results of {len(self._jobs)} jobs ({unread} not read yet)")

    def submit(self, rig: Rig) -> Job:
        """Queue a simulation of ``rig``.

        Raises
        ------
        QueueFull
            When ``capacity`` tasks are waiting or running, or the results kept leave no room.
        """
        job = Job(id=secrets.token_urlsafe(12), t_end=rig.t_end, size=estimate(rig))
        settings = rig.settings
        args = (job.id, rig.system, settings, rig.origin, rig.source, self.max_wall_time, limits.PLOT_POINTS)
        with self._lock:
            if self._busy >= self.capacity:
                raise QueueFull(self.retry_after())
            self._room(job.size, time.monotonic())
            fut = self._submit(run_simulation, *args, budget=self.max_wall_time + limits.TASK_GRACE)
            self._jobs[job.id] = job
        fut.add_done_callback(lambda f: self._finished(job, f))
        return job

    def job(self, job_id: str, *, reading: bool = False) -> Job | None:
        """The job of this id, None when unknown or dropped; ``reading``: its client reads it now
        (a finished job's first read starts its :data:`~dathc.web.limits.READ_GRACE`)."""
        with self._lock:
            found = self._jobs.get(job_id)
            if reading and found is not None and found.finished is not None and found.read is None:
                found.read = time.monotonic()
            return found

    def download(self, job: Job, name: str) -> Future[bytes]:
        """A download of a done job (``timeseries.csv``, ``figure.png``, ``figure.svg``), made once
        and kept while the memory for results allows.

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
            fut = self._submit(render, name, job.stored, budget=limits.MAX_WALL_TIME + limits.TASK_GRACE)
            job.pending[name] = fut
        fut.add_done_callback(lambda f: self._rendered(job, name, f))
        return fut

    # ------------------------------------------------------------------ callbacks (worker threads)

    def _finished(self, job: Job, fut: Future[Any]) -> None:
        with self._lock:
            job.finished = time.monotonic()
            if fut.cancelled():
                job.status, job.error, job.size = "failed", "the server stopped before the simulation ran", 0
                return
            exc = fut.exception()
            if exc is not None:
                text = str(exc).strip()
                job.status, job.error = "failed", one_line(text.splitlines()[0] if text else type(exc).__name__)
                job.size = 256
            else:
                job.answer, job.stored = fut.result()
                job.size = _stored_size(job.answer or b"", job.stored or {})
                job.t, job.status = job.t_end, "done"

    def _rendered(self, job: Job, name: str, fut: Future[bytes]) -> None:
        with self._lock:
            job.pending.pop(name, None)
            if fut.cancelled() or fut.exception() is not None:
                return
            content = fut.result()
            used = sum(j.size for j in self._jobs.values())
            if job.id in self._jobs and used + len(content) <= self.results_bytes:
                job.files[name] = content
                job.size += len(content)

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
