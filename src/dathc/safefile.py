"""Single output files: written whole or not at all, with the user's umask, never over a stranger's file.

Used by :mod:`dathc.io.outputs` (directories) and by every command that writes one file (``plot --out``,
``design --out``, ``init``, ``sweep summarize --report``, ``assess --proof``).

dathc's mark on a single file is its entry in the registry :data:`REGISTRY` of the file's directory:
the file's name, size and SHA-256, recorded by :func:`write_file` when it puts the file in place. A
file counts as dathc's (:func:`owned`) only while it is exactly what dathc wrote: ``--force`` replaces
such a file, and nothing else (a file of the user's, one written by other means, or one dathc wrote
and somebody edited since). The registry itself is written only where nothing is or where it is
dathc's (it names its kind); a file of that name that is not a registry is never replaced.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import secrets
import stat
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from dathc.children import signals_held
from dathc.errors import OutputError

REGISTRY = ".dathc-files.json"
"""The registry of the single files dathc wrote in a directory:
``{"kind": "dathc-files", "files": {NAME: {"size": bytes, "sha256": hex}}}``."""

_REGISTRY_KIND = "dathc-files"
_REGISTRY_MAX_BYTES = 16 * 1024 * 1024
"""A larger file of the registry's name is not dathc's registry (about 100,000 entries fit)."""


def temp_name(path: Path) -> Path:
    """A fresh hidden sibling name for a temporary file (``.NAME.tmp-<8 hex>``)."""
    return path.with_name(f".{path.name}.tmp-{secrets.token_hex(4)}")


def write_new(path: Path, text: str) -> None:
    """Create ``path`` (which must not exist) with ``text``, with the user's umask."""
    with open(path, "x", encoding="utf-8") as fh:
        fh.write(text)


def make_parents(parent: Path, option: str) -> list[Path]:
    """Create the missing ancestors of a target; returns those created, outermost first.

    Raises
    ------
    OutputError
        When an ancestor is a file or cannot be created.
    """
    missing: list[Path] = []
    p = parent
    while not p.exists():
        missing.append(p)
        p = p.parent
    if not p.is_dir():
        raise OutputError(f"{option}: {p} is a file, not a directory")
    created: list[Path] = []
    for d in reversed(missing):
        try:
            d.mkdir()
        except OSError as exc:
            remove_empty(created)
            raise OutputError(f"{option}: cannot create the directory {d} ({exc.strerror})") from None
        created.append(d)
    return created


def remove_empty(dirs: Sequence[Path]) -> None:
    """Remove directories this command created, innermost first, where they are still empty."""
    for d in reversed(dirs):
        with contextlib.suppress(OSError):
            d.rmdir()


