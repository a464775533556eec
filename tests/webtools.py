"""Helpers of the web checker's tests and benchmark: a real ``dathc serve`` in a subprocess, and
the system's Chromium for Playwright.

``serve()`` starts ``python -m dathc serve --port 0`` (a free port on 127.0.0.1, printed by the server),
yields its address and stops it with Ctrl-C (SIGINT) at the end, checking that it stopped cleanly.
``chromium()`` finds the system's browser (``apt-get install chromium``); without one the browser
tests skip, unless ``DATHC_REQUIRE_BROWSER=1`` (CI), where they fail.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


@dataclass
class Server:
    """A running ``dathc serve``."""

    url: str
    proc: subprocess.Popen[str]
    stderr: Path
    stdout: list[str]

    def log(self) -> str:
        """What the server wrote, for a failing assertion's message."""
        return "".join(self.stdout) + self.stderr.read_text(errors="replace")


@contextmanager
def serve(tmp: Path, *args: str, start_timeout: float = 60.0) -> Iterator[Server]:
    """Run ``dathc serve --host 127.0.0.1 --port 0 ARGS`` in ``tmp`` until the block ends."""
    err = tmp / "serve.err"
    with open(err, "w") as err_file:
        proc = subprocess.Popen(
            [sys.executable, "-m", "dathc", "serve", "--host", "127.0.0.1", "--port", "0", *args],
            cwd=tmp,
            stdout=subprocess.PIPE,
            stderr=err_file,
            text=True,
            env={**os.environ, "PYTHONUNBUFFERED": "1"},
        )
    lines: list[str] = []
    found = threading.Event()

    def read() -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            lines.append(line)
            if "http://" in line:
                found.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    server = Server("", proc, err, lines)
    try:
        if not found.wait(start_timeout):
            raise AssertionError(f"dathc serve did not print its address in {start_timeout:g} s:\n{server.log()}")
        m = re.search(r"http://\S+?/", "".join(lines))
        assert m, server.log()
        server.url = m.group(0).rstrip("/")
        yield server
    finally:
        stop(server)
        reader.join(timeout=5)


def stop(server: Server, sig: int = signal.SIGINT, timeout: float = 30.0) -> int:
    """Stop the server with ``sig`` and return its exit status (it is killed after ``timeout``)."""
    proc = server.proc
    if proc.poll() is None:
        proc.send_signal(sig)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
            raise AssertionError(f"dathc serve did not stop in {timeout:g} s after signal {sig}") from None
    return proc.returncode


def chromium() -> str | None:
    """The system's Chromium (or Chrome), or None."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def browser_required() -> bool:
    """True where a missing browser fails the tests (``DATHC_REQUIRE_BROWSER=1``, set by .ci/run)."""
    return os.environ.get("DATHC_REQUIRE_BROWSER", "") not in ("", "0")


def wait_for(predicate: object, timeout: float = 30.0, every: float = 0.1) -> None:
    """Poll ``predicate()`` until it is true; AssertionError after ``timeout`` seconds."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():  # type: ignore[operator]
            return
        time.sleep(every)
    raise AssertionError(f"not true within {timeout:g} s")
