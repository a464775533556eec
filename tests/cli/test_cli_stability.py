"""``dathc simulate`` and ``dathc explain`` say how stable the raising and the lowering are, with numbers."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from clitools import run_cli


def _init_rig(tmp_path: Path) -> Path:
    """``dathc init``'s rig (the paper's, case 8 under F1): with the valve as built its raising oscillates."""
    path = tmp_path / "rig.toml"
    assert run_cli("init", path).returncode == 0
    return path


@pytest.mark.slow  # init, simulate and explain (with its assessment) of a rig that oscillates
def test_simulate_and_explain_tell_a_self_excited_raising_and_its_cause(tmp_path: Path) -> None:
    rig = _init_rig(tmp_path)
    out = tmp_path / "run"
    r = run_cli("simulate", rig, "--out", out)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stdout.splitlines() if "raising" in x)
    m = re.search(r"raising self-excited at ([\d.]+) Hz, \+-(\d+) mm/s, between (\d+) and (\d+) deg", line)
    assert m, line
    assert 4.0 < float(m[1]) < 8.0 and int(m[2]) > 20 and int(m[3]) < 15 < 40 < int(m[4])
    assert line.endswith(": the rod-side counterbalance valve meters a resistive load")
    assert re.search(r"lowering stable against oscillation: least damping ratio 0\.\d{3}", r.stdout)
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["least_damping_raising"] < 0.0 < summary["least_damping_lowering"]
    e = run_cli("explain", out)
    assert e.returncode == 0, e.stderr
    assert "Stability: raising self-excited at " in e.stdout
    assert "Stability: lowering stable against oscillation: least damping ratio " in e.stdout


@pytest.mark.slow  # four runs
def test_suggest_fix_names_the_changes_its_runs_verified(tmp_path: Path) -> None:
    r = run_cli("simulate", _init_rig(tmp_path), "--suggest-fix", "--json")
    assert r.returncode == 0, r.stderr
    fixes = json.loads(r.stdout)["fixes"]
    assert any(f["suggested"] and f["change"].startswith("counterbalance.kappa = 8") for f in fixes)


def test_the_default_rig_reports_both_phases_and_plots_them(tmp_path: Path) -> None:
    out = tmp_path / "run"
    r = run_cli("simulate", "--case", "8", "--load", "F1", "--out", out)
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert {p["phase"] for p in s["stability"]} == {"raising", "lowering"}
    assert isinstance(s["least_damping_raising"], float) and isinstance(s["least_damping_lowering"], float)
    assert re.search(r"^  raising[ :]", r.stdout, re.M) and re.search(r"^  lowering[ :]", r.stdout, re.M)
    zeta = f"{s['least_damping_lowering']:.3f}"
    assert f"lowering stable against oscillation: least damping ratio {zeta}" in r.stdout
    p = run_cli("plot", out, "--stability")
    assert p.returncode == 0, p.stderr
    assert (out / "stability.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    again = run_cli("simulate", "--case", "8", "--load", "F1", "--out", out, "--force", "--t-end", "1")
    assert again.returncode == 0, again.stderr  # the figure is dathc's: the run directory stays replaceable
