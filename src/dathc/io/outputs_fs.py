"""The file-system side of :mod:`dathc.io.outputs`: dathc's own file names, what lies at a path, locks,
atomic swaps and removals. Private to the package: import these names from :mod:`dathc.io.outputs`.

* Name rules: the files dathc writes into a run directory, a study directory and its ``figures/``
  (:func:`_own_name`, :func:`_own_figure`); only these are ever removed.
* :func:`inspect` classifies what lies at a path (missing, a file, an empty directory, a dathc
  output, or a directory holding something dathc did not write).
* Locks (``flock``) on a parent directory while targets in it are checked and swapped, and on a
  marker or staging tag while its output is written; an atomic exchange of two directories
  (``renameat2``) where the system has one.
* Removals delete only the regular files dathc writes, never follow a symbolic link, and leave a
  directory that holds anything else; stale staging directories of processes that are gone are
  cleaned up, and a previous output hidden by a crash between two renames is restored.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import fcntl
import json
import os
import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from dathc.safefile import REGISTRY

MARKER = ".dathc.json"
"""The file that marks a directory as dathc's: ``{"kind": "run" | "study", "version", "id", "settings"}``."""

JOURNAL = ".dathc-runs.jsonl"
"""The one journal (:mod:`dathc.io.journal`) of a study or a sweep store: one JSON line per finished
unit (a study's run, a store's part), appended as they finish."""

RUN_KEY = re.compile(r"^(\d{1,2})-(F\d)$")
"""The name of one run of a study, ``3-F1``: its file stem and journal key."""

_STAGING_TAG = ".dathc-staging"
_RUN_FILES = frozenset(
    {
        "timeseries.csv",
        "timeseries.parquet",
        "summary.json",
        "system.toml",
        "plot.png",
        "plot.svg",
        "plot.pdf",
        "stability.png",
    }  # fmt: skip
)
_STUDY_FILES = frozenset({"summary.json", "failures.txt", "INTERRUPTED", "report.html", "report.md", JOURNAL})
_STUDY_RUN = re.compile(r"^\d{1,2}-F\d(\.(csv|parquet|png|svg|pdf)|-stability\.png)$")
_FIGURE = re.compile(r"^fig\d\d_[A-Za-z0-9_\-]+\.png$")
_TEMP = re.compile(r"^\..+\.tmp-[0-9a-f]{8}$")

Kind = Literal["run", "study"]


def _own_name(kind: Kind, name: str) -> bool:
    if name in (MARKER, _STAGING_TAG, REGISTRY) or _TEMP.match(name):
        return True
    if kind == "run":
        return name in _RUN_FILES
    return name in _STUDY_FILES or bool(_STUDY_RUN.match(name))


def _own_figure(name: str) -> bool:
    return bool(_FIGURE.match(name) or _TEMP.match(name))


@dataclass(frozen=True)
class Existing:
    """What lies at a path before dathc writes there.

    ``state`` is ``missing``, ``file``, ``empty`` (an empty directory), ``run`` or ``study`` (a dathc
    output directory), or ``foreign`` (a directory with entries dathc did not write, named in
    ``foreign``). ``marker`` is the parsed marker file (also of a ``foreign`` output of dathc's, one
    holding entries it did not write), ``{}`` for an output of dathc 0.1 or none.
    """

    state: Literal["missing", "file", "empty", "run", "study", "foreign"]
    foreign: tuple[str, ...] = ()
    marker: dict[str, Any] = field(default_factory=dict)


