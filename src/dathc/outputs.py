"""Safe places to write: dathc writes where nothing is, or where it wrote before, and nowhere else.

The rules, for every command that writes (``simulate --out``, ``reproduce --out``, ``plot --out``,
``design --out``, ``init``):

* A path that does not exist is created, missing parent directories included (and removed again
  if the command fails before anything is kept).
* An existing directory is written into only if it is empty or a dathc output of the same kind: a
  run directory (``simulate``) or a study directory (``reproduce``), recognised by its marker file
  :data:`MARKER` (or, for outputs of dathc 0.1, by holding nothing but dathc's own file names). A
  directory that holds anything dathc did not write is refused, and so is one that holds an input
  file of the command.
* A previous run directory is replaced only with ``force``, and only by a complete result: the new
  run is written into a private staging directory beside the target and swapped in at the end, so
  a failed or interrupted run leaves the previous one as it was.
* An existing file is replaced only with ``force``; a symbolic link is followed to its directory
  (the link stays), a dangling one is refused.
* Staging directories of a process that died are cleaned up by the next command writing to the same
  place; two commands writing the same target at once never both succeed silently: the one that
  finishes second is told, and its result is discarded with the staging directory.
* Everything is created with the user's umask (``os.mkdir`` / ``open``, never ``mkdtemp``).

Errors raise :class:`dathc.errors.OutputError` with one line naming the option and what to change.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import fcntl
import json
import os
import re
import secrets
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from .errors import OutputError

MARKER = ".dathc.json"
"""The file that marks a directory as dathc's: ``{"kind": "run" | "study", "version", ...}``."""

JOURNAL = ".dathc-runs.jsonl"
"""A study's journal: one JSON line per finished run, appended as the runs finish."""

_RUN_FILES = frozenset(
    {"timeseries.csv", "timeseries.parquet", "summary.json", "system.toml", "plot.png", "plot.svg", "plot.pdf"}
)
_STUDY_FILES = frozenset({"summary.json", "failures.txt", "INTERRUPTED", "report.html", "report.md", JOURNAL})
_STUDY_RUN = re.compile(r"^\d{1,2}-F\d\.(csv|parquet|png|svg|pdf)$")
_TEMP = re.compile(r"^\..+\.tmp-[0-9a-f]{8}$")
_STAGING_TAG = ".dathc-staging"

Kind = Literal["run", "study"]


def _own_name(kind: Kind, name: str) -> bool:
    if name == MARKER or _TEMP.match(name):
        return True
    if kind == "run":
        return name in _RUN_FILES
    return name in _STUDY_FILES or bool(_STUDY_RUN.match(name)) or name == "figures"


def _own_figure(name: str) -> bool:
    return name.endswith((".png", ".svg", ".pdf")) or bool(_TEMP.match(name))


@dataclass(frozen=True)
class Existing:
    """What lies at a path before dathc writes there.

    ``state`` is ``missing``, ``file``, ``empty`` (an empty directory), ``run`` or ``study`` (a dathc
    output directory), or ``foreign`` (a directory with files dathc did not write, named in
    ``foreign``). ``marker`` is the parsed marker file, or ``{}`` for an output of dathc 0.1.
    """

    state: Literal["missing", "file", "empty", "run", "study", "foreign"]
    foreign: tuple[str, ...] = ()
    marker: dict[str, Any] = field(default_factory=dict)


