"""The parts of a sweep store's ``results/``: which runs each holds, checked by the journal and the plan.

A part is recorded in the store's journal (:mod:`dathc.io.journal`, a study's too) once it is whole in
place. Every reader and a resume go through :func:`index_parts`: a part the journal records whose file
changed since dathc wrote it is refused by a reader and left out (its runs run again) by a resume; a
part no record names (a store of a dathc that kept no journal, a kill between a part and its record)
is read as it is; each run is keyed by its ``sample`` and checked by its ``run_id``
(:func:`check_plan`).
"""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Any

from dathc.errors import OutputError
from dathc.io import journal

RESULTS = "results"
PART = re.compile(r"^part-\d{8}-[0-9a-f]{8}\.parquet$")
"""A part's file name: ``part-<first sample>-<id>.parquet``."""
_PART_KEY = re.compile(r"^part-\d{8}-[0-9a-f]{8}$")
"""A part's key in the journal: its file's stem."""
OLD_COLUMNS = {"stage1_reversal": "stage_reversal"}
"""Columns of a format-1 part under their current names: old name -> name."""


def part_files(results: Path) -> list[Path]:
    """The part files of a store's ``results/`` (dathc's names only), in name order."""
    if not results.is_dir():
        return []
    return sorted(p for p in results.iterdir() if PART.match(p.name) and p.is_file() and not p.is_symlink())