def read_marker(d: Path) -> dict[str, Any] | None:
    """The marker of a dathc output directory, or None where there is none (or it is unreadable)."""
    try:
        data = json.loads((d / MARKER).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("kind") in ("run", "study") else None


def _marker_kind(d: Path) -> str | None:
    """The ``kind`` a marker names, whatever the kind (``"sweep"`` for a sweep store), or None."""
    try:
        data = json.loads((d / MARKER).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    kind = data.get("kind") if isinstance(data, dict) else None
    return kind if isinstance(kind, str) else None


def marker_kind(d: Path) -> str | None:
    """The ``kind`` the marker of directory ``d`` names (``"run"``, ``"study"``, ``"sweep"``), or None."""
    return _marker_kind(d)


def _foreign_entries(path: Path, kind: Kind) -> list[str]:
    """Entries of ``path`` that a dathc output of ``kind`` does not hold; links are always foreign."""
    out = []
    for p in sorted(path.iterdir()):
        if p.is_symlink():
            out.append(p.name)
        elif kind == "study" and p.name == "figures" and p.is_dir():
            out += [f"figures/{q.name}" for q in sorted(p.iterdir()) if q.is_symlink() or not _own_figure(q.name)]
        elif not (p.is_file() and _own_name(kind, p.name)):
            out.append(p.name)
    return out


def inspect(path: Path) -> Existing:
    """Classify what lies at ``path`` (a resolved path, not a link)."""
    if not path.exists():
        return Existing("missing")
    if not path.is_dir():
        return Existing("file")
    names = [p.name for p in path.iterdir()]
    if not names:
        return Existing("empty")
    marker = read_marker(path)
    if marker is not None:
        foreign = _foreign_entries(path, marker["kind"])
        return Existing("foreign" if foreign else marker["kind"], tuple(foreign), marker=marker)
    if MARKER in names:
        what = "a dathc sweep store (only `dathc sweep` writes there)" if _marker_kind(path) == "sweep" else None
        return Existing("foreign", (what or f"an unreadable {MARKER}",))
    legacy: dict[Kind, bool] = {
        "run": "summary.json" in names and any(n.startswith("timeseries.") for n in names),
        "study": "summary.json" in names and any(_STUDY_RUN.match(n) for n in names),
    }
    for kind in ("run", "study"):
        if legacy[kind] and not _foreign_entries(path, kind):  # type: ignore[arg-type]
            return Existing(kind)  # type: ignore[arg-type]
    return Existing("foreign", tuple(sorted(names)))


# --------------------------------------------------------------------------- locks, renames, removal


@contextlib.contextmanager
def _dir_lock(directory: Path) -> Iterator[None]:
    """An exclusive advisory lock on a directory, held while targets in it are checked and swapped."""
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def try_lock(path: Path) -> int | None:
    """A non-blocking exclusive lock on ``path``; returns the open descriptor, or None if held."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return fd


def _held(path: Path) -> bool:
    """Whether another process holds the lock on ``path`` (a study's marker while it is written)."""
    if not path.is_file():
        return False
    fd = try_lock(path)
    if fd is None:
        return True
    os.close(fd)
    return False


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directories atomically (Linux ``renameat2``); False where that is not available."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    if fn(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def remove_output(directory: Path, kind: Kind) -> None:
    """Delete a dathc output directory: only the regular files dathc writes there; anything else,
    and the directory with it, stays. Symbolic links are never followed."""
    if directory.is_symlink() or not directory.is_dir():
        return
    figures = directory / "figures"
    if kind == "study" and figures.is_dir() and not figures.is_symlink():
        for p in figures.iterdir():
            if not p.is_symlink() and p.is_file() and _own_figure(p.name):
                p.unlink()
        with contextlib.suppress(OSError):
            figures.rmdir()
    for p in directory.iterdir():
        if not p.is_symlink() and p.is_file() and _own_name(kind, p.name):
            p.unlink()
    with contextlib.suppress(OSError):
        directory.rmdir()


def remove_report(directory: Path) -> None:
    """Delete a study's report (``report.html``, ``report.md``, dathc's figures): after an interrupted
    build, so that no half-built report is left as if complete."""
    for name in ("report.html", "report.md"):
        p = directory / name
        if p.is_file() and not p.is_symlink():
            p.unlink()
    figures = directory / "figures"
    if figures.is_dir() and not figures.is_symlink():
        for p in figures.iterdir():
            if not p.is_symlink() and p.is_file() and _own_figure(p.name):
                p.unlink()
        with contextlib.suppress(OSError):
            figures.rmdir()


def _clean_stale(parent: Path, name: str) -> None:
    """Under the parent's lock: remove the staging directories of ``name`` whose process is gone, and
    restore a previous output left hidden by a crash between the two renames of a replacement."""
    target = parent / name
    for p in sorted(parent.glob(f".{name}.*")):
        if p.is_symlink() or not p.is_dir():
            continue
        if p.name.startswith(f".{name}.old-"):
            if not target.exists():
                os.rename(p, target)  # the crash came between the renames: put the previous one back
                continue
            state = inspect(p).state
            if state in ("run", "study"):
                remove_output(p, state)  # type: ignore[arg-type]
        elif p.name.startswith(f".{name}.partial-"):
            tag = p / _STAGING_TAG
            if not tag.is_file():  # the previous output after an exchange, left by a crash
                state = inspect(p).state
                if state in ("run", "study", "empty"):
                    remove_output(p, "study" if state == "study" else "run")
                continue
            fd = try_lock(tag)
            if fd is None:
                continue  # its process is still running
            try:
                kind = json.loads(tag.read_text(encoding="utf-8") or "{}").get("kind")
            except (OSError, UnicodeDecodeError, ValueError, AttributeError):
                kind = None
            try:
                remove_output(p, "study" if kind == "study" else "run")  # dathc's file names only
            finally:
                os.close(fd)
