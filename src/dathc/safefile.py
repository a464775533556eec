"""Single output files: written whole or not at all, with the user's umask, never over a stranger's file.

Used by :mod:`dathc.io.outputs` (directories) and by every command that writes one file (``plot --out``,
``design --out``, ``init``).
"""

from __future__ import annotations

import contextlib
import os
import secrets
from collections.abc import Callable, Sequence
from pathlib import Path

from dathc.errors import OutputError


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
    open(tmp, "xb").close()  # noqa: SIM115 - reserve the name, with the umask's permissions
    try:
        write(tmp)
        os.replace(tmp, p)  # tmp is this process's own file
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _nearest_existing(p: Path) -> Path:
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def check_file(
    out: str | os.PathLike[str], *, force: bool = False, option: str = "--out", suffixes: Sequence[str] = ()
) -> Path:
    """Check an output file before any work: a new path, or an existing file with ``force``.

    Nothing is created: missing parent directories are made when the file is written. Raises
    :class:`OutputError` for an empty path, a wrong suffix, a symbolic link, a directory, an existing
    file without ``force``, or a place that cannot be written.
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
    base = _nearest_existing(Path(os.path.realpath(p.parent)))
    if not base.is_dir():
        raise OutputError(f"{option} {text}: {base} is a file, not a directory")
    probe = temp_name(base / p.name)
    try:
        open(probe, "x").close()  # noqa: SIM115 - can this place be written?
        probe.unlink()
    except OSError as exc:
        raise OutputError(f"{option} {text}: cannot write in {base} ({exc.strerror})") from None
    return p
