"""Study directories (``dathc reproduce``): one file per run and a journal that makes them resumable.

A study directory holds ``<case>-<load>.csv`` (or ``.parquet``) per finished run, ``summary.json``
(one row per run), the report, and two hidden files: the marker of :mod:`dathc.io.outputs` (with the
study's settings) and the journal :data:`dathc.io.outputs.JOURNAL`, one JSON line per finished or
failed run, appended when its time-series file is in place, with the file's size and SHA-256. A run
counts as finished when its journal line exists and its file is the one recorded there, so a study
killed at any moment (SIGKILL included) resumes with nothing lost and nothing run twice; a torn last
line is ignored and that run is run again, and so is a run whose file was changed or removed since.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from dathc.errors import ConfigError
from dathc.io.outputs import JOURNAL, RUN_KEY, inspect, read_marker

_KEY = RUN_KEY


def run_key(case: int, load: str) -> str:
    """``"3-F1"``: the file stem and journal key of a study run."""
    return f"{case}-{load}"


def parse_key(key: str) -> tuple[int, str]:
    """``"3-F1"`` -> ``(3, "F1")``."""
    m = _KEY.match(key)
    if not m:
        raise ValueError(f"run: {key!r} is not a study run name such as '3-F1'")
    return int(m.group(1)), m.group(2)


def is_study(directory: Path) -> bool:
    """Whether ``directory`` is a study directory to read runs from (its marker or journal says so, or
    it holds nothing but the files of a dathc 0.1 study)."""
    marker = read_marker(directory)
    if marker is not None:
        return marker["kind"] == "study"
    return (directory / JOURNAL).is_file() or inspect(directory).state == "study"


def read_journal(directory: Path) -> dict[str, dict[str, Any]]:
    """Every run the journal records as finished: ``key -> entry`` (the last entry of a key wins).

    An entry is ``{"key", "status": "ok", "file", "summary"}`` or ``{"key", "status": "failed",
    "error"}``. Lines that do not parse (a line torn by a kill) are skipped.
    """
    out: dict[str, dict[str, Any]] = {}
    try:
        text = (directory / JOURNAL).read_text(encoding="utf-8", errors="replace")
    except OSError:
        return out
    for line in text.splitlines():
        try:
            entry = json.loads(line)
        except ValueError:
            continue
        if isinstance(entry, dict) and isinstance(entry.get("key"), str) and _KEY.match(entry["key"]):
            out[entry["key"]] = entry
    return out


def file_digest(path: Path) -> dict[str, Any]:
    """``{"size", "sha256"}`` of a file as written: recorded in its journal entry, checked on resume."""
    h = hashlib.sha256()
    size = 0
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
            size += len(block)
    return {"size": size, "sha256": h.hexdigest()}


def _broken(directory: Path, name: str, entry: dict[str, Any]) -> str | None:
    """Why the file of a finished run is not the one its journal entry recorded (None when it is).

    An entry with ``size`` and ``sha256`` is checked by them (the size first, so a truncated file
    costs no hashing); an entry of an older dathc, without them, by reading the file back."""
    path = directory / name
    if path.is_symlink() or not path.is_file():
        return "missing"
    size, digest = entry.get("size"), entry.get("sha256")
    if isinstance(size, int) and isinstance(digest, str):
        try:
            if path.stat().st_size != size:
                return f"{path.stat().st_size} bytes where dathc wrote {size}"
            if file_digest(path)["sha256"] != digest:
                return "its content differs from what dathc wrote"
        except OSError as exc:
            return f"unreadable ({exc.strerror})"
        return None
    from dathc.io.rundir import read_frame

    try:
        read_frame(path)
    except ConfigError as exc:
        text = str(exc)
        return text[len(str(path)) + 2 :] if text.startswith(f"{path}: ") else text
    return None


def check_finished(
    directory: Path, keys: Iterable[str] | None = None
) -> tuple[dict[str, dict[str, Any]], dict[str, str]]:
    """The finished runs of a study, each one's file checked against its journal entry.

    Parameters
    ----------
    directory : Path
        The study directory.
    keys : iterable of str, optional
        Check only these runs (default: every run the journal records as finished).

    Returns
    -------
    finished : dict
        key -> summary of each run whose journal entry is ``ok``, whose summary has the shape of one
        and whose time-series file is the one dathc wrote (:func:`_broken`).
    broken : dict
        key -> ``"FILE: why"`` for each run journalled ``ok`` whose file is missing or changed since:
        the run is to be run again.
    """
    from dathc.io.summary_schema import is_summary
    from dathc.simulation.summary import upgrade

    wanted = None if keys is None else set(keys)
    out: dict[str, dict[str, Any]] = {}
    broken: dict[str, str] = {}
    for key, entry in read_journal(directory).items():
        name = entry.get("file")
        if wanted is not None and key not in wanted:
            continue
        if not (
            entry.get("status") == "ok"
            and isinstance(name, str)
            and name.startswith(key + ".")
            and "/" not in name
            and is_summary(entry.get("summary"))
        ):
            continue
        why = _broken(directory, name, entry)
        if why is None:
            out[key] = upgrade(entry["summary"])  # a journal of an older dathc: its keys converted
        else:
            broken[key] = f"{name}: {why}"
    return out, broken


def finished(directory: Path) -> dict[str, dict[str, Any]]:
    """The runs whose journal entry is ``ok``, whose summary has the shape of one and whose
    time-series file is the one dathc wrote: key -> summary (:func:`check_finished`). Anything else
    is run again."""
    return check_finished(directory)[0]


def append_journal(directory: Path, entries: Iterable[dict[str, Any]]) -> None:
    """Append entries to the journal, one line each, flushed to disk before returning."""
    text = "".join(json.dumps(e, separators=(",", ":"), allow_nan=False) + "\n" for e in entries)
    if not text:
        return
    fd = os.open(directory / JOURNAL, os.O_RDWR | os.O_APPEND | os.O_CREAT, 0o666)
    try:
        end = os.lseek(fd, 0, os.SEEK_END)
        if end and os.pread(fd, 1, end - 1) != b"\n":
            text = "\n" + text  # a line torn by a kill stays apart from the next one
        os.write(fd, text.encode("utf-8"))
        os.fsync(fd)
    finally:
        os.close(fd)


def study_run_files(directory: Path, name: str | None) -> tuple[Path, Path] | None:
    """``(time-series file, summary source)`` of run ``name`` (``3-F1`` or ``3-F1.csv``) in a study.

    The summary source is the journal, or ``summary.json`` for a study of dathc 0.1. None when
    ``directory`` is not a study or holds no such run.
    """
    if name is None or not directory.is_dir() or not is_study(directory):
        return None
    stem = name.rsplit(".", 1)[0] if name.endswith((".csv", ".parquet")) else name
    if not _KEY.match(stem):
        return None
    for suffix in (".parquet", ".csv"):
        series = directory / f"{stem}{suffix}"
        if series.is_file():
            source = directory / JOURNAL if (directory / JOURNAL).is_file() else directory / "summary.json"
            return series, source
    return None


def study_run_summary(source: Path, key: str) -> dict[str, Any]:
    """The summary of run ``key`` from a study's journal (or a dathc 0.1 ``summary.json``).

    Raises
    ------
    ConfigError
        When the run has no summary there.
    """
    if source.name == JOURNAL:
        done, broken = check_finished(source.parent, [key])
        if key in broken:
            raise ConfigError(
                f"{source.parent}: run {key}: {broken[key]} (changed since dathc wrote it); run the same "
                f"`dathc reproduce --out {source.parent}` again to redo it"
            )
        if key not in done:
            raise ConfigError(f"{source.parent}: run {key} has not finished (the study's journal has no summary)")
        return done[key]
    try:
        rows = json.loads(source.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ConfigError(f"{source}: unreadable summary ({str(exc).splitlines()[0]})") from None
    case, load = parse_key(key)
    for row in rows if isinstance(rows, list) else []:
        if isinstance(row, dict) and row.get("case") == case and row.get("load") == load:
            return row
    raise ConfigError(f"{source}: no summary for run {key}")