def read_columns(part: Path, columns: list[str] | None) -> Any:
    import pyarrow.parquet as pq

    try:
        return pq.read_table(part, columns=columns)
    except (OSError, ValueError, KeyError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise OutputError(f"{part}: an unreadable part of the store ({first}); move it away and run again") from None


def current_columns(table: Any) -> Any:
    """A part's table with the current column names and order (a part of format 1 or 2).

    The old names of :data:`OLD_COLUMNS` are renamed, the summary columns
    (:data:`dathc.sweep.worker.SUMMARY_COLUMNS`) put in their current order after the others, and
    one a part lacks is added as nulls of its type.
    """
    import pyarrow as pa

    from dathc.sweep.worker import SUMMARY_COLUMNS, arrow_type

    names = [OLD_COLUMNS.get(n, n) for n in table.column_names]
    if names != table.column_names:
        table = table.rename_columns(names)
    summary = [c for c, _, _ in SUMMARY_COLUMNS]
    if names[-len(summary) :] == summary:
        return table
    for c, t, _ in SUMMARY_COLUMNS:
        if c not in names:
            table = table.append_column(pa.field(c, arrow_type(t)), pa.nulls(table.num_rows, arrow_type(t)))
    return table.select([n for n in names if n not in summary] + summary)


def _part_record(key: str, entry: dict[str, Any]) -> bool:
    """A part's ``ok`` record: its file under ``results/`` and the samples it holds."""
    samples = entry.get("samples")
    return (
        entry["file"] == f"{RESULTS}/{key}.parquet"
        and isinstance(samples, list)
        and all(isinstance(x, int) and not isinstance(x, bool) for x in samples)
    )


def changed_parts(store: Path) -> dict[str, tuple[str, set[int]]]:
    """The parts the store's journal records whose file is missing or changed since dathc wrote it
    (:func:`dathc.io.journal.check`): part file name -> (``"results/NAME: why"``, its recorded samples)."""
    found = journal.check(store, _PART_KEY, accept=_part_record)
    return {
        f"{key}.parquet": (why, set(found.records.entries[key]["samples"]))
        for key, why in sorted(found.changed.items())
    }


def index_parts(
    results: Path,
    planned: dict[int, str] | None = None,
    where: str = "",
    *,
    redo: bool = False,
    changed: dict[str, tuple[str, set[int]]] | None = None,
) -> tuple[dict[int, str], dict[Path, set[int]], list[str]]:
    """Which run each part holds, every run keyed once by its ``sample`` and checked by its ``run_id``.

    Parameters
    ----------
    results : Path
        A store's ``results/`` directory.
    planned : dict, optional
        sample -> run_id of the store's plan: each part's rows are checked against it
        (:func:`check_plan`, naming the part), the check of a resume and of ``dathc sweep summarize``.
    where : str
        The option and the store, for the messages.
    redo : bool
        A resume: a part the journal records whose file is missing or changed (:func:`changed_parts`)
        is left out, its runs to be run again; otherwise (a reader) such a part is refused.
    changed : dict, optional
        :func:`changed_parts` of the store, where the caller has it already (each part hashed once).

    Returns
    -------
    held : dict
        sample -> run_id of every run the store holds, each once.
    repeated : dict
        part -> samples of its rows that an earlier part (in name order) already holds with the same
        run_id: a copied part; these rows are left out of every count.
    notes : list of str
        One warning line per part with repeated rows, naming it and what to do.

    Raises
    ------
    OutputError
        A part that does not read, a part holding a run ``planned`` does not plan, a sample held
        by two parts with different run_ids (one line naming the part), or (not ``redo``) a part
        changed since dathc wrote it (:func:`dathc.io.journal.changed_error`; a recorded part that is
        missing is not refused: its runs are not held, the store is unfinished).
    """
    changed = changed_parts(results.parent) if changed is None else changed
    present = [name for name in changed if (results / name).is_file()]  # a part moved away: runs not held
    if present and not redo:
        shown = where or os.fspath(results.parent)
        what = changed[present[0]][0]
        raise OutputError(journal.changed_error(shown, what, f"dathc sweep SWEEP.toml --out {shown}"))
    held: dict[int, str] = {}
    home: dict[int, Path] = {}
    repeated: dict[Path, set[int]] = {}
    notes: list[str] = []
    for part in part_files(results):
        if part.name in changed:
            continue
        table = read_columns(part, ["sample", "run_id"])
        rows = list(zip(table.column("sample").to_pylist(), table.column("run_id").to_pylist(), strict=True))
        if planned is not None:
            check_plan(dict(rows), planned, f"{where}: {RESULTS}/{part.name}" if where else str(part))
        again: set[int] = set()
        of: set[str] = set()
        for sample, rid in rows:
            if sample not in held:
                held[sample], home[sample] = rid, part
            elif held[sample] == rid:
                again.add(sample)
                of.add(home[sample].name)
            else:
                raise OutputError(
                    f"{part}: holds run {sample} with run_id {rid}, but {home[sample].name} holds it with run_id "
                    f"{held[sample]}; one of the two parts is not of this store: move it away"
                )
        if again:
            repeated[part] = again
            whole = "a copy of" if len(again) == table.num_rows else f"{len(again)} runs repeating"
            notes.append(
                f"{part}: {whole} runs already in {journal.describe(sorted(of))} ({len(again)} runs); "
                "each run is counted once: move the copy out of the store"
            )
    return held, repeated, notes


def check_plan(held: dict[int, str], planned: dict[int, str], where: str) -> None:
    """Refuse a store that holds a run its sweep does not plan (one check, for resume and for summarize).

    Parameters
    ----------
    held : dict
        sample -> run_id of the runs the store holds (:func:`index_parts`).
    planned : dict
        sample -> run_id of the sweep's plan.
    where : str
        The option and the store, for the message.

    Raises
    ------
    OutputError
        A run of another sample number or other parameters (a part of another sweep).
    """
    for sample, rid in held.items():
        want = planned.get(sample)
        if want is None:
            raise OutputError(
                f"{where}: holds run {sample}, which this sweep does not plan (it plans samples 0 to "
                f"{len(planned) - 1}); a part of another sweep? move it out of the store, or give a new "
                "directory name"
            )
        if want != rid:
            raise OutputError(
                f"{where}: holds run {sample} with other parameters (run_id {rid}) than this sweep plans; "
                "a part of another sweep? move it out of the store, or give a new directory name"
            )
