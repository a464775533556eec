"""Safe places to write: dathc writes where nothing is, or where it wrote before, and nowhere else.

The rules, for every command that writes a directory (``simulate --out``, ``reproduce --out``):

* A path that does not exist is created, missing parent directories included (and removed again
  if the command fails before anything is kept). An empty directory is written into; it stays the
  same directory (its permissions and owner are kept).
* An existing directory is written into only if it is empty or a dathc output of the same kind: a
  run directory (``simulate``) or a study directory (``reproduce``), recognised by its marker file
  :data:`MARKER` (or, for outputs of dathc 0.1, by holding nothing but dathc's own file names). A
  directory that holds anything dathc did not write, a symbolic link included, is refused, and so is
  one that holds an input file of the command.
* A previous output is replaced only with ``force``, and only by a complete result: the new one is
  written into a private staging directory beside the target and swapped in at the end (an atomic
  exchange where the system has one), so a failed or interrupted command leaves the previous one as
  it was.
* Symbolic links given as the output are followed (the link stays); a dangling one is refused.
* Staging directories of processes that are gone are cleaned up (or, after a crash between two
  renames, the previous output is restored) by the next command writing to the same place. Two
  commands writing the same target at once never both succeed silently: the second is told, and its
  result is discarded.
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
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from .errors import OutputError
from .safefile import atomic_write, check_file, make_parents, remove_empty, temp_name

__all__ = [
    "JOURNAL",
    "MARKER",
    "RUN_KEY",
    "OutputDir",
    "atomic_write",
    "check_dir",
    "check_file",
    "inspect",
    "prepare_dir",
    "read_marker",
    "remove_output",
    "remove_report",
]

MARKER = ".dathc.json"
"""The file that marks a directory as dathc's: ``{"kind": "run" | "study", "version", "id", "settings"}``."""

JOURNAL = ".dathc-runs.jsonl"
"""A study's journal: one JSON line per finished run, appended as the runs finish."""

RUN_KEY = re.compile(r"^(\d{1,2})-(F\d)$")
"""The name of one run of a study, ``3-F1``: its file stem and journal key."""

_STAGING_TAG = ".dathc-staging"
_RUN_FILES = frozenset(
    {"timeseries.csv", "timeseries.parquet", "summary.json", "system.toml", "plot.png", "plot.svg", "plot.pdf"}
)
_STUDY_FILES = frozenset({"summary.json", "failures.txt", "INTERRUPTED", "report.html", "report.md", JOURNAL})
_STUDY_RUN = re.compile(r"^\d{1,2}-F\d\.(csv|parquet|png|svg|pdf)$")
_FIGURE = re.compile(r"^fig\d\d_[A-Za-z0-9_\-]+\.png$")
_TEMP = re.compile(r"^\..+\.tmp-[0-9a-f]{8}$")

Kind = Literal["run", "study"]


def _own_name(kind: Kind, name: str) -> bool:
    if name in (MARKER, _STAGING_TAG) or _TEMP.match(name):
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
    ``foreign``). ``marker`` is the parsed marker file, ``{}`` for an output of dathc 0.1.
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
        return Existing("foreign", tuple(foreign)) if foreign else Existing(marker["kind"], marker=marker)
    if MARKER in names:
        return Existing("foreign", (f"an unreadable {MARKER}",))
    legacy: dict[Kind, bool] = {
        "run": "summary.json" in names and any(n.startswith("timeseries.") for n in names),
        "study": "summary.json" in names and any(_STUDY_RUN.match(n) for n in names),
    }
    for kind in ("run", "study"):
        if legacy[kind] and not _foreign_entries(path, kind):  # type: ignore[arg-type]
            return Existing(kind)  # type: ignore[arg-type]
    return Existing("foreign", tuple(sorted(names)))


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


def _held(path: Path) -> bool:
    """Whether another process holds the lock on ``path`` (a study's marker while it is written)."""
    if not path.is_file():
        return False
    fd = _try_lock(path)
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
            fd = _try_lock(tag)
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


# --------------------------------------------------------------------------- the output directory


