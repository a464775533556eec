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

Single files (``plot --out``, ``design --out``, ``init``, reports) are checked by :func:`check_file`
and written by :func:`write_file`, which marks each as dathc's in its directory's registry
:data:`REGISTRY`; ``--force`` replaces only a file that carries that mark and is unchanged, and
never an input of the same command. A folder of such files (``sweep summarize --report DIR``,
``assess --proof DIR``) is checked by :func:`check_report_dir`: like a run directory, it may hold
only dathc's files.

Errors raise :class:`dathc.errors.OutputError` with one line naming the option and what to change.

The name rules, the inspection of what lies at a path, the locks, the atomic exchange and the
removals are in :mod:`dathc.io.outputs_fs`; this module is their public face.
"""

from __future__ import annotations

import fcntl
import json
import os
import secrets
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from dathc.errors import OutputError
from dathc.io.journal import describe, foreign_error
from dathc.io.outputs_fs import (
    _STAGING_TAG,
    _TEMP,
    JOURNAL,
    MARKER,
    RUN_KEY,
    Existing,
    Kind,
    _clean_stale,
    _dir_lock,
    _exchange,
    _held,
    inspect,
    marker_kind,
    read_marker,
    remove_output,
    remove_report,
    try_lock,
)
from dathc.safefile import (
    NOT_OURS,
    REGISTRY,
    atomic_write,
    check_file,
    create_file,
    make_parents,
    owned,
    registry_ok,
    remove_empty,
    temp_name,
    write_file,
)

__all__ = [
    "JOURNAL",
    "MARKER",
    "NOT_OURS",
    "REGISTRY",
    "RUN_KEY",
    "OutputDir",
    "atomic_write",
    "check_dir",
    "check_file",
    "check_report_dir",
    "create_file",
    "inspect",
    "marker_kind",
    "owned",
    "prepare_dir",
    "read_marker",
    "registry_ok",
    "remove_output",
    "remove_report",
    "try_lock",
    "write_file",
]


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


# --------------------------------------------------------------------------- the output directory


def _marker_text(kind: Kind, settings: dict[str, Any]) -> str:
    from dathc._version import __version__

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
            elif _exchange(self.path, self.target):  # looked up here at call time: tests replace it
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
    if now.state == "foreign" and now.marker:
        raise OutputError(foreign_error(f"{option} {shown}", f"a dathc {now.marker['kind']}", now.foreign))
    if now.state == "foreign":
        raise OutputError(
            f"{option} {shown}: exists and is not a dathc {what} directory (it holds {describe(now.foreign)}); "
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
        from dathc.safefile import write_new

        try:
            write_new(target / MARKER, _marker_text(kind, settings))
        except FileExistsError:
            raise OutputError(f"{where}: another dathc process is creating it; try again") from None
    fd = try_lock(target / MARKER)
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


# --------------------------------------------------------------------------- a folder of single files


def check_report_dir(
    out: str | os.PathLike[str],
    *,
    files: Sequence[str],
    force: bool = False,
    option: str = "--report",
    dirs: Mapping[str, Callable[[Path], list[str]]] | None = None,
    inputs: Iterable[str | os.PathLike[str] | None] = (),
) -> Path:
    """Check a folder of single files (a report) before any work; returns its resolved path.

    The folder may be missing (it is created when the files are written), empty, or hold only what
    dathc wrote there: its registry, the ``files`` carrying dathc's mark (:func:`owned`), dathc's
    temporary files, and the subdirectories named in ``dirs`` whose function finds nothing foreign
    in them (it returns the foreign entries, named relative to the subdirectory).

    Raises
    ------
    OutputError
        A file, the root directory, a folder holding an input of the command or anything dathc did
        not write (a link included), or one holding a previous report without ``force``.
    """
    target = resolve(out, option)
    shown = os.fspath(out)
    held = _holds(target, inputs)
    if held is not None:
        raise OutputError(f"{option} {shown}: holds the input file {held}; write the report to another directory")
    if target == Path(target.anchor):
        raise OutputError(f"{option} {shown}: is the root directory; give a new directory name")
    if not target.exists():
        return target
    if not target.is_dir():
        raise OutputError(f"{option} {shown}: is an existing file; give a directory name")
    subdirs = dirs or {}
    foreign: list[str] = []
    previous = False
    for p in sorted(target.iterdir()):
        name = p.name
        if p.is_symlink():
            foreign.append(name)
        elif name in subdirs and p.is_dir():
            foreign += [f"{name}/{q}" for q in subdirs[name](p)]
        elif (name == REGISTRY and registry_ok(target)) or (_TEMP.match(name) and p.is_file()):
            continue
        elif name in files and owned(p):
            previous = True
        else:
            foreign.append(name)
    if foreign:
        raise OutputError(
            f"{option} {shown}: holds files dathc did not write, or changed since ({describe(foreign)}); dathc "
            "never writes into such a folder: give a new directory name"
        )
    if previous and not force:
        raise OutputError(f"{option} {shown}: holds a previous dathc report; add --force to replace it")
    return target
