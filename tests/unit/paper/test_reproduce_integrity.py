"""A rerun of ``dathc reproduce`` checks the files it keeps: a run file overwritten, truncated or removed
since dathc wrote it is run again (its file rewritten), said in one line, never kept and counted."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path

import pytest

from dathc.cli.main import main
from dathc.io.journal import file_digest
from dathc.io.outputs import JOURNAL
from dathc.io.rundir import read_frame
from dathc.io.studydir import check_finished, finished, read_journal

SMALL = ["--cases", "1,8", "--loads", "F1", "--t-end", "3"]


def _reproduce(out: Path, *extra: str) -> tuple[int, str, str]:
    o, e = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
        status = main(["reproduce", "--out", str(out), *SMALL, "--no-report", "--jobs", "1", *extra])
    return status, o.getvalue(), e.getvalue()


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("repro") / "study"
    status, _, err = _reproduce(out, "--quiet")
    assert status == 0, err
    return out


@pytest.fixture()
def study(made: Path, tmp_path: Path) -> Path:
    shutil.copytree(made, tmp_path / "study")
    return tmp_path / "study"


def test_the_journal_records_each_file_as_written(made: Path) -> None:
    journal = read_journal(made)
    assert sorted(journal) == ["1-F1", "8-F1"]
    for key, entry in journal.items():
        assert {"size": entry["size"], "sha256": entry["sha256"]} == file_digest(made / f"{key}.csv")
    assert check_finished(made) == (finished(made), {})


@pytest.mark.parametrize(
    ("damage", "why"),
    [
        (lambda p: p.write_bytes(b"\x00garbage\xff" * 40), "bytes where dathc wrote"),  # overwritten with garbage
        (lambda p: p.write_bytes(p.read_bytes()[:-1] + b"7"), "its content differs"),  # same size, one digit
        (lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]), "bytes where dathc wrote"),  # cut
        (lambda p: p.unlink(), "missing"),
    ],
)
def test_a_broken_run_file_is_run_again_and_said(study: Path, made: Path, damage: object, why: str) -> None:
    victim = study / "8-F1.csv"
    damage(victim)  # type: ignore[operator]
    kept, broken = check_finished(study)
    assert sorted(kept) == ["1-F1"] and list(broken) == ["8-F1"] and why in broken["8-F1"]
    status, said, err = _reproduce(study)
    assert status == 0, err
    warnings = [ln for ln in said.splitlines() if ln.startswith("warning:")]
    assert len(warnings) == 1 and "1 finished run(s) whose file is missing or changed" in warnings[0]
    assert "8-F1.csv: " in warnings[0] and why in warnings[0] and "run again and rewritten" in warnings[0]
    assert "resuming the study" in said and "1 to run" in said and "2 runs in" in said
    assert victim.read_bytes() == (made / "8-F1.csv").read_bytes()  # the run again, identical
    assert len(read_frame(victim)) > 2 and check_finished(study) == (finished(made), {})
    assert json.loads((study / "summary.json").read_text()) == json.loads((made / "summary.json").read_text())
    status, said, _ = _reproduce(study)  # now whole: nothing to say, nothing to run
    assert status == 0 and "warning:" not in said and "nothing to run" in said


def test_a_broken_run_outside_the_command_is_named_and_left(study: Path) -> None:
    (study / "1-F1.csv").write_text("t,x\n1,2\n")
    o = io.StringIO()
    with contextlib.redirect_stdout(o):
        argv = ["reproduce", "--out", str(study), "--cases", "8", "--loads", "F1", "--t-end", "3", "--no-report"]
        assert main(argv) == 0
    lines = [ln for ln in o.getvalue().splitlines() if ln.startswith("warning:")]
    assert lines == ["warning: 1 such run(s) outside --cases/--loads, left as they are: 1-F1"]
    assert (study / "1-F1.csv").read_text() == "t,x\n1,2\n"


def test_an_older_journal_entry_is_checked_by_reading_the_file(study: Path) -> None:
    """An entry of a dathc that recorded no size or hash: the file is read back instead."""
    lines = []
    for line in (study / JOURNAL).read_text().splitlines():
        entry = json.loads(line)
        entry.pop("size"), entry.pop("sha256")
        lines.append(json.dumps(entry))
    (study / JOURNAL).write_text("\n".join(lines) + "\n")
    assert sorted(finished(study)) == ["1-F1", "8-F1"]
    (study / "8-F1.csv").write_text("garbage\n")
    kept, broken = check_finished(study)
    assert sorted(kept) == ["1-F1"] and "8-F1.csv: missing column 't'" in broken["8-F1"]
    status, said, err = _reproduce(study)
    assert status == 0 and "8-F1.csv: missing column" in said and "2 runs in" in said, err
    assert "size" in read_journal(study)["8-F1"]  # the run again is journalled with its digest


def test_reading_one_run_of_a_broken_study_says_so(study: Path) -> None:
    (study / "8-F1.csv").write_bytes(b"\x00garbage")
    e = io.StringIO()
    with contextlib.redirect_stderr(e):
        assert main(["explain", str(study / "8-F1")]) == 2
    err = e.getvalue()
    assert err.count("\n") == 1 and "run 8-F1: 8-F1.csv" in err and "changed since dathc wrote it" in err


def test_a_run_file_whose_record_a_kill_cut_off_is_run_again_and_replaced(study: Path, made: Path) -> None:
    """Killed between a run's file and its journal line (torn): the journal's rule for a file without a
    record; a study's file does not hold its summary, so the run is run again, its file replaced."""
    lines = (study / JOURNAL).read_text().splitlines()
    (study / JOURNAL).write_text(lines[0] + "\n" + lines[1][:40])  # 8-F1's line torn
    assert sorted(finished(study)) == ["1-F1"]
    status, said, err = _reproduce(study)
    assert status == 0 and "1 to run" in said and "warning:" not in said, err
    assert (study / "8-F1.csv").read_bytes() == (made / "8-F1.csv").read_bytes()
    assert check_finished(study) == (finished(made), {})
    assert (study / JOURNAL).read_text().splitlines()[1] == lines[1][:40]  # the torn line left, the new one apart
