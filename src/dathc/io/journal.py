"""The one resumable journal of dathc's batch outputs: a study directory and a sweep store.

A directory that a batch fills unit by unit (a study of ``dathc reproduce``: one file per run; a
sweep store: one part file per batch of runs) records each unit in :data:`JOURNAL`, one JSON line
appended and flushed to disk once the unit's file is whole in place (written through a temporary
name and renamed), naming the file with its size and SHA-256::

    {"key": "3-F1", "status": "ok", "file": "3-F1.csv", "size": 55963, "sha256": "ed36...", ...}
    {"key": "3-F2", "status": "failed", "error": "..."}
    {"key": "part-00000012-1a2b3c4d", "status": "replaced"}

The rules of a resume are the same for both (:func:`check`):

- **finished**: the last record of a key is ``ok`` and its file is the one recorded (the size first,
  so a truncated file costs no hashing; a record of an older dathc without size or hash: the file
  read back). Kept, never run again.
- **changed**: the last record is ``ok`` but the file is missing, or not what dathc wrote. The unit
  is run again and its file replaced. A reader refuses a changed file in one line naming it and
  saying to run the same command again (:func:`changed_error`); a missing one is a unit not there.
- **failed**: the last record is ``failed``: run again.
- **replaced**: the last record is ``replaced``: a changed unit whose runs were run again under other
  keys (a sweep part), its file moved, as it is, to the store's ``changed/``; no longer part of the
  directory's results.
- **partial**: a file at a unit's name that no record names is what a kill between the file and its
  record leaves (or a directory of a dathc that kept no journal). Nothing of it is lost and nothing
  doubled: a file that holds its own results (a sweep part, its rows) is read as it is; one that does
  not (a study's time series, whose summary only the record holds) is run again and replaced.
- **foreign**: anything else in the directory is not dathc's: the layout names its own files
  (:mod:`dathc.io.outputs_fs` for a study, :func:`dathc.sweep.store.foreign_entries` for a store) and
  the directory is refused in the one line of :func:`foreign_error`; nothing of it is ever removed or
  written over.

A line that does not parse (torn by a kill: the last line, as a rule) is skipped, so its unit counts
as not recorded; a key recorded more than once counts by its last record (a unit run again after a
failure or a change). The next line appended starts on a line of its own.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dathc.io.outputs_fs import JOURNAL

__all__ = [
    "CHANGED",
    "JOURNAL",
    "REPLACED",
    "Checked",
    "Records",
    "append",
    "changed_error",
    "check",
    "describe",
    "foreign_error",
    "file_digest",
    "read",
    "redo_line",
    "some",
    "why_changed",
]

REPLACED = "replaced"
"""The status of a unit whose runs were run again under other keys (its file removed)."""
CHANGED = "changed since dathc wrote it"
"""The words of every message about a recorded file that is missing or not what dathc wrote."""

Entry = dict[str, Any]


def file_digest(path: Path) -> dict[str, Any]:
    """``{"size", "sha256"}`` of a file as written: recorded with its unit, checked on resume."""
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
            size += len(block)
    return {"size": size, "sha256": h.hexdigest()}


def append(directory: Path, entries: Iterable[Entry]) -> None:
    """Append records to the journal of ``directory``, one line each, flushed to disk before returning.

    A last line torn by a kill stays apart: the first record starts on a line of its own.
    """
    text = "".join(json.dumps(e, separators=(",", ":"), allow_nan=False) + "\n" for e in entries)
    if not text:
        return
    fd = os.open(directory / JOURNAL, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        end = os.lseek(fd, 0, os.SEEK_END)
        if end and os.pread(fd, 1, end - 1) != b"\n":
            text = "\n" + text
        os.write(fd, text.encode("utf-8"))
        os.fsync(fd)
    finally:
        os.close(fd)


@dataclass
class Records:
    """What a journal holds.

    Attributes
    ----------
    entries : dict
        key -> the last record of each key (in the order keys were first recorded).
    torn : int
        Lines that did not parse as a record (a line torn by a kill), skipped.
    repeated : set of str
        Keys recorded more than once (the last record counts).
    """

    entries: dict[str, Entry] = field(default_factory=dict)
    torn: int = 0
    repeated: set[str] = field(default_factory=set)


def read(directory: Path, key: re.Pattern[str]) -> Records:
    """The records of the journal of ``directory`` whose key matches ``key`` (none without a journal).

    A line that does not parse, is not an object, or has no such key is skipped and counted in
    :attr:`Records.torn`; the last record of a key wins.
    """
    out = Records()
    try:
        text = (directory / JOURNAL).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return out
    for line in text.splitlines():
        if not line.strip():
            continue
        try:
            entry = json.loads(line)
        except ValueError:
            entry = None
        name = entry.get("key") if isinstance(entry, dict) else None
        if not (isinstance(name, str) and key.match(name)):
            out.torn += 1
            continue
        if name in out.entries:
            out.repeated.add(name)
        out.entries[name] = entry
    return out


def _safe_name(name: Any) -> bool:
    """A recorded file name inside the directory: relative, no ``..``, no empty part."""
    if not isinstance(name, str) or not name or name.startswith("/") or "\\" in name:
        return False
    return all(part not in ("", ".", "..") for part in name.split("/"))


def why_changed(directory: Path, entry: Entry, legacy: Callable[[Path], str | None] | None = None) -> str | None:
    """Why the file of a record is not the one dathc wrote (None when it is).

    A record with ``size`` and ``sha256`` is checked by them, the size first; one of an older dathc
    without them by ``legacy`` (reading the file back; without it, the file counts as it is).
    Returns ``"missing"``, ``"N bytes where dathc wrote M"``, ``"its content differs from what dathc
    wrote"``, ``"unreadable (...)"`` or what ``legacy`` says.
    """
    path = directory / entry["file"]
    if path.is_symlink() or not path.is_file():
        return "missing"
    size, digest = entry.get("size"), entry.get("sha256")
    if isinstance(size, int) and isinstance(digest, str):
        try:
            now = path.stat().st_size
            if now != size:
                return f"{now} bytes where dathc wrote {size}"
            if file_digest(path)["sha256"] != digest:
                return "its content differs from what dathc wrote"
        except OSError as exc:
            return f"unreadable ({exc.strerror})"
        return None
    return None if legacy is None else legacy(path)


@dataclass
class Checked:
    """The units of a directory as its journal and files say (:func:`check`).

    Attributes
    ----------
    finished : dict
        key -> record of each unit whose last record is ``ok`` and whose file is the one recorded.
    changed : dict
        key -> ``"FILE: why"`` for each unit recorded ``ok`` whose file is missing or changed since:
        run again, its file replaced.
    failed : dict
        key -> record of each unit whose last record is ``failed``: run again.
    records : Records
        The journal as read.
    """

    finished: dict[str, Entry] = field(default_factory=dict)
    changed: dict[str, str] = field(default_factory=dict)
    failed: dict[str, Entry] = field(default_factory=dict)
    records: Records = field(default_factory=Records)


def check(
    directory: Path,
    key: re.Pattern[str],
    *,
    keys: Iterable[str] | None = None,
    accept: Callable[[str, Entry], bool] | None = None,
    legacy: Callable[[Path], str | None] | None = None,
) -> Checked:
    """Sort the units the journal of ``directory`` records into finished, changed and failed.

    Parameters
    ----------
    directory : Path
        A study directory or a sweep store.
    key : re.Pattern
        The names of the units (``3-F1``; ``part-00000012-1a2b3c4d``): other records are skipped.
    keys : iterable of str, optional
        Check only these units (default: every unit recorded).
    accept : callable, optional
        ``accept(key, record)``: whether an ``ok`` record has the shape the layout wants (its file's
        name, its summary); one that has not counts as not recorded.
    legacy : callable, optional
        Checks the file of a record without size and hash (:func:`why_changed`).
    """
    wanted = None if keys is None else set(keys)
    records = read(directory, key)
    out = Checked(records=records)
    for name, entry in records.entries.items():
        if wanted is not None and name not in wanted:
            continue
        if entry.get("status") == "failed":
            out.failed[name] = entry
            continue
        if entry.get("status") != "ok" or not _safe_name(entry.get("file")):
            continue
        if accept is not None and not accept(name, entry):
            continue
        why = why_changed(directory, entry, legacy)
        if why is None:
            out.finished[name] = entry
        else:
            out.changed[name] = f"{entry['file']}: {why}"
    return out


def some(items: Sequence[str], sep: str = ", ") -> str:
    """The first three of ``items`` and how many more."""
    return sep.join(items[:3]) + (f"{sep}and {len(items) - 3} more" if len(items) > 3 else "")


def redo_line(unit: str, changed: Sequence[str]) -> str:
    """The one line of a resume about finished units whose files are missing or changed (``"FILE:
    why"`` each): they are run again and their files replaced."""
    return (
        f"{len(changed)} finished {unit}(s) whose file is missing or {CHANGED}, "
        f"run again and rewritten: {some(list(changed), '; ')}"
    )


def changed_error(where: str, what: str, command: str) -> str:
    """The one line of a reader refusing a recorded file that is missing or changed (``what``:
    ``"FILE: why"``, ``where``: the directory and the unit); ``command`` redoes it."""
    return f"{where}: {what} ({CHANGED}); run the same `{command}` again to redo it"


def describe(names: Sequence[str]) -> str:
    """Up to three names, quoted, and how many more."""
    shown = ", ".join(repr(n) for n in names[:3])
    return shown + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def foreign_error(where: str, what: str, names: Sequence[str]) -> str:
    """The one line refusing a directory of dathc's (``what``: ``"a dathc study"``, ``"a sweep store"``)
    that also holds entries dathc did not write (``names``): nothing of them is removed or written over."""
    return (
        f"{where}: {what} that also holds files dathc did not write ({describe(names)}); "
        "move them away or give a new directory name"
    )
