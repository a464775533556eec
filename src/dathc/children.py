"""Worker processes that die with their parent.

Every pool dathc starts (sweep workers, report figures, ``design --verify``, the paper study, the web
server's simulation workers) passes :func:`die_with_parent` as its ``initializer`` (or calls it first
thing in the worker), so that a ``kill -9`` of the dathc command alone never leaves its workers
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

__all__ = ["POLL_INTERVAL", "die_with_parent", "pool_initializer"]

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


def pool_initializer(parent: int, *more: object) -> None:
    """A ``ProcessPoolExecutor`` initializer: :func:`die_with_parent` on ``parent``.

    Use as ``ProcessPoolExecutor(initializer=pool_initializer, initargs=(os.getpid(),))``.
    ``more`` is ignored (room for a caller that chains its own initializer).
    """
    die_with_parent(parent)