def _marker_text(kind: Kind, settings: dict[str, Any]) -> str:
    from . import __version__

    body = {"kind": kind, "version": __version__, "id": secrets.token_hex(8), "settings": settings}
    return json.dumps(body, indent=2) + "\n"


@dataclass
class OutputDir:
    """A directory being written: ``path`` is where files go now, ``target`` where they end up.

    Made by :func:`prepare_dir`. ``mode`` is ``new`` (nothing was there), ``replace`` (a previous
    dathc output is replaced at :meth:`commit`) or ``resume`` (a study is continued in place).
    Files are staged in ``path`` unless the output is written in place (``path == target``).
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
    lock_fd: int | None = None
    done: bool = False

    @property
    def staged(self) -> bool:
        """Whether files go to a staging directory that :meth:`commit` moves into place."""
        return self.path != self.target

    def commit(self) -> None:
        """Move the staged result into place (or finish an output written in place).

        Raises
        ------
        OutputError
            When the target changed while this command ran (another dathc process wrote it, or it
            is being written now); this result is then discarded and the target left as it is.
        """
        if self.done:
            return
        try:
            if self.staged:
                self._swap_in()
        except BaseException:
            self.abandon()
            raise
        self._release()
        self.done = True

    def _swap_in(self) -> None:
        parent = self.target.parent
        with _dir_lock(parent):
            now = inspect(self.target)
            changed = (now.state, now.marker.get("id")) != (self.previous.state, self.previous.marker.get("id"))
            if changed or _held(self.target / MARKER):
                raise OutputError(
                    f"{self.option} {self.shown or self.target}: changed while this command ran (another dathc "
                    "process wrote it, or is writing it); it was left as it is and this result discarded"
                )
            if now.state == "missing":
                os.rename(self.path, self.target)
            elif now.state == "empty":  # keep the user's directory: move the files in, the marker last
                for p in sorted(self.path.iterdir(), key=lambda q: q.name == MARKER):
                    if p.name != _STAGING_TAG:
                        os.rename(p, self.target / p.name)
            elif _exchange(self.path, self.target):
                remove_output(self.path, self.kind)  # the previous output, now under the staging name
            else:
                old = parent / f".{self.target.name}.old-{secrets.token_hex(4)}"
                os.rename(self.target, old)
                os.rename(self.path, self.target)
                remove_output(old, self.kind)
            (self.target / _STAGING_TAG).unlink(missing_ok=True)
            remove_output(self.path, self.kind)  # the emptied staging directory, where it is left

    def abandon(self) -> None:
        """Discard what was staged (an output written in place keeps what finished)."""
        if self.done:
            return
        if self.staged:
            remove_output(self.path, self.kind)
        remove_empty(self.created)
        self._release()
        self.done = True

    def _release(self) -> None:
        if self.lock_fd is not None:
            os.close(self.lock_fd)
            self.lock_fd = None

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
    settings: dict[str, Any] | None = None,
) -> tuple[Path, Existing]:
    """Check an output directory before any work: returns its resolved path and what lies there.

    Raises
    ------
    OutputError
        For a file, a foreign directory, one holding an input, a dathc output of the other kind, a
        previous run without ``force``, a study made with other (or unknown) ``settings`` without
        ``force``, or the current directory (or an ancestor of it) where it would be replaced.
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
        raise OutputError(f"{option} {shown}: holds a dathc {now.state}, not a {what}; give a new directory name")
    if now.state == "run" and not force:
        raise OutputError(f"{option} {shown}: holds a previous dathc run; add --force to replace it")
    if now.state == "study" and not force and settings is not None:
        _same_settings(now.marker, settings, f"{option} {shown}")
    cwd = Path(os.path.realpath(os.getcwd()))
    if now.state == kind and (kind == "run" or force) and (target == cwd or target in cwd.parents):
        raise OutputError(f"{option} {shown}: is the current directory (or holds it); run dathc from elsewhere")
    return target, now


