"""The one journal of a study and a sweep store (dathc.io.journal): a torn last line, a record whose file is
missing or changed, a record repeated, a failed or replaced unit, and records that are not the layout's."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from dathc.io import journal
from dathc.io.journal import JOURNAL, append, changed_error, check, file_digest, read, redo_line

KEY = re.compile(r"^u\d+$")


def _unit(d: Path, key: str, text: str = "some data\n") -> dict[str, object]:
    """Write a unit's file and its record, as a batch does (the file first)."""
    (d / f"{key}.txt").write_text(text)
    entry = {"key": key, "status": "ok", "file": f"{key}.txt", **file_digest(d / f"{key}.txt")}
    append(d, [entry])
    return entry


def test_a_finished_unit_is_its_record_and_its_file(tmp_path: Path) -> None:
    e1, e2 = _unit(tmp_path, "u1"), _unit(tmp_path, "u2", "other\n")
    found = check(tmp_path, KEY)
    assert found.finished == {"u1": e1, "u2": e2} and found.changed == {} and found.failed == {}
    assert e1["size"] == len("some data\n") and len(str(e1["sha256"])) == 64
    assert (tmp_path / JOURNAL).read_text().count("\n") == 2
    assert sorted(check(tmp_path, KEY, keys=["u2", "u9"]).finished) == ["u2"]


def test_a_torn_last_line_is_skipped_and_the_next_record_starts_a_line(tmp_path: Path) -> None:
    _unit(tmp_path, "u1")
    whole = (tmp_path / JOURNAL).read_text()
    (tmp_path / JOURNAL).write_text(whole + '{"key":"u2","status":"ok","fi')  # a kill mid-line
    (tmp_path / "u2.txt").write_text("x\n")  # its file in place: killed between the two
    records = read(tmp_path, KEY)
    assert list(records.entries) == ["u1"] and records.torn == 1
    assert sorted(check(tmp_path, KEY).finished) == ["u1"]  # u2 is not recorded: run again
    _unit(tmp_path, "u2", "x\n")
    lines = (tmp_path / JOURNAL).read_text().splitlines()
    assert len(lines) == 3 and lines[1].endswith('"fi') and json.loads(lines[2])["key"] == "u2"
    assert sorted(check(tmp_path, KEY).finished) == ["u1", "u2"]


@pytest.mark.parametrize(
    ("damage", "why"),
    [
        (lambda p: p.unlink(), "u1.txt: missing"),
        (lambda p: p.write_text("some data, longer\n"), "u1.txt: 18 bytes where dathc wrote 10"),
        (lambda p: p.write_text("some dat4\n"), "u1.txt: its content differs from what dathc wrote"),
    ],
)
def test_a_record_whose_file_is_missing_or_changed(tmp_path: Path, damage: object, why: str) -> None:
    _unit(tmp_path, "u1")
    _unit(tmp_path, "u2")
    damage(tmp_path / "u1.txt")  # type: ignore[operator]
    found = check(tmp_path, KEY)
    assert sorted(found.finished) == ["u2"] and found.changed == {"u1": why}


def test_a_link_counts_as_missing(tmp_path: Path) -> None:
    _unit(tmp_path, "u1")
    (tmp_path / "u1.txt").rename(tmp_path / "elsewhere.txt")
    (tmp_path / "u1.txt").symlink_to(tmp_path / "elsewhere.txt")  # the same bytes, through a link
    assert check(tmp_path, KEY).changed == {"u1": "u1.txt: missing"}


def test_a_repeated_record_counts_once_by_its_last(tmp_path: Path) -> None:
    append(tmp_path, [{"key": "u1", "status": "failed", "error": "boom"}])
    assert list(check(tmp_path, KEY).failed) == ["u1"]
    entry = _unit(tmp_path, "u1")  # run again: finished
    append(tmp_path, [entry])  # and recorded twice (the same record)
    records = read(tmp_path, KEY)
    assert records.repeated == {"u1"} and list(records.entries) == ["u1"]
    found = check(tmp_path, KEY)
    assert found.finished == {"u1": entry} and found.failed == {}
    append(tmp_path, [{"key": "u1", "status": journal.REPLACED}])
    found = check(tmp_path, KEY)  # replaced: neither finished, nor changed, nor failed
    assert (found.finished, found.changed, found.failed) == ({}, {}, {})


def test_records_that_are_not_the_layouts_are_not_finished(tmp_path: Path) -> None:
    ok = _unit(tmp_path, "u1")
    (tmp_path / "outside.txt").write_text("x")
    append(
        tmp_path,
        [
            {**ok, "key": "u2", "file": "../outside.txt"},  # a file outside the directory
            {**ok, "key": "u3", "file": str(tmp_path / "u1.txt")},  # an absolute name
            {**ok, "key": "other"},  # not a unit's key
            {**ok, "key": "u4", "status": "done"},  # no such status
            [1, 2],  # type: ignore[list-item]  # not a record
        ],
    )
    found = check(tmp_path, KEY)
    assert list(found.finished) == ["u1"] and found.changed == {} and read(tmp_path, KEY).torn == 2
    assert check(tmp_path, KEY, accept=lambda key, e: e["file"] != "u1.txt").finished == {}


def test_a_record_without_a_digest_is_checked_by_reading_back(tmp_path: Path) -> None:
    (tmp_path / "u1.txt").write_text("old\n")
    append(tmp_path, [{"key": "u1", "status": "ok", "file": "u1.txt"}])  # an older dathc's record
    assert list(check(tmp_path, KEY).finished) == ["u1"]  # nothing to check it by: as it is
    found = check(tmp_path, KEY, legacy=lambda p: None if p.read_text() == "new\n" else "not a time series")
    assert found.changed == {"u1": "u1.txt: not a time series"}


def test_no_journal_records_nothing(tmp_path: Path) -> None:
    found = check(tmp_path / "absent", KEY)
    assert (found.finished, found.changed, found.records.torn) == ({}, {}, 0)
    append(tmp_path, [])
    assert not (tmp_path / JOURNAL).exists()


def test_the_messages_are_one_set() -> None:
    line = redo_line("part", ["results/a: missing", "results/b: missing", "c: x", "d: y"])
    assert line == (
        "4 finished part(s) whose file is missing or changed since dathc wrote it, run again and rewritten: "
        "results/a: missing; results/b: missing; c: x; and 1 more"
    )
    text = changed_error("S: run 3-F1", "3-F1.csv: missing", "dathc reproduce --out S")
    assert text.startswith("S: run 3-F1: 3-F1.csv: missing (changed since dathc wrote it); run the same ")
    assert text.endswith("`dathc reproduce --out S` again to redo it")
