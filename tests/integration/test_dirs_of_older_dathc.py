"""Directories written before the one journal (dathc at 5bab78c, tests/data/dirs_5bab78c) read and resume:
a study's run opened by ``dathc explain`` and ``dathc plot``, the study resumed; a sweep store of format 2
(no journal) summarized, read and resumed, its old parts read as they are, its new ones recorded."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pandas as pd
import pytest

from clitools import run_cli
from dathc.io.journal import JOURNAL
from dathc.io.studydir import finished
from dathc.sweep import load

OLD = Path(__file__).parents[1] / "data" / "dirs_5bab78c"
STUDY = ["--cases", "1", "--loads", "F1", "--t-end", "2", "--no-report", "--jobs", "1"]


@pytest.fixture()
def old(tmp_path: Path) -> Path:
    shutil.copytree(OLD, tmp_path / "old")
    return tmp_path / "old"


def test_a_study_of_5bab78c_is_read_and_resumed(old: Path) -> None:
    study = old / "study"
    first = (study / JOURNAL).read_text()
    r = run_cli("explain", study / "1-F1")
    assert r.returncode == 0 and "Case 1 under load F1" in r.stdout, r.stderr
    r = run_cli("plot", study / "1-F1", "--out", old / "f.svg")
    assert r.returncode == 0 and (old / "f.svg").read_text().lstrip().startswith("<?xml"), r.stderr
    r = run_cli("reproduce", "--out", study, *STUDY)
    assert r.returncode == 0 and "nothing to run" in r.stdout, r.stderr
    r = run_cli("reproduce", "--out", study, *STUDY[:1], "1,8", *STUDY[2:])  # one run more
    assert r.returncode == 0 and "1 runs had finished, 1 to run" in r.stdout, r.stderr
    assert sorted(finished(study)) == ["1-F1", "8-F1"]
    assert (study / JOURNAL).read_text().startswith(first)  # the old records kept as they are
    assert (study / "1-F1.csv").read_bytes() == (OLD / "study" / "1-F1.csv").read_bytes()
    rows = json.loads((study / "summary.json").read_text())
    assert [(row["case"], row["load"]) for row in rows] == [(1, "F1"), (8, "F1")]


def test_a_store_of_5bab78c_is_read_and_resumed(old: Path) -> None:
    store, sweep = old / "store", old / "sweep.toml"
    before = load(store).drop(columns=["wall_time"])
    assert sorted(before["sample"]) == [0, 1] and not (store / JOURNAL).exists()
    r = run_cli("sweep", "summarize", store)
    assert r.returncode == 0 and "warning" not in r.stdout + r.stderr, r.stderr
    r = run_cli("sweep", sweep, "--out", store, "--jobs", "1")
    assert r.returncode == 0 and "warning" not in r.stdout, r.stderr
    assert not (store / JOURNAL).exists()  # nothing run, nothing recorded
    parts = sorted((store / "results").glob("part-*.parquet"))
    parts[1].unlink()  # as if killed before its batch finished
    r = run_cli("sweep", sweep, "--out", store, "--jobs", "1")
    assert r.returncode == 0 and "1 of 2 runs had finished, 1 to run" in r.stdout, r.stderr
    records = [json.loads(line) for line in (store / JOURNAL).read_text().splitlines()]
    assert [(x["status"], x["samples"]) for x in records] == [("ok", [1])]  # the new part alone recorded
    assert parts[0].read_bytes() == (OLD / "store" / "results" / parts[0].name).read_bytes()
    after = load(store).drop(columns=["wall_time"])
    # the kept run reads as it was; the one run again is the same planned run (its values come from this
    # dathc's model, which may differ from 5bab78c's: the new columns and the valve as built)
    pd.testing.assert_frame_equal(after.iloc[:1][before.columns], before.iloc[:1], check_dtype=False)
    assert list(after["run_id"]) == list(before["run_id"]) and list(after["status"]) == ["ok", "ok"]