def _same_settings(marker: dict[str, Any], settings: dict[str, Any], where: str) -> None:
    before = marker.get("settings")
    if not isinstance(before, dict):
        raise OutputError(f"{where}: holds a study of an earlier dathc, made with unknown settings; add --force")
    for k in sorted(set(before) | set(settings)):
        if before.get(k) != settings.get(k):
            raise OutputError(
                f"{where}: holds a study made with {k} = {before.get(k)}, this one has {k} = {settings.get(k)}; "
                "add --force to replace it, or give a new directory name"
            )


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
        Stored in the marker; a study is resumed only with the same settings.
    in_place : bool
        Write a new or resumed output directly into the target (studies: finished runs are kept
        even if the process is killed) instead of staging it; a replacement is always staged.

    Returns
    -------
    OutputDir
        Use as a context manager: committed when the block succeeds, abandoned when it raises.
    """
    early = resolve(out, option).parent
    if early.is_dir():  # first put back what a crash left hidden, so that the checks see it
        with _dir_lock(early):
            _clean_stale(early, resolve(out, option).name)
    target, now = check_dir(out, kind=kind, force=force, inputs=inputs, option=option, settings=settings)
    created = make_parents(target.parent, option)
    shown = os.fspath(out)
    try:
        with _dir_lock(target.parent):
            _clean_stale(target.parent, target.name)
            if in_place and (now.state in ("missing", "empty") or (now.state == kind and not force)):
                return _open_in_place(target, now, kind, option, shown, created, settings or {})
            return _open_staged(target, now, kind, option, shown, created, settings or {})
    except BaseException:
        remove_empty(created)
        raise


def _probe(directory: Path, where: str) -> None:
    probe = temp_name(directory / "probe")
    try:
        open(probe, "x").close()  # noqa: SIM115 - can this place be written?
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"{where}: cannot write there ({exc.strerror})") from None


def _open_in_place(
    target: Path, now: Existing, kind: Kind, option: str, shown: str, created: list[Path], settings: dict[str, Any]
) -> OutputDir:
    where = f"{option} {shown}"
    try:
        if now.state == "missing":
            target.mkdir()
            created.append(target)
    except OSError as exc:
        raise OutputError(f"{where}: cannot write in {target.parent} ({exc.strerror})") from None
    _probe(target, where)
    if now.state in ("missing", "empty"):
        from .safefile import write_new

        try:
            write_new(target / MARKER, _marker_text(kind, settings))
        except FileExistsError:
            raise OutputError(f"{where}: another dathc process is creating it; try again") from None
    fd = _try_lock(target / MARKER)
    if fd is None:
        raise OutputError(f"{where}: another dathc process is writing it now; wait for it to finish")
    for p in target.iterdir():  # temporary files of an earlier writer that was killed (we hold the lock)
        if _TEMP.match(p.name) and p.is_file() and not p.is_symlink():
            p.unlink()
    mode: Literal["new", "resume"] = "resume" if now.state == kind else "new"
    return OutputDir(target, target, kind, mode, option, now, shown, created, read_marker(target) or {}, fd)


def _open_staged(
    target: Path, now: Existing, kind: Kind, option: str, shown: str, created: list[Path], settings: dict[str, Any]
) -> OutputDir:
    stage = target.parent / f".{target.name}.partial-{secrets.token_hex(4)}"
    fd = None
    try:
        stage.mkdir()
        tag = os.open(stage / _STAGING_TAG, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        try:
            fcntl.flock(tag, fcntl.LOCK_EX)  # held until commit or abandon: the stage is alive
            os.write(tag, json.dumps({"kind": kind}).encode())
        except BaseException:
            os.close(tag)
            raise
        fd = tag
        with open(stage / MARKER, "x", encoding="utf-8") as fh:
            fh.write(_marker_text(kind, settings))
    except OSError as exc:
        if fd is not None:
            os.close(fd)
        remove_output(stage, kind)
        raise OutputError(f"{option} {shown}: cannot write in {target.parent} ({exc.strerror})") from None
    mode: Literal["new", "replace"] = "replace" if now.state == kind else "new"
    return OutputDir(target, stage, kind, mode, option, now, shown, created, read_marker(stage) or {}, fd)