def atomic_write(path: str | os.PathLike[str], write: Callable[[Path], object]) -> None:
    """Write a file through a temporary sibling renamed into place (it appears whole or not at all).

    ``write(tmp_path)`` writes the content. Missing parent directories are created now, when there is
    something to write. Replacing an existing ``path`` is the caller's decision (:func:`check_file`).
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_name(p)
    reserved = False
    try:
        with signals_held():  # a Ctrl-C between reserving the name and knowing it is ours leaves no debris
            open(tmp, "xb").close()  # noqa: SIM115 - reserve the name, with the umask's permissions
            reserved = True
        write(tmp)
        os.replace(tmp, p)  # tmp is this process's own file
    except BaseException:
        if reserved:
            tmp.unlink(missing_ok=True)
        raise


def _nearest_existing(p: Path) -> Path:
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_file(
    out: str | os.PathLike[str],
    *,
    force: bool = False,
    option: str = "--out",
    suffixes: Sequence[str] = (),
    inputs: Iterable[str | os.PathLike[str] | None] = (),
) -> Path:
    """Check an output file before any work: a new path, or, with ``force``, a file dathc wrote.

    Nothing is created: missing parent directories are made when the file is written (by
    :func:`write_file`, which checks again and marks the file as dathc's). Raises
    :class:`OutputError` for an empty path, a wrong suffix, a symbolic link, a directory, one of the
    command's ``inputs`` (with or without ``force``), an existing file dathc did not write (or that
    changed since), an existing file of dathc's without ``force``, or a place that cannot be written.
    """
    text = os.fspath(out)
    if text.strip() == "":
        raise OutputError(f"{option}: the path is empty; give a file name")
    p = Path(text)
    if p.name == REGISTRY:
        raise OutputError(f"{option} {text}: is the name of dathc's registry of its files; give another name")
    if suffixes and p.suffix.lower() not in suffixes:
        raise OutputError(f"{option} {text}: give a file name ending in {' or '.join(suffixes)}")
    if p.is_symlink():
        raise OutputError(f"{option} {text}: is a symbolic link; give the path of a regular file")
    if p.is_dir():
        raise OutputError(f"{option} {text}: is a directory; give a file name")
    same = is_input(p, inputs)
    if same is not None:
        raise OutputError(
            f"{option} {text}: is the input file {same} of this command; write the output to another file"
        )
    if p.exists() and not owned(p):
        raise OutputError(f"{option} {text}: {NOT_OURS}")
    if p.exists() and not force:
        raise OutputError(f"{option} {text}: exists (written by dathc); add --force to replace it")
    base = _nearest_existing(Path(os.path.realpath(p.parent)))
    if not base.is_dir():
        raise OutputError(f"{option} {text}: {base} is a file, not a directory")
    probe = temp_name(base / p.name)
    try:
        open(probe, "x").close()  # noqa: SIM115 - can this place be written?
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"{option} {text}: cannot write in {base} ({exc.strerror})") from None
    if base == Path(os.path.realpath(p.parent)) and _registry(base) is None:
        raise OutputError(f"{option} {text}: {base / REGISTRY} is not dathc's registry of its files; move it away")
    return p


# --------------------------------------------------------------------------- dathc's mark on its files

NOT_OURS = (
    "exists and is not a file dathc wrote (or it was changed since), so dathc never replaces it, even with "
    "--force; give another name, or move it away"
)
"""The end of the one line that refuses an existing file without dathc's mark."""


def is_input(out: Path, inputs: Iterable[str | os.PathLike[str] | None]) -> Path | None:
    """The input file (of ``inputs``) that ``out`` names, links and hard links followed, or None."""
    real = os.path.realpath(out)
    for f in inputs:
        if f is None:
            continue
        if os.path.realpath(f) == real:
            return Path(f)
        with contextlib.suppress(OSError):
            if os.path.samefile(f, out):
                return Path(f)
    return None


@contextlib.contextmanager
def _dir_lock(directory: Path) -> Iterator[None]:
    """An exclusive advisory lock on a directory while its registry is read and rewritten."""
    fd = os.open(directory, os.O_RDONLY | os.O_DIRECTORY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _digest(path: Path) -> tuple[int, str] | None:
    """The size [bytes] and SHA-256 of a regular file (never through a link), or None."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return None
    h = hashlib.sha256()
    size = 0
    with os.fdopen(fd, "rb") as fh:
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            return None
        while chunk := fh.read(1 << 20):
            h.update(chunk)
            size += len(chunk)
    return size, h.hexdigest()


def _registry(directory: Path) -> dict[str, Any] | None:
    """The entries of a directory's registry; ``{}`` where there is none, None where a file of that
    name is not dathc's registry (it is then never written)."""
    p = directory / REGISTRY
    if not p.exists() and not p.is_symlink():
        return {}
    if p.is_symlink() or not p.is_file():
        return None
    try:
        if p.stat().st_size > _REGISTRY_MAX_BYTES:
            return None
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError, RecursionError):
        return None
    if not isinstance(data, dict) or data.get("kind") != _REGISTRY_KIND or not isinstance(data.get("files"), dict):
        return None
    return data["files"]


