"""The sweep store: a directory of dathc's holding the resolved sweep and its results.

``STORE/results/`` is a Parquet dataset (``pandas.read_parquet(STORE / "results")``): one part file
per finished batch, each written whole through a temporary name and renamed into place, then
recorded in the store's journal (the one journal of :mod:`dathc.io.journal`, a study's too: the
part's size, SHA-256 and samples), so a store killed at any moment (SIGKILL included) holds only
whole parts, and every finished run exactly once. The journal's rules decide a resume: a recorded
part whose file is missing or changed since dathc wrote it has its runs run again (every reader
refuses it until then), and a changed one is then moved, as it is, to ``STORE/changed/`` (out of the
dataset; dathc never deletes a file it did not write, and an edited part is no longer what it wrote);
a part no record names (a store of a dathc that kept no journal, or a kill between the part and its
record) is read as it is, its rows being whole.
Every reader keys a row by its ``sample`` and checks its ``run_id`` (:func:`index_parts`): a part
copied under another name is read once, with a warning; parts that disagree on a run are refused;
a resume and ``dathc sweep summarize`` check the runs against the sweep's plan with one function
(:func:`check_plan`).
``STORE/timeseries/<sample>.parquet`` holds the time series of a kept run (the sweep's ``keep``),
each written whole through a temporary name before the part that holds its row, so a store killed
at any moment holds each kept run's file once and complete (a file whose row was lost is written
again, identical, when the run is). ``STORE/sweep.toml`` is the resolved sweep; ``STORE/.dathc.json`` the marker of
:mod:`dathc.io.outputs` (kind ``"sweep"``, with the resolved sweep), locked while a command writes.

The rules are those of every dathc output: a new path is created, an empty directory written into;
an existing store is resumed only by the same sweep; anything else (a file, a directory holding
anything dathc did not write, one holding the sweep's input files, a store being written by another
process) is refused in one line, :class:`dathc.errors.OutputError`. Only dathc's own temporary
files are ever removed.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dathc.errors import OutputError
from dathc.io import journal
from dathc.io.outputs import JOURNAL, MARKER, atomic_write, read_marker, resolve, try_lock
from dathc.safefile import make_parents, remove_empty, write_new
from dathc.sweep.parts import OLD_COLUMNS as OLD_COLUMNS  # the parts' names, read through the store as before
from dathc.sweep.parts import PART, RESULTS, changed_parts, current_columns, index_parts, part_files, read_columns
from dathc.sweep.parts import check_plan as check_plan

KIND = "sweep"
TIMESERIES = "timeseries"
CHANGED = "changed"
"""Where a part changed since dathc wrote it is kept once its runs are back in the store."""
_CHANGED = re.compile(r"^part-\d{8}-[0-9a-f]{8}(?:-[0-9a-f]{4})?\.parquet$")
SWEEP_FILE = "sweep.toml"
_TEMP = re.compile(r"^\..+\.tmp-[0-9a-f]{8}$")
_DEFAULTS = {"keep": "none"}
"""Settings a resolved sweep leaves out at their default (a store written before they existed)."""
_SERIES = re.compile(r"^\d{1,12}\.parquet$")
STORE_FORMAT = 2
"""The layout of a store's rows, in its marker as ``format``: 2, the run summary's stage-k columns
(:data:`dathc.sweep.worker.SUMMARY_COLUMNS`); 1 (a marker without ``format``), before them. Every
reader reads both (:data:`OLD_COLUMNS`), part by part, so a store of format 1 resumed by this
dathc (its new parts of format 2) reads as one table."""


def _own(name: str) -> bool:
    return name in (MARKER, SWEEP_FILE, JOURNAL) or bool(_TEMP.match(name))


def _marker(path: Path) -> dict[str, Any] | None:
    """The marker of a directory (any kind), None where there is none or it does not parse."""
    try:
        data = json.loads((path / MARKER).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def foreign_entries(path: Path) -> list[str]:
    """Entries of a store that dathc did not write (links always count as foreign)."""
    out = []
    for p in sorted(path.iterdir()):
        if p.is_symlink():
            out.append(p.name)
        elif p.name == RESULTS and p.is_dir():
            out += [f"{RESULTS}/{q.name}" for q in sorted(p.iterdir()) if q.is_symlink() or not _own_part(q)]
        elif p.name == CHANGED and p.is_dir():
            out += [f"{CHANGED}/{q.name}" for q in sorted(p.iterdir()) if q.is_symlink() or not _own_changed(q)]
        elif p.name == TIMESERIES and p.is_dir():
            out += [f"{TIMESERIES}/{q.name}" for q in sorted(p.iterdir()) if q.is_symlink() or not _own_series(q)]
        elif not (p.is_file() and _own(p.name)):
            out.append(p.name)
    return out


def _own_part(q: Path) -> bool:
    return q.is_file() and bool(PART.match(q.name) or _TEMP.match(q.name))


def _own_changed(q: Path) -> bool:
    return q.is_file() and bool(_CHANGED.match(q.name))


def _own_series(q: Path) -> bool:
    return q.is_file() and bool(_SERIES.match(q.name) or _TEMP.match(q.name))


@dataclass
class Store:
    """An open store (made by :func:`open_store`); ``resumed`` when it held a previous attempt.

    Close it (or use it as a context manager) to release the lock.
    """

    path: Path
    resumed: bool
    columns: tuple[str, ...] = ()
    created: list[Path] = field(default_factory=list)
    lock_fd: int | None = None
    notes: list[str] = field(default_factory=list)
    """Warnings about what the store holds (a run repeated by a copied part), one line each."""
    held: set[int] = field(default_factory=set)
    """The samples the store holds (:meth:`finished`, then each part written)."""
    replacing: dict[Path, set[int]] = field(default_factory=dict)
    """Recorded parts whose file changed since dathc wrote it -> their recorded samples: removed once
    every one of those runs is held again (:meth:`finished`, :meth:`write`)."""

    @property
    def results(self) -> Path:
        """The Parquet dataset's directory."""
        return self.path / RESULTS

    def finished(self, planned: dict[int, str] | None = None, where: str = "") -> dict[int, str]:
        """Every run the store holds, each once: sample -> run_id; each part checked against
        ``planned`` (sample -> run_id) when given.

        A run found in two parts (a copied part) is counted once and said in :attr:`notes`; a sample
        held with two run_ids, or a run ``planned`` does not plan, is refused (:func:`index_parts`).
        """
        changed = changed_parts(self.path)
        held, _, notes = index_parts(self.results, planned, where, redo=True, changed=changed)
        self.notes += [n for n in notes if n not in self.notes]
        if changed:
            line = journal.redo_line("part", [why for why, _ in changed.values()])
            self.notes += [line] if line not in self.notes else []
        self.held = set(held)
        self.replacing = {self.results / name: samples for name, (_, samples) in changed.items()}
        self._replace()
        return held

    def _replace(self) -> None:
        """Move each changed part all of whose recorded runs the store holds again to :data:`CHANGED`,
        as it is (only then: a run stopped before leaves it, still refused by readers, for the next
        attempt). A part that is missing has nothing to move."""
        for part, samples in list(self.replacing.items()):
            if samples <= self.held:
                if part.is_file() and not part.is_symlink():
                    keep = self.path / CHANGED
                    keep.mkdir(exist_ok=True)
                    target = keep / part.name
                    while target.exists():  # a part changed twice: never over the first
                        target = keep / f"{part.stem}-{secrets.token_hex(2)}.parquet"
                    # first: a kill before the record below leaves it "missing", redone next time
                    os.rename(part, target)
                journal.append(self.path, [{"key": part.stem, "status": journal.REPLACED}])
                del self.replacing[part]

    def write(self, rows: Sequence[dict[str, Any]], schema: Any) -> Path | None:
        """Write rows as one new part (whole or not at all); returns its path (None for no rows)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        if not rows:
            return None
        table = pa.Table.from_pylist(list(rows), schema=schema)
        part = self.results / f"part-{int(rows[0]['sample']):08d}-{secrets.token_hex(4)}.parquet"
        atomic_write(part, lambda tmp: pq.write_table(table, tmp))
        samples = [int(r["sample"]) for r in rows]
        record = {"key": part.stem, "status": "ok", "file": f"{RESULTS}/{part.name}", **journal.file_digest(part)}
        journal.append(self.path, [{**record, "samples": samples}])
        self.held.update(samples)
        self._replace()
        return part

    @property
    def timeseries(self) -> Path:
        """The directory of the kept runs' time series."""
        return self.path / TIMESERIES

    def write_timeseries(self, sample: int, data: bytes) -> Path:
        """Write a kept run's time series (Parquet bytes) as ``timeseries/<sample>.parquet``, whole.

        Called before the part holding the run's row, so a row's file is always there; a file left by
        a killed attempt (its row lost) is replaced by the same run's identical file.
        """
        path = self.timeseries / f"{int(sample)}.parquet"
        atomic_write(path, lambda tmp: tmp.write_bytes(data))
        return path

    def discard_if_empty(self) -> None:
        """Remove a store this command created where no run finished (a failed start leaves nothing)."""
        if self.resumed or any(self.results.glob("part-*.parquet")):
            return
        if self.timeseries.is_dir() and not self.timeseries.is_symlink():
            for p in self.timeseries.iterdir():
                if _own_series(p) and not p.is_symlink():
                    p.unlink()
            with contextlib.suppress(OSError):
                self.timeseries.rmdir()
        for name in (JOURNAL, SWEEP_FILE, MARKER):
            p = self.path / name
            if p.is_file() and not p.is_symlink():
                p.unlink()
        with contextlib.suppress(OSError):
            self.results.rmdir()
        remove_empty(self.created)

    def close(self) -> None:
        """Release the store's lock."""
        if self.lock_fd is not None:
            os.close(self.lock_fd)
            self.lock_fd = None

    def __enter__(self) -> Store:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _check(target: Path, shown: str, option: str, settings: dict[str, Any], inputs: Iterable[Path | None]) -> bool:
    """Refuse what may not be written; True when ``target`` is a store of this sweep (to resume)."""
    where = f"{option} {shown}"
    for f in inputs:
        if f is not None:
            real = Path(os.path.realpath(f))
            if real == target or target in real.parents:
                raise OutputError(f"{where}: holds the input file {f}; write the store to another directory")
    if not target.exists():
        return False
    if not target.is_dir():
        raise OutputError(f"{where}: is an existing file; give a new directory name")
    if not any(target.iterdir()):
        return False
    marker = _marker(target)
    if marker is None or marker.get("kind") != KIND:
        other = read_marker(target)
        if other is not None:
            raise OutputError(f"{where}: holds a dathc {other['kind']}, not a sweep store; give a new directory name")
        names = sorted(p.name for p in target.iterdir())
        raise OutputError(
            f"{where}: exists and is not a dathc sweep store (it holds {journal.describe(names)}); "
            "dathc never writes over files it did not write: give a new directory name"
        )
    refuse_foreign(target, where)
    _same_sweep(marker.get("settings"), settings, where)
    return True


