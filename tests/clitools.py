"""Run the CLI in this process: ``dathc.cli.main.main(argv)`` with its output captured.

The tests' one runner of ``dathc`` commands. A real subprocess costs the interpreter's and the
libraries' start-up (about a second) on every call; in process, a command costs only its work. It
answers as :func:`subprocess.run` does (``returncode``, ``stdout``, ``stderr``), so a test reads the same
either way. A test whose point is a real process (signals, exit of the interpreter, a kill, the
``__main__`` entry point) uses :func:`run_process` instead.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from pathlib import Path

from dathc.cli.main import main


class _Text(io.StringIO):
    """A text stream with a ``buffer`` (bytes written there are decoded into the text)."""

    def __init__(self) -> None:
        super().__init__()
        self.buffer = _Bytes(self)

    def isatty(self) -> bool:
        return False


class _Bytes(io.BytesIO):
    def __init__(self, text: _Text) -> None:
        super().__init__()
        self._text = text

    def write(self, data: bytes) -> int:  # type: ignore[override]
        self._text.write(bytes(data).decode("utf-8", "replace"))
        return len(data)


def run_cli(
    *args: str | os.PathLike[str], cwd: str | os.PathLike[str] | None = None, timeout: float | None = None
) -> subprocess.CompletedProcess[str]:
    """``dathc ARGS`` in this process; ``cwd`` is entered for the call. ``timeout`` is ignored (kept for
    the callers' signature: an in-process call cannot be cut off)."""
    argv = [os.fspath(a) for a in args]
    out, err = _Text(), _Text()
    where = contextlib.chdir(cwd) if cwd is not None else contextlib.nullcontext()
    with where, contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):  # type: ignore[type-var]
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse's --help and --version
            code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    return subprocess.CompletedProcess(["dathc", *argv], code, out.getvalue(), err.getvalue())


def run_process(
    *args: str | os.PathLike[str], cwd: str | os.PathLike[str] | None = None, timeout: float = 300
) -> subprocess.CompletedProcess[str]:
    """``python -m dathc ARGS`` as a real process (for signals, kills and the entry point itself)."""
    return subprocess.run(
        [sys.executable, "-m", "dathc", *map(os.fspath, args)],
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=Path(cwd) if cwd is not None else None,
    )
