"""Study directories (``dathc reproduce``): one file per run and a journal that makes them resumable.

A study directory holds ``<case>-<load>.csv`` (or ``.parquet``) per finished run, ``summary.json``
(one row per run), the report, and two hidden files: the marker of :mod:`dathc.io.outputs` (with the
study's settings) and the journal :data:`dathc.io.outputs.JOURNAL`, one JSON line per finished or
failed run, appended when its time-series file is in place. A run counts as finished when its
journal line and its file both exist, so a study killed at any moment (SIGKILL included) resumes
with nothing lost and nothing run twice; a torn last line is ignored and that run is run again.
"""

from __future__ import annotations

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


def finished(directory: Path) -> dict[str, dict[str, Any]]:
    """The runs whose journal entry is ``ok``, whose summary has the shape of one and whose
    time-series file is in place: key -> summary. Anything else is run again."""
    from dathc.io.summary_schema import is_summary

    out = {}
    for key, entry in read_journal(directory).items():
        name = entry.get("file")
        if (
            entry.get("status") == "ok"
            and isinstance(name, str)
            and name.startswith(key + ".")
            and (directory / name).is_file()
            and is_summary(entry.get("summary"))
        ):
            out[key] = entry["summary"]
    return out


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
        done = finished(source.parent)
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