def refuse_foreign(target: Path, where: str) -> None:
    """Refuse a store holding files dathc did not write (:func:`foreign_entries`): resume and summarize.

    Raises
    ------
    OutputError
        One line naming up to three of them.
    """
    foreign = foreign_entries(target)
    if foreign:
        raise OutputError(journal.foreign_error(where, "a sweep store", foreign))


def _same_sweep(before: Any, now: dict[str, Any], where: str) -> None:
    if not isinstance(before, dict):
        raise OutputError(f"{where}: holds a sweep store whose sweep is unknown; give a new directory name")
    keys = list(now) + [k for k in before if k not in now]  # a key only one side has differs too
    before = {k: before.get(k, _DEFAULTS.get(k)) for k in keys}
    now = {k: now.get(k, _DEFAULTS.get(k)) for k in keys}
    for k in keys:
        if before.get(k) != now[k]:
            if k == "factors" and isinstance(before.get(k), dict):
                keys = sorted(set(before[k]) | set(now[k]))
                diff = next(f for f in keys if before[k].get(f) != now[k].get(f))
                what = f"other factors (factors.{json.dumps(diff)} differs)"
            else:
                what = f"{k} = {json.dumps(before.get(k))}, this sweep has {k} = {json.dumps(now[k])}"
            raise OutputError(
                f"{where}: holds a different sweep ({what}); a store holds one sweep: give a new directory name"
            )


