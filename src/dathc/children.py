"""Worker processes that die with their parent.

Every pool dathc starts (sweep workers, report figures, ``design --verify``, the paper study, the web
server's simulation workers) starts its workers with :func:`worker_init` (``initargs=pool_args()``),
or calls :func:`die_with_parent` first thing in the worker, forks them inside :func:`signals_held`
and ends them with :func:`kill_workers`, so that a ``kill -9`` of the dathc command alone never leaves its workers
running. Two mechanisms, either of which suffices:

* a watchdog thread in the worker that looks at the parent's process id every
  :data:`POLL_INTERVAL` seconds and ends the worker at once (``os._exit``) when the parent is gone
  (the worker has been re-parented to another process);
* on Linux, ``prctl(PR_SET_PDEATHSIG, SIGKILL)``, only where the worker was started by the parent's
  main thread: the kernel sends that signal when the *thread* that forked the child ends, so a pool
  started from a short-lived thread (a web request) must rely on the watchdog alone.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["POLL_INTERVAL", "die_with_parent", "kill_workers", "pool_args", "signals_held", "worker_init"]

POLL_INTERVAL = 0.25
"""Seconds between two looks at the parent process id [s]."""

_PR_SET_PDEATHSIG = 1


def _set_pdeathsig() -> None:
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):  # pragma: no cover - no prctl: the watchdog still acts
        pass


def _watch(parent: int) -> None:
    while True:
        if os.getppid() != parent:
            os._exit(1)
        time.sleep(POLL_INTERVAL)


def die_with_parent(parent: int | None = None, *, kernel_signal: bool = False) -> None:
    """Make the calling (worker) process end when its parent process ends.

    Parameters
    ----------
    parent : int, optional
        The parent's process id as the parent saw it (``os.getpid()`` in the parent, passed to the
        worker); by default the worker's current parent. Passing it closes the race in which the
        parent dies before the worker gets here.
    kernel_signal : bool
        Also ask the kernel (Linux) for SIGKILL at the parent's death. Only where the worker was
        started from the parent's main thread (see the module's notes).
    """
    expected = os.getppid() if parent is None else parent
    if os.getppid() != expected:
        os._exit(1)
    if kernel_signal:
        _set_pdeathsig()
        if os.getppid() != expected:  # the parent died between the check and prctl
            os._exit(1)
    threading.Thread(target=_watch, args=(expected,), name="dathc-die-with-parent", daemon=True).start()


_STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


@contextmanager
def signals_held() -> Iterator[None]:
    """SIGINT and SIGTERM held back in this thread while a pool forks its workers, delivered after.

    A Ctrl-C that came while a worker was being forked would otherwise interrupt Python's at-fork
    handlers (logging's locks) in the parent, or reach the new worker before :func:`worker_init`
    has told it to ignore the signal: a traceback, a lost interrupt or a pool that hangs. The
    thread's signal mask is put back as it was on exit.
    """
    if not hasattr(signal, "pthread_sigmask"):  # pragma: no cover - not POSIX
        yield
        return
    old = signal.pthread_sigmask(signal.SIG_BLOCK, _STOP_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def worker_init(parent: int | None, kernel_signal: bool = False, parent_fds: tuple[int, ...] = ()) -> None:
    """The initializer of a local worker (``initargs=pool_args(fds)``).

    The worker leaves Ctrl-C and SIGTERM to the parent, which stops it (the signals are ignored,
    then let through again after :func:`signals_held`); it dies with the parent
    (:func:`die_with_parent`, the kernel's parent-death signal too where the parent
    forked it from its main thread), and it closes its copies of the parent's ``parent_fds`` (the
    store's lock): a worker must never hold the lock that the resumed study needs.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOP_SIGNALS)
    die_with_parent(parent, kernel_signal=kernel_signal)
    for fd in parent_fds:
        try:
            os.close(fd)
        except OSError:
            pass


def pool_args(parent_fds: tuple[int, ...] = ()) -> tuple[int | None, bool, tuple[int, ...]]:
    """``initargs`` of :func:`worker_init` for a pool started by this thread now.

    Under the ``forkserver`` start method (Python 3.14's default on Linux) a worker's parent is the
    fork server, not this process: the worker then watches the fork server, which ends with this
    process (``parent`` None).
    """
    import multiprocessing

    direct = multiprocessing.get_start_method() in ("fork", "spawn")
    main = threading.current_thread() is threading.main_thread()
    return (os.getpid() if direct else None), direct and main, parent_fds


def kill_workers(ex: Any) -> None:
    """Kill a ``ProcessPoolExecutor``'s worker processes at once (its shutdown is then quick)."""
    for proc in list((getattr(ex, "_processes", None) or {}).values()):
        try:
            proc.kill()
        except (OSError, ValueError):  # already gone, or already closed
            pass
