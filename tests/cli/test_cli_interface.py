"""The commands of issue 4 end to end, through real subprocesses: exit codes, messages, files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from clitools import run_cli

PNG = b"\x89PNG\r\n\x1a\n"


_run = run_cli  # the one CLI runner (tests/clitools.py)


@pytest.mark.parametrize("command", ["check", "simulate", "reproduce", "plot", "explain", "init"])
def test_help(command: str) -> None:
    r = _run(command, "--help")
    assert r.returncode == 0, r.stderr
    assert f"usage: dathc {command}" in r.stdout


def test_round_trip(tmp_path: Path) -> None:
    """init -> simulate -> the saved system.toml re-runs to identical output; plot and explain read the run."""
    assert _run("init", tmp_path / "sys.toml").returncode == 0
    assert "[cylinder]" in (tmp_path / "sys.toml").read_text()
    r = _run("init", tmp_path / "sys.toml")
    assert r.returncode == 2 and "exists" in r.stderr
    r = _run("simulate", tmp_path / "sys.toml", "--out", tmp_path / "a", "--t-end", "52")
    assert r.returncode == 0, r.stderr
    names = {p.name for p in (tmp_path / "a").iterdir()}
    assert names == {"timeseries.csv", "summary.json", "system.toml", ".dathc.json"}  # the marker: a dathc run
    saved = (tmp_path / "a" / "system.toml").read_text()
    assert 'version = "' in saved and "rtol = 1e-08" in saved and 't_end = "52 s"' in saved
    r = _run("simulate", tmp_path / "a" / "system.toml", "--out", tmp_path / "b")
    assert r.returncode == 0, r.stderr
    a, b = ((tmp_path / d / "timeseries.csv").read_text() for d in "ab")
    assert a == b and a.count("\n") > 5000
    assert json.loads((tmp_path / "a" / "summary.json").read_text())["events"]
    r = _run("plot", tmp_path / "a", "--out", tmp_path / "a.png")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "a.png").read_bytes().startswith(PNG)
    r = _run("explain", tmp_path / "a")
    assert r.returncode == 0 and "retract command came" in r.stdout and "50.00 s" in r.stdout


def test_parquet_and_explain_of_a_failing_case(tmp_path: Path) -> None:
    r = _run("simulate", "--case", "3", "--load", "F1", "--out", tmp_path / "r", "--format", "parquet")
    assert r.returncode == 1, r.stderr  # OVERSPEED DESCENT: a finding
    assert (tmp_path / "r" / "timeseries.parquet").stat().st_size > 0
    assert not (tmp_path / "r" / "timeseries.csv").exists()
    r = _run("explain", tmp_path / "r")
    assert "stage 1 moved first" in r.stdout and "OVERSPEED DESCENT" in r.stdout
    assert "against the retract command" in r.stdout


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("[cylinder]\nd9 = '1 mm'\n", "cylinder.d9: unknown key; did you mean 'cylinder.d4'?"),
        ("[cylinder]\nd4 = '21 MPa'\n", 'cylinder.d4: expected a length, got "21 MPa"'),
        ("[cylinder]\nd3 = '140 mm'\nd4 = '150 mm'\n", "cylinder.d4: 150 mm must be smaller than d3 = 140 mm"),
        ("[supply]\np_k3 = nan\n", "supply.p_k3: nan is not finite"),
        ("[cylinder]\nd1 = = 3\n", "line 2, column"),
        (None, "no such system file"),
    ],
)
def test_bad_input(tmp_path: Path, text: str | None, fragment: str) -> None:
    path = tmp_path / "sys.toml"
    if text is not None:
        path.write_text(text)
    r = _run("simulate", path, "--out", tmp_path / "run")
    assert r.returncode == 2
    assert fragment in r.stderr and r.stderr.startswith("dathc: error: ")
    assert "Traceback" not in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "run").exists()


def test_reproduce_short_form(tmp_path: Path) -> None:
    out = tmp_path / "rep"
    r = _run("reproduce", "--out", out, "--cases", "3,8", "--loads", "F1", "--t-end", "60", "--quiet", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    assert "report:" in r.stdout and "━" not in r.stdout + r.stderr  # --quiet: no progress bar
    assert (out / "3-F1.csv").exists() and (out / "8-F1.csv").exists()
    assert [row["case"] for row in json.loads((out / "summary.json").read_text())] == [3, 8]
    page = (out / "report.html").read_text()
    pngs = sorted((out / "figures").glob("*.png"))
    assert len(pngs) == 7  # six of the paper's figures and the three-stage runaway
    for p in pngs:
        assert p.read_bytes().startswith(PNG)
        assert f"figures/{p.name}" in page and f"figures/{p.name}" in (out / "report.md").read_text()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no partial directory left