def open_store(
    out: str | os.PathLike[str],
    settings: dict[str, Any],
    sweep_text: str,
    *,
    inputs: Iterable[Path | None] = (),
    option: str = "--out",
) -> Store:
    """Open a store for writing: create it, or resume a store of the same sweep.

    Parameters
    ----------
    out : path
        The store's directory.
    settings : dict
        The resolved sweep (:meth:`dathc.sweep.spec.Sweep.resolved`), kept in the marker.
    sweep_text : str
        The resolved sweep file, written as ``STORE/sweep.toml``.
    inputs : paths
        The sweep file and its base; a store holding one is refused.
    option : str
        The option's name, for messages.

    Raises
    ------
    OutputError
        One line naming the option and what to change.
    """
    from dathc._version import __version__

    shown = os.fspath(out)
    target = resolve(out, option)
    resumed = _check(target, shown, option, settings, list(inputs))
    created = [] if resumed else make_parents(target.parent, option)
    store = Store(target, resumed, created=created)
    try:
        if not target.exists():
            target.mkdir()
            created.append(target)
        if not resumed:
            body = {
                "kind": KIND,
                "version": __version__,
                "format": STORE_FORMAT,
                "id": secrets.token_hex(8),
                "settings": settings,
            }
            try:
                write_new(target / MARKER, json.dumps(body, indent=2) + "\n")
            except FileExistsError:
                raise OutputError(f"{option} {shown}: another dathc process is creating it; try again") from None
        store.lock_fd = try_lock(target / MARKER)
        if store.lock_fd is None:
            raise OutputError(f"{option} {shown}: another dathc process is writing it now; wait for it to finish")
        _clean_temps(target)
        store.results.mkdir(exist_ok=True)
        if not (target / SWEEP_FILE).is_file():
            atomic_write(target / SWEEP_FILE, lambda tmp: tmp.write_text(sweep_text, encoding="utf-8"))
    except OSError as exc:
        store.close()
        remove_empty(created)
        raise OutputError(f"{option} {shown}: cannot write there ({exc.strerror})") from None
    except BaseException:
        store.close()
        raise
    return store