def _read_marker(d: Path) -> dict[str, Any] | None:
    try:
        data = json.loads((d / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and data.get("kind") in ("run", "study") else None


def inspect(path: Path) -> Existing:
    """Classify what lies at ``path`` (a resolved path, not a link)."""
    if not path.exists():
        return Existing("missing")
    if not path.is_dir():
        return Existing("file")
    names = sorted(p.name for p in path.iterdir())
    if not names:
        return Existing("empty")
    marker = _read_marker(path)
    kinds: list[Kind] = [marker["kind"]] if marker else ["run", "study"]
    for kind in kinds:
        foreign = [n for n in names if not _own_name(kind, n)]
        if kind == "study" and (path / "figures").is_dir():
            foreign += [f"figures/{p.name}" for p in (path / "figures").iterdir() if not _own_figure(p.name)]
        legacy_ok = marker is not None or (
            "summary.json" in names
            and any(n.startswith("timeseries.") if kind == "run" else bool(_STUDY_RUN.match(n)) for n in names)
        )
        if not foreign and legacy_ok:
            return Existing(kind, marker=marker or {})
        if marker is not None:
            return Existing("foreign", tuple(foreign))
    return Existing("foreign", tuple(n for n in names if n != MARKER))


def _describe(names: Sequence[str]) -> str:
    shown = ", ".join(repr(n) for n in names[:3])
    return shown + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def resolve(out: str | os.PathLike[str], option: str) -> Path:
    """The absolute path an output option names, links followed; refuses empty and dangling paths."""
    text = os.fspath(out)
    if text.strip() == "":
        raise OutputError(f"{option}: the path is empty; give a directory or file name")
    p = Path(text)
    if p.is_symlink() and not p.exists():
        raise OutputError(f"{option} {text}: is a dangling symbolic link (to {os.readlink(p)}); remove it or fix it")
    return Path(os.path.realpath(p))


def _holds(directory: Path, inputs: Iterable[str | os.PathLike[str] | None]) -> Path | None:
    for f in inputs:
        if f is None:
            continue
        real = Path(os.path.realpath(f))
        if real == directory or directory in real.parents:
            return Path(f)
    return None


def _make_parents(parent: Path, option: str) -> list[Path]:
    """Create the missing ancestors of a target; returns those created, outermost first."""
    missing: list[Path] = []
    p = parent
    while not p.exists():
        missing.append(p)
        p = p.parent
    if not p.is_dir():
        raise OutputError(f"{option}: {p} is a file, not a directory")
    created = []
    try:
        for d in reversed(missing):
            d.mkdir()
            created.append(d)
    except OSError as exc:
        _remove_empty(created)
        raise OutputError(f"{option}: cannot create the directory {exc.filename or d} ({exc.strerror})") from None
    return created


def _remove_empty(dirs: Sequence[Path]) -> None:
    for d in reversed(dirs):
        with contextlib.suppress(OSError):
            d.rmdir()


# --------------------------------------------------------------------------- locks and renames


@contextlib.contextmanager
def _dir_lock(directory: Path) -> Iterator[None]:
    """An exclusive advisory lock on a directory, held while a target is checked and swapped."""
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _try_lock(path: Path) -> int | None:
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


_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swap two directories atomically (Linux ``renameat2``); False where that is not available."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fn = libc.renameat2
    except (OSError, AttributeError):
        return False
    rc = fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE)
    if rc == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.EINVAL, errno.ENOSYS, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def remove_output(directory: Path, kind: Kind) -> None:
    """Delete a dathc output directory: only the files dathc writes there; anything else stays."""
    if not directory.is_dir():
        return
    figures = directory / "figures"
    if kind == "study" and figures.is_dir():
        for p in figures.iterdir():
            if p.is_file() and _own_figure(p.name):
                p.unlink()
        with contextlib.suppress(OSError):
            figures.rmdir()
    for p in directory.iterdir():
        if p.name != "figures" and p.is_file() and (_own_name(kind, p.name) or p.name == _STAGING_TAG):
            p.unlink()
    with contextlib.suppress(OSError):
        directory.rmdir()


def _clean_stale(parent: Path, name: str) -> None:
    """Remove staging directories of ``name`` left by dathc processes that are gone."""
    prefix = f".{name}.partial-"
    with contextlib.suppress(OSError):
        for p in parent.iterdir():
            if not (p.name.startswith(prefix) and p.is_dir() and (p / _STAGING_TAG).is_file()):
                continue
            fd = _try_lock(p / _STAGING_TAG)
            if fd is None:
                continue  # its process is still running
            try:
                tag = json.loads((p / _STAGING_TAG).read_text(encoding="utf-8") or "{}")
                remove_output(p, tag.get("kind", "run"))
            except (OSError, ValueError):
                pass
            finally:
                os.close(fd)


# --------------------------------------------------------------------------- the output directory


def _marker_text(kind: Kind, extra: dict[str, Any]) -> str:
    from . import __version__

    return json.dumps({"kind": kind, "version": __version__, "id": secrets.token_hex(8), **extra}, indent=2) + "\n"


@dataclass
class OutputDir:
    """A directory being written: ``path`` is where files go now, ``target`` where they end up.

    Made by :func:`prepare_dir`. ``mode`` is ``new`` (nothing was there), ``replace`` (a previous
    dathc output is replaced at :meth:`commit`) or ``resume`` (a study is continued in place).
    Files are staged in ``path`` unless ``mode`` is ``resume`` or a new study (``path == target``).
    """

    target: Path
    path: Path
    kind: Kind
    mode: Literal["new", "replace", "resume"]
    option: str
    previous: Existing
    shown: str = ""
    created: list[Path] = field(default_factory=list)
    marker: dict[str, Any] = field(default_factory=dict)
    _lock_fd: int | None = None
    done: bool = False

    @property
    def staged(self) -> bool:
        """Whether files go to a staging directory that :meth:`commit` moves into place."""
        return self.path != self.target

    def commit(self) -> None:
        """Move the staged result into place (or finish a study written in place).

        Raises
        ------
        OutputError
            When another dathc process wrote the target meanwhile; this result is then discarded.
        """
        if self.done:
            return
        if not self.staged:
            self._release()
            self.done = True
            return
        parent = self.target.parent
        with _dir_lock(parent):
            now = inspect(self.target)
            if (now.state, now.marker.get("id")) != (self.previous.state, self.previous.marker.get("id")):
                self.abandon()
                raise OutputError(
                    f"{self.option} {self.shown or self.target}: another dathc process wrote it while this one ran; "
                    "its result was kept and this one discarded"
                )
            (self.path / _STAGING_TAG).unlink()
            if now.state in ("missing", "empty"):
                os.rename(self.path, self.target)
            elif _exchange(self.path, self.target):
                remove_output(self.path, self.kind)  # the previous output, now at the staging name
            else:
                old = parent / f".{self.target.name}.old-{secrets.token_hex(4)}"
                os.rename(self.target, old)
                os.rename(self.path, self.target)
                remove_output(old, self.kind)
        self._release()
        self.done = True

    def abandon(self) -> None:
        """Discard what was staged (or, for a new study written in place, leave what finished)."""
        if self.done:
            return
        if self.staged:
            remove_output(self.path, self.kind)
            _remove_empty(self.created)
        self._release()
        self.done = True

    def _release(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)
            self._lock_fd = None

    def __enter__(self) -> OutputDir:
        return self

    def __exit__(self, exc_type: Any, exc: Any, tb: Any) -> None:
        if exc_type is None:
            self.commit()
        else:
            self.abandon()


def check_dir(
    out: str | os.PathLike[str],
    *,
    kind: Kind,
    force: bool = False,
    inputs: Iterable[str | os.PathLike[str] | None] = (),
    option: str = "--out",
) -> tuple[Path, Existing]:
    """Check an output directory before any work: returns its resolved path and what lies there.

    Raises
    ------
    OutputError
        For a file, a foreign or non-empty directory, one holding an input, the current directory
        or an ancestor of it that would have to be replaced, a dathc output of the other kind, or a
        previous run without ``force``.
    """
    target = resolve(out, option)
    shown = os.fspath(out)
    held = _holds(target, inputs)
    if held is not None:
        raise OutputError(f"{option} {shown}: holds the input file {held}; write the output to another directory")
    if target == Path(target.anchor):
        raise OutputError(f"{option} {shown}: is the root directory; give a new directory name")
    now = inspect(target)
    what = "run" if kind == "run" else "study"
    if now.state == "file":
        raise OutputError(f"{option} {shown}: is an existing file; give a new directory name")
    if now.state == "foreign":
        raise OutputError(
            f"{option} {shown}: exists and is not a dathc {what} directory (it holds {_describe(now.foreign)}); "
            "dathc never writes over files it did not write: give a new directory name"
        )
    if now.state in ("run", "study") and now.state != kind:
        raise OutputError(
            f"{option} {shown}: holds a dathc {now.state}, not a {what}; give a new directory name"
        )
    if now.state == "run" and not force:
        raise OutputError(f"{option} {shown}: holds a previous dathc run; add --force to replace it")
    cwd = Path(os.path.realpath(os.getcwd()))
    replacing = now.state == kind and (kind == "run" or force)
    if replacing and (target == cwd or target in cwd.parents):
        raise OutputError(f"{option} {shown}: is the current directory (or holds it); run dathc from elsewhere")
    return target, now


def prepare_dir(
    out: str | os.PathLike[str],
    *,
    kind: Kind,
    force: bool = False,
    inputs: Iterable[str | os.PathLike[str] | None] = (),
    option: str = "--out",
    settings: dict[str, Any] | None = None,
    in_place: bool = False,
) -> OutputDir:
    """Check ``out`` and open it for writing (see the module docstring for the rules).

    Parameters
    ----------
    out : path
        The output option's value.
    kind : {"run", "study"}
        What is written.
    force : bool
        Replace a previous dathc output of the same kind.
    inputs : paths
        Input files of the command; a directory holding one is refused.
    option : str
        The option's name, for messages.
    settings : dict, optional
        Stored in the marker (a study's settings, compared when it is resumed).
    in_place : bool
        Write a new or resumed output directly into the target (studies: finished runs are kept
        even if the process is killed) instead of staging it.

    Returns
    -------
    OutputDir
        Use as a context manager: committed when the block succeeds, abandoned when it raises.
    """
    target, now = check_dir(out, kind=kind, force=force, inputs=inputs, option=option)
    if now.state == kind and not force and settings is not None and now.marker.get("settings") is not None:
        before = now.marker["settings"]
        differ = [k for k in sorted(set(before) | set(settings)) if before.get(k) != settings.get(k)]
        if differ:
            k = differ[0]
            raise OutputError(
                f"{option} {os.fspath(out)}: holds a {kind} made with {k} = {before.get(k)}, this one has "
                f"{k} = {settings.get(k)}; add --force to replace it, or give a new directory name"
            )
    created = _make_parents(target.parent, option)
    _clean_stale(target.parent, target.name)
    extra = {"settings": settings or {}}
    if in_place and now.state in ("missing", "empty", kind) and not (now.state == kind and force):
        mode: Literal["new", "resume"] = "resume" if now.state == kind else "new"
        try:
            if now.state == "missing":
                target.mkdir()
                created.append(target)
            if mode == "new" or not (target / MARKER).exists():
                _write_text(target / MARKER, _marker_text(kind, extra))
        except FileExistsError:
            _remove_empty(created)
            raise OutputError(f"{option} {os.fspath(out)}: another dathc process is creating it; try again") from None
        except OSError as exc:
            _remove_empty(created)
            raise OutputError(f"{option} {os.fspath(out)}: cannot write there ({exc.strerror})") from None
        fd = _try_lock(target / MARKER)
        if fd is None:
            raise OutputError(f"{option} {os.fspath(out)}: another dathc process is writing it now; wait for it")
        for p in target.iterdir():  # temporary files of an earlier writer that was killed (we hold the lock)
            if _TEMP.match(p.name) and p.is_file():
                p.unlink()
        marker = _read_marker(target) or {}
        return OutputDir(target, target, kind, mode, option, now, os.fspath(out), created, marker, fd)
    stage = target.parent / f".{target.name}.partial-{secrets.token_hex(4)}"
    try:
        stage.mkdir()
        _write_text(stage / _STAGING_TAG, json.dumps({"kind": kind}))
        _write_text(stage / MARKER, _marker_text(kind, extra))
    except OSError as exc:
        with contextlib.suppress(OSError):
            remove_output(stage, kind)
        _remove_empty(created)
        where = target.parent
        raise OutputError(f"{option} {os.fspath(out)}: cannot write in {where} ({exc.strerror})") from None
    fd = _try_lock(stage / _STAGING_TAG)
    mode_s: Literal["new", "replace"] = "replace" if now.state == kind else "new"
    return OutputDir(target, stage, kind, mode_s, option, now, os.fspath(out), created, _read_marker(stage) or {}, fd)


# --------------------------------------------------------------------------- single files


def _write_text(path: Path, text: str) -> None:
    with open(path, "x", encoding="utf-8") as fh:
        fh.write(text)


def atomic_write(path: str | os.PathLike[str], write: Callable[[Path], object]) -> None:
    """Write a file through a temporary sibling renamed into place (the file appears whole or not at all).

    ``write(tmp_path)`` writes the content. The temporary file is created with the user's umask.
    Replacing an existing ``path`` is the caller's decision (see :func:`check_file`).
    """
    p = Path(path)
    tmp = p.with_name(f".{p.name}.tmp-{secrets.token_hex(4)}")
    open(tmp, "xb").close()  # noqa: SIM115 - reserve the name with the umask's permissions
    try:
        write(tmp)
        os.replace(tmp, p)  # tmp is this process's own file
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def check_file(
    out: str | os.PathLike[str], *, force: bool = False, option: str = "--out", suffixes: Sequence[str] = ()
) -> Path:
    """Check an output file before any work: a new path, or an existing file with ``force``.

    A missing parent directory is created. Raises :class:`OutputError` for a directory, a symbolic
    link, a wrong suffix or an existing file without ``force``.
    """
    text = os.fspath(out)
    if text.strip() == "":
        raise OutputError(f"{option}: the path is empty; give a file name")
    p = Path(text)
    if suffixes and p.suffix.lower() not in suffixes:
        raise OutputError(f"{option} {text}: give a file name ending in {' or '.join(suffixes)}")
    if p.is_symlink():
        raise OutputError(f"{option} {text}: is a symbolic link; give the path of a regular file")
    if p.is_dir():
        raise OutputError(f"{option} {text}: is a directory; give a file name")
    if p.exists() and not force:
        raise OutputError(f"{option} {text}: exists; add --force to replace it")
    parent = Path(os.path.realpath(p.parent))
    created = _make_parents(parent, option)
    probe = parent / f".{p.name}.tmp-{secrets.token_hex(4)}"
    try:
        open(probe, "x").close()  # noqa: SIM115 - can this place be written?
        probe.unlink()
    except OSError as exc:
        _remove_empty(created)
        raise OutputError(f"{option} {text}: cannot write in {parent} ({exc.strerror})") from None
    return p
