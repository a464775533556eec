"""A real sweep into a store read back with pandas; rejected rows; the store's rules (refusals, resume)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest

from dathc.cli.main import main
from dathc.sweep import load, run
from dathc.sweep.plan import make_plan
from dathc.sweep.spec import load_sweep
from dathc.sweep.worker import SUMMARY_COLUMNS

SMALL = """method = "lhs"
samples = 8
seed = 5
[factors]
"beam.G" = { low = "40 kN", high = "80 kN" }
"cylinder.d2" = { values = ["180 mm", "200 mm"] }
[scenario]
t_end = "20 s"
"""


@pytest.fixture(scope="module")
def small(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, str]:
    """An 8-run sweep (t_end 20 s) run once through the CLI on two local processes."""
    d = tmp_path_factory.mktemp("small")
    f = d / "sweep.toml"
    f.write_text(SMALL)
    import contextlib
    import io

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["sweep", str(f), "--out", str(d / "store"), "--jobs", "2", "--quiet"]) == 0
    return f, d / "store", out.getvalue()


def test_a_small_sweep_reads_back_with_pandas(small: tuple[Path, Path, str]) -> None:
    f, store, said = small
    frame = pd.read_parquet(store / "results")
    assert len(frame) == 8 and sorted(frame["sample"]) == list(range(8))
    plan = make_plan(load_sweep(f))
    frame = frame.sort_values("sample").reset_index(drop=True)
    assert list(frame["run_id"]) == [r.run_id for r in plan] and frame["run_id"].is_unique
    assert list(frame["beam.G"]) == [r.values[0] for r in plan]  # SI: N
    assert set(frame["cylinder.d2"]) == {0.18, 0.2}  # SI: m
    expected = ["sample", "run_id", "beam.G", "cylinder.d2", "status", "reason"] + [c for c, _, _ in SUMMARY_COLUMNS]
    assert list(frame.columns) == expected
    assert set(frame["status"]) == {"ok"} and frame["reason"].isna().all()
    assert not frame["erected"].any()  # 20 s is too short to reach the upright stop
    assert (frame["peak_p1"] > 1e6).all() and (frame["wall_time"] > 0).all()
    assert frame["lambda"].notna().all() and frame["meets_condition"].notna().all()
    assert "8 of 8 runs in" in said and "8 ok, 0 rejected, 0 failed" in said
    marker = json.loads((store / ".dathc.json").read_text())
    assert marker["kind"] == "sweep" and marker["settings"] == load_sweep(f).resolved()
    assert load_sweep(store / "sweep.toml").resolved() == load_sweep(f).resolved()


def test_the_same_command_again_runs_nothing(small: tuple[Path, Path, str], capsys: pytest.CaptureFixture[str]) -> None:
    f, store, _ = small
    before = sorted(p.name for p in (store / "results").iterdir())
    assert main(["sweep", str(f), "--out", str(store), "--quiet"]) == 0
    assert "nothing to run: all 8 runs had finished" in capsys.readouterr().out
    assert sorted(p.name for p in (store / "results").iterdir()) == before


def test_a_different_sweep_is_refused(small: tuple[Path, Path, str], capsys: pytest.CaptureFixture[str]) -> None:
    f, store, _ = small
    other = f.parent / "other.toml"
    for text, fragment in (
        (SMALL.replace("samples = 8", "samples = 9"), "samples = 8, this sweep has samples = 9"),
        (SMALL.replace('"40 kN"', '"45 kN"'), 'other factors (factors."beam.G" differs)'),
        (SMALL.replace('"20 s"', '"21 s"'), "holds a different sweep"),
    ):
        other.write_text(text)
        assert main(["sweep", str(other), "--out", str(store), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and fragment in err and "give a new directory name" in err, err
    assert len(pd.read_parquet(store / "results")) == 8


def test_places_that_are_not_a_store_are_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(SMALL)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep me")
    (tmp_path / "afile").write_text("x")
    cases = [
        ("mine", "exists and is not a dathc sweep store (it holds 'notes.txt')"),
        ("afile", "is an existing file"),
        (".", "holds the input file"),
    ]
    for out, fragment in cases:
        assert main(["sweep", str(f), "--out", str(tmp_path / out), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert fragment in err and err.count("\n") == 1, err
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep me"
    assert (tmp_path / "afile").read_text() == "x"


def test_impossible_designs_are_rejected_rows(tmp_path: Path) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(
        '[factors]\n"cylinder.d2" = { values = ["180 mm", "230 mm"] }\n'
        '"cylinder.d4" = { values = ["125 mm", "150 mm"] }\n[scenario]\nt_end = "2 s"\n'
    )
    frame = run(f, tmp_path / "store", jobs=1)
    assert len(frame) == 4
    by = {(r["cylinder.d2"], r["cylinder.d4"]): r for _, r in frame.iterrows()}
    assert by[(0.18, 0.125)]["status"] == "ok"
    for key in ((0.23, 0.125), (0.23, 0.15), (0.18, 0.15)):
        row = by[key]
        assert row["status"] == "rejected" and pd.isna(row["peak_p1"])
        assert row["reason"].startswith("cylinder.d"), row["reason"]
    assert "must be smaller than d1" in by[(0.23, 0.125)]["reason"]
    assert "must be smaller than d3" in by[(0.18, 0.15)]["reason"]
    assert load(tmp_path / "store").equals(frame)


def test_a_sample_beyond_the_range_is_rejected_not_dropped(tmp_path: Path) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(
        'method = "random"\nsamples = 6\nseed = 1\n[factors]\n'
        '"fluid.eps" = { distribution = "normal", mean = "0.99", sd = "0.5" }\n[scenario]\nt_end = "1 s"\n'
    )
    frame = run(f, tmp_path / "store", jobs=1)
    assert len(frame) == 6
    rejected = frame[frame["status"] == "rejected"]
    assert len(rejected) >= 1 and rejected["reason"].str.startswith("fluid.eps: ").all()
    assert ((frame["fluid.eps"] > 1) | (frame["fluid.eps"] <= 0)).sum() == len(rejected)