def _clean_temps(target: Path) -> None:
    """Temporary files of a writer that was killed (the lock is held: none is being written now)."""
    for d in (target, target / RESULTS, target / TIMESERIES):
        if d.is_dir() and not d.is_symlink():
            for p in d.iterdir():
                if _TEMP.match(p.name) and p.is_file() and not p.is_symlink():
                    p.unlink()


def settings(store: str | os.PathLike[str]) -> dict[str, Any]:
    """The resolved sweep a store holds (its marker's settings; ``{}`` where unknown)."""
    path = Path(store)
    marker = _marker(path) if path.is_dir() else None
    found = marker.get("settings") if marker is not None and marker.get("kind") == KIND else None
    return found if isinstance(found, dict) else {}


def read_results(
    store: str | os.PathLike[str], notes: list[str] | None = None, planned: dict[int, str] | None = None
) -> Any:
    """The results of a store as a DataFrame, each run once, ordered by ``sample``.

    Parameters
    ----------
    store : path
        The store.
    notes : list, optional
        Receives a warning line per part whose rows another part already holds (left out).
    planned : dict, optional
        sample -> run_id of the store's plan: every row is checked against it (:func:`check_plan`).

    Raises
    ------
    OutputError
        When ``store`` is not a sweep store, a part does not read, or the parts disagree (or
        disagree with ``planned``).
    """
    import pandas as pd
    import pyarrow as pa
    import pyarrow.compute as pc

    path = Path(store)
    marker = _marker(path) if path.is_dir() else None
    if marker is None or marker.get("kind") != KIND:
        raise OutputError(f"{store}: not a dathc sweep store (write one with `dathc sweep SWEEP.toml --out {store}`)")
    held, repeated, found = index_parts(path / RESULTS, planned, os.fspath(store))
    if notes is not None:
        notes += found
    tables: list[Any] = []
    for part in part_files(path / RESULTS):
        table = current_columns(read_columns(part, None))
        if part in repeated:
            drop = pa.array(sorted(repeated[part]), type=table.schema.field("sample").type)
            table = table.filter(pc.invert(pc.is_in(table.column("sample"), value_set=drop)))
        if tables and not table.schema.equals(tables[0].schema, check_metadata=False):
            raise OutputError(
                f"{part}: has other columns than {part_files(path / RESULTS)[0].name}; "
                "a part of another sweep? move it out of the store"
            )
        tables.append(table)
    if not tables:
        return pd.DataFrame()
    frame = pa.concat_tables(tables).to_pandas()
    return frame.sort_values("sample", kind="stable").reset_index(drop=True)


def read_checked(store: str | os.PathLike[str]) -> tuple[Any, int, list[str]]:
    """A store's results checked as a resume checks them: no file dathc did not write
    (:func:`refuse_foreign`), every run of the store's own plan (:func:`check_plan`), each run once.

    Returns
    -------
    (DataFrame, int, list of str)
        The results (:func:`read_results`), the runs the store's sweep plans, warning lines.

    Raises
    ------
    OutputError
        Not a sweep store, a foreign file, a run of another sweep or plan, an unreadable part.
    """
    from dathc.sweep.plan import planned_ids

    path = Path(store)
    shown = os.fspath(store)
    marker = _marker(path) if path.is_dir() else None
    if marker is None or marker.get("kind") != KIND:
        raise OutputError(f"{shown}: not a dathc sweep store (write one with `dathc sweep SWEEP.toml --out {shown}`)")
    refuse_foreign(path, shown)
    found = marker.get("settings")
    try:
        planned = planned_ids(found if isinstance(found, dict) else {})
    except ValueError as exc:
        raise OutputError(f"{shown}: the store's marker {MARKER} does not describe a sweep ({exc})") from None
    notes: list[str] = []
    frame = read_results(path, notes, planned)
    return frame, len(planned), notes


def load(store: str | os.PathLike[str]) -> Any:
    """The results of a store as a DataFrame, one row per finished run, ordered by ``sample``.

    A run that two parts hold (a part copied under another name) is read once, with a
    :class:`UserWarning` naming the copy (:func:`read_results` hands the lines to a caller instead).

    Raises
    ------
    OutputError
        When ``store`` is not a sweep store, or its parts disagree on a run.
    """
    import warnings

    notes: list[str] = []
    frame = read_results(store, notes)
    for n in notes:
        warnings.warn(n, UserWarning, stacklevel=2)
    return frame