def registry_ok(directory: str | os.PathLike[str]) -> bool:
    """Whether ``directory`` has no registry or dathc's own (a file of that name that is not one is never written)."""
    return _registry(Path(directory)) is not None


def owned(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` is a regular file exactly as dathc wrote it (its registry entry matches)."""
    p = Path(path)
    if p.is_symlink() or not p.is_file():
        return False
    entry = (_registry(p.parent) or {}).get(p.name)
    if not isinstance(entry, dict):
        return False
    with contextlib.suppress(OSError):
        if p.stat().st_size != entry.get("size"):
            return False
    found = _digest(p)
    return found is not None and [found[0], found[1]] == [entry.get("size"), entry.get("sha256")]


def _record(directory: Path, entries: dict[str, tuple[int, str] | None], where: str) -> None:
    """Under the directory's lock: set (or, for None, drop) registry entries; entries of files that
    are gone are dropped too."""
    files = _registry(directory)
    if files is None:
        raise OutputError(f"{where}: {directory / REGISTRY} is not dathc's registry of its files; move it away")
    for name, digest in entries.items():
        if digest is None:
            files.pop(name, None)
        else:
            files[name] = {"size": digest[0], "sha256": digest[1]}
    files = {n: e for n, e in sorted(files.items()) if (directory / n).is_file()}
    text = json.dumps({"kind": _REGISTRY_KIND, "files": files}, indent=1) + "\n"
    reg = directory / REGISTRY
    tmp = temp_name(reg)
    try:
        write_new(tmp, text)
        os.replace(tmp, reg)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"{where}: cannot record it in {reg} ({exc.strerror})") from None


def write_file(
    path: str | os.PathLike[str],
    write: Callable[[Path], object],
    *,
    force: bool = False,
    option: str = "--out",
) -> Path:
    """Write a single output file whole (as :func:`atomic_write`) and mark it as dathc's.

    ``write(tmp_path)`` writes the content. Just before the file is put in place, under the lock of
    its directory, the target is checked again: it must be missing, or (with ``force``) a file dathc
    wrote and nobody changed since (:func:`owned`); then it is replaced and recorded in the registry.
    Check the place before any work with :func:`check_file`.

    Raises
    ------
    OutputError
        When the target appeared or changed while this command ran (it is left as it is and this
        result discarded), or the registry cannot be written.
    """
    p = Path(path)
    created = make_parents(p.parent, option)
    tmp = temp_name(p)
    try:
        open(tmp, "xb").close()  # noqa: SIM115 - reserve the name, with the umask's permissions
    except OSError as exc:
        remove_empty(created)
        raise OutputError(f"{option} {p}: cannot write in {p.parent} ({exc.strerror})") from None
    try:
        write(tmp)
        digest = _digest(tmp)
        if digest is None:
            raise OutputError(f"{option} {p}: its temporary file {tmp} vanished while it was written")
        with _dir_lock(p.parent):
            if p.is_symlink() or p.is_dir() or (p.exists() and not (force and owned(p))):
                raise OutputError(
                    f"{option} {p}: appeared or changed while this command ran; it was left as it is and this "
                    "result discarded"
                )
            if _registry(p.parent) is None:
                raise OutputError(
                    f"{option} {p}: {p.parent / REGISTRY} is not dathc's registry of its files; move it away"
                )
            os.replace(tmp, p)  # tmp is this process's own file
            _record(p.parent, {p.name: digest}, f"{option} {p}")
    except BaseException:
        tmp.unlink(missing_ok=True)
        remove_empty(created)
        raise
    return p


def create_file(path: str | os.PathLike[str], text: str) -> None:
    """Create ``path`` (which must not exist) with ``text`` and mark it as dathc's (as :func:`write_new`)."""
    p = Path(path)
    write_new(p, text)
    with _dir_lock(p.parent):
        _record(p.parent, {p.name: _digest(p)}, str(p))
