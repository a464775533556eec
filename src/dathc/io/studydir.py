"""Study directories (``dathc reproduce``): one file per run and the journal that makes them resumable.

A study directory holds ``<case>-<load>.csv`` (or ``.parquet``) per finished run, ``summary.json``
(one row per run), the report, and two hidden files: the marker of :mod:`dathc.io.outputs` (with the
study's settings) and the one journal of :mod:`dathc.io.journal` (also a sweep store's), one JSON
line per finished or failed run, appended when its time-series file is in place, with the file's
size and SHA-256 and the run's summary. A run counts as finished when its journal line exists and its
file is the one recorded there, so a study killed at any moment (SIGKILL included) resumes with
nothing lost and nothing run twice; a torn last line is ignored and that run is run again, and so is
a run whose file was changed or removed since, or whose file has no line (killed between the two:
the summary is only in the journal), its file replaced.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from dathc.errors import ConfigError
from dathc.io import journal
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
    """Every run the journal records: ``key -> entry``, the last entry of a key winning
    (:func:`dathc.io.journal.read`).

    An entry is ``{"key", "status": "ok", "file", "size", "sha256", "summary"}`` or ``{"key",
    "status": "failed", "error"}``. Lines that do not parse (a line torn by a kill) are skipped.
    """
    return journal.read(directory, _KEY).entries


def _study_entry(key: str, entry: dict[str, Any]) -> bool:
    """An ``ok`` record of a study's run: its own file, next to the journal, and a summary."""
    from dathc.io.summary_schema import is_summary

    name = entry["file"]
    return name.startswith(key + ".") and "/" not in name and is_summary(entry.get("summary"))


def _read_back(path: Path) -> str | None:
    """Why the file of a record of an older dathc (without size and hash) does not read (None: it does)."""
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
    """The finished runs of a study, each one's file checked against its journal entry by the rules of
    the one journal (:func:`dathc.io.journal.check`).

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
        and whose time-series file is the one dathc wrote.
    broken : dict
        key -> ``"FILE: why"`` for each run journalled ``ok`` whose file is missing or changed since:
        the run is to be run again.
    """
    from dathc.simulation.summary import upgrade

    found = journal.check(directory, _KEY, keys=keys, accept=_study_entry, legacy=_read_back)
    # a journal of an older dathc: its summaries' keys converted
    return {k: upgrade(e["summary"]) for k, e in found.finished.items()}, found.changed


def finished(directory: Path) -> dict[str, dict[str, Any]]:
    """The runs whose journal entry is ``ok``, whose summary has the shape of one and whose
    time-series file is the one dathc wrote: key -> summary (:func:`check_finished`). Anything else
    is run again."""
    return check_finished(directory)[0]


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
            command = f"dathc reproduce --out {source.parent}"
            raise ConfigError(journal.changed_error(f"{source.parent}: run {key}", broken[key], command))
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
