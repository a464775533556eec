"""``dathc design`` end to end, through a real subprocess (exit codes, one-line errors, outputs)."""

from __future__ import annotations

import functools
import json
import subprocess
from pathlib import Path

import pandas as pd
import pytest

from clitools import run_cli
from dathc.design import example_requirements_text

_run = functools.partial(run_cli, "design")  # the one CLI runner (tests/clitools.py), for `dathc design`


@pytest.fixture()
def example(tmp_path: Path) -> Path:
    p = tmp_path / "req.toml"
    p.write_text(example_requirements_text())
    return p


def _variant(tmp_path: Path, old: str, new: str) -> Path:
    text = example_requirements_text()
    assert old in text
    p = tmp_path / "bad.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def _one_line_error(r: subprocess.CompletedProcess[str]) -> str:
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert r.stdout == ""
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("dathc: error: "), r.stderr
    assert "Traceback" not in r.stderr
    return lines[0]


def test_missing_file(tmp_path: Path) -> None:
    assert "is a directory" in _one_line_error(_run(str(tmp_path)))
    msg = _one_line_error(_run(str(tmp_path / "nope.toml")))
    assert "nope.toml: no such requirements file" in msg and "dathc init --design" in msg


@pytest.mark.parametrize(
    ("old", "new", "fragments"),
    [
        ('x1max = "911 mm"', 'x1max = "911 mm', ["malformed TOML", "line 31, column 69"]),
        (
            'max_pressure = "21 MPa"',
            'max_presure = "21 MPa"',
            ["force.max_presure", "did you mean 'force.max_pressure'"],
        ),
        ("[buckling]", "[bukling]", ["bukling: unknown key", "did you mean 'buckling'"]),
        ("safety_factor = 1.5 ", "safety_factr = 1.5 ", ["walls.safety_factr", "did you mean 'walls.safety_factor'"]),
        ('max_pressure = "21 MPa"', 'max_pressure = "220 mm"', ["force.max_pressure: expected a pressure", "220 mm"]),
        ('G = "58379.8 N"', "G = nan", ["beam.G", "not finite"]),
        ('G = "58379.8 N"', 'G = "inf N"', ["beam.G"]),
        ('x12max = "848 mm"', 'x12max = "-848 mm"', ["stroke.x12max", "greater than zero"]),
        ("safety_factor = 3.0", "safety_factor = 0", ["buckling.safety_factor"]),
        ('erect_max = "60 s"', 'erect_max = "0 s"', ["times.erect_max", "greater than zero"]),
        ('x1max = "911 mm"', "", ["stroke.x1max: required key is missing"]),
        ('rank_by = "mass"', 'rank_by = "cost"', ["objective.rank_by", "cost"]),
        ("lambda_max = -1.0", "lambda_max = -0.5", ["constraint.lambda_max", "at most -1"]),
        ('speed = "1500 rpm"', 'speed = "25 m/s"', ["pump.speed", "rpm"]),
    ],
)
def test_bad_requirement_file(tmp_path: Path, old: str, new: str, fragments: list[str]) -> None:
    msg = _one_line_error(_run(str(_variant(tmp_path, old, new))))
    for f in fragments:
        assert f in msg, msg


def test_top_designs_table(example: Path) -> None:
    r = _run(str(example), "--top", "3")
    assert r.returncode == 0, r.stderr
    assert "pass every check; best 3 by mass" in r.stdout
    assert "│ 1 │  140 │  125 │  110 │   63 │ 120.5 │  -1.82 │   buckl +5% │" in r.stdout  # the lightest feasible


def test_table_fits_80_columns_with_units_and_a_legend(example: Path) -> None:
    """Default: diameters, objective, lambda itself (not lambda_max - lambda), the least margin."""
    r = _run(str(example), "--top", "5")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert max(len(line) for line in lines) <= 80
    assert "[mm]" in r.stdout and "[kg]" in r.stdout
    assert "│  -1.82 │" in r.stdout and "+0.82" not in r.stdout
    legend = r.stdout[r.stdout.index("└") :]
    assert "lambda: structural parameter (Eq. 9), must be < -1" in legend
    assert "least margin: the check with the smallest margin" in legend and "--wide shows every margin" in legend


def test_wide_table_has_every_margin_and_names_them(example: Path) -> None:
    r = _run(str(example), "--top", "2", "--wide")
    assert r.returncode == 0, r.stderr
    for short in ("S4-S2", "push1", "push2", "pull", "stroke", "barrel", "env", "tube", "t_wall", "buckl", "t_up"):
        assert f" {short} " in r.stdout
    legend = " ".join(r.stdout[r.stdout.index("└") :].split())
    assert "buckl: buckling margin" in legend and "t_wall: stage-1 tube wall margin" in legend
    assert "S4-S2: annulus margin" in legend


def test_help_has_examples_and_exit_status() -> None:
    r = _run("--help")
    assert r.returncode == 0, r.stderr
    assert "%%" not in r.stdout and "+25% = 25% to spare" in r.stdout
    assert "dathc design req.toml --top 5" in r.stdout
    text = " ".join(r.stdout.split())
    assert "exit status: 0 feasible designs found, 1 no feasible design (with --why: the design fails a check)" in text
    assert "or --verify shows a listed design failing its simulation" in text
    assert '"envelope" the envelope criterion on the requirements\' rig with its margin band' in text
    assert "simulated on that rig and listed as feasible only if the simulation passes" in text


def test_json_top_k(example: Path) -> None:
    r = _run(str(example), "--json", "--top", "4", "--objective", "outer_diameter")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["objective"] == "outer_diameter" and out["candidates"] == 38644 and len(out["top"]) == 4
    D = [t["metrics"]["barrel_outer"] for t in out["top"]]
    assert D == sorted(D)
    assert all(t["feasible"] and all(c["passed"] for c in t["checks"].values()) for t in out["top"])


def test_why_reports_failures(example: Path) -> None:
    r = _run(str(example), "--why", "220", "200", "110", "70")  # Table 3 case 6, lambda = -0.94
    assert r.returncode == 1, r.stderr  # not feasible: exit 1, as for a violated constraint
    assert "FAIL  overspeed lambda" in r.stdout and "fails by 0.06" in r.stdout
    assert "pass  force     push1" in r.stdout
    assert "NOT FEASIBLE, fails 2 check(s): lambda, annulus" in r.stdout


def test_why_json_and_bad_diameters(example: Path) -> None:
    r = _run(str(example), "--why", "220", "200", "140", "80", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["feasible"] is True and out["checks"]["lambda"]["margin"] == pytest.approx(0.2475, abs=1e-4)
    msg = _one_line_error(_run(str(example), "--why", "220", "200", "210", "80"))
    assert "d3" in msg


def test_no_feasible_design(tmp_path: Path) -> None:
    r = _run(str(_variant(tmp_path, 'erect_max = "60 s"', 'erect_max = "2 s"')))
    assert r.returncode == 1
    assert r.stdout.startswith("no feasible design")
    assert "closest designs" in r.stdout and "erect_time" in r.stdout


def test_out_csv_and_parquet(example: Path, tmp_path: Path) -> None:
    for name in ("all.csv", "all.parquet"):
        path = tmp_path / name
        r = _run(str(example), "--out", str(path), "--top", "1")
        assert r.returncode == 0, r.stderr
        df = pd.read_csv(path) if name.endswith(".csv") else pd.read_parquet(path)
        assert len(df) == 38644 and "margin_buckling" in df.columns and df["feasible"].sum() > 0
    # no temporary file left; the registry marks both tables as dathc's (--force may replace them)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".dathc-files.json", "all.csv", "all.parquet", "req.toml"]
    msg = _one_line_error(_run(str(example), "--out", str(tmp_path / "all.xlsx")))
    assert ".csv or .parquet" in msg


def test_bad_options(example: Path) -> None:
    assert "--top" in _one_line_error(_run(str(example), "--top", "0"))
    assert "--verify" in _one_line_error(_run(str(example), "--verify", "x"))


def test_verify_top_two(example: Path) -> None:
    r = _run(str(example), "--verify", "2", "--top", "2", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert len(out["verify"]) == 2
    assert out["verify_rig"].startswith("simulated the requirements' rig: strokes 911 + 848 mm")
    for v, t in zip(out["verify"], out["top"], strict=True):
        assert (v["d1"], v["d4"]) == (t["d1"], t["d4"])
        assert v["screen_feasible"] is True
        assert v["error"] is None, v["error"]
        assert isinstance(v["erected"], bool) and isinstance(v["overspeed_descent"], bool)
        assert v["agrees"] == (v["erected"] and not v["overspeed_descent"])


def test_verify_says_what_it_simulated(tmp_path: Path) -> None:
    """The requirements' strokes and pump reach the simulation, and the table says so first."""
    req = _variant(tmp_path, 'x1max = "911 mm"', 'x1max = "500 mm"')
    r = _run(str(req), "--verify", "1", "--top", "1")
    assert r.returncode in (0, 1), r.stderr
    text = " ".join(r.stdout.split())
    assert (
        "simulated the requirements' rig: strokes 500 + 848 mm, pump 45 mL x 1500 rpm, relief 21 MPa, "
        "beam G = 58.4 kN, extend command 60 s (times.erect_max); other values: the paper's rig (docs/parameters.md)"
    ) in text
    assert text.index("simulated the requirements' rig") < text.index("screen versus full simulation")
    assert "not erected: the cylinder is fully extended (500 + 848 mm)" in text


# N stages (stages = N in the file) ------------------------------------------------------------


@pytest.fixture()
def example3(tmp_path: Path) -> Path:
    p = tmp_path / "req3.toml"
    p.write_text(example_requirements_text("req3.toml", 3))
    return p


def _stage_variant(tmp_path: Path, n: int, old: str, new: str) -> Path:
    text = example_requirements_text("req.toml", n)
    assert old in text
    p = tmp_path / f"req{n}.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def test_three_stage_table(example3: Path) -> None:
    r = _run(str(example3), "--top", "3")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "3 of 265 3-stage designs that meet C1 < C2 < C3 pass every check; best 3 by mass"
    assert "780307 nestings of 6 diameters" in " ".join(r.stdout.split())
    assert "│ 1 │ 250/220/200/160/140/56 │ 196.6 │  C2-C1 +2.4 │ dC +2% │" in r.stdout
    assert max(len(line) for line in lines) <= 80
    legend = " ".join(r.stdout[r.stdout.index("└") :].split())
    assert "design: d1/d2/.../d6, barrel bore to stage-3 rod" in legend
    assert "pair margin: the smallest C(k+1) - C(k), must be > 0 for the constraint C1 < C2 < C3" in legend


def test_three_stage_wide_table_names_every_stage_check(example3: Path) -> None:
    r = _run(str(example3), "--top", "1", "--wide")
    assert r.returncode == 0, r.stderr
    for short in ("dC", "push3", "closed", "tube2", "t_wall2", "buckl", "t_down"):
        assert f" {short} " in r.stdout
    legend = " ".join(r.stdout[r.stdout.index("└") :].split())
    assert "push3: stage-3 thrust margin" in legend and "t_wall2: stage-2 tube wall margin" in legend


def test_three_stage_json_is_si(example3: Path) -> None:
    r = _run(str(example3), "--json", "--top", "2")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["stages"] == 3 and out["strokes"] == pytest.approx([0.65] * 3) and out["dead_length"] == 0.25
    assert out["tree"]["nestings"] == 780307 and out["tree"]["meeting_constraint"] == out["candidates"] == 265
    assert out["load"]["L0"] == pytest.approx(1.05907, abs=1e-5) and len(out["load"]["angles"]) == 4
    top = out["top"][0]
    assert [top[f"d{k}"] for k in range(1, 7)] == pytest.approx([0.25, 0.22, 0.2, 0.16, 0.14, 0.056])
    assert "d7" not in top and {"push3", "tube_wall2", "closed_length"} <= set(top["checks"])
    assert top["metrics"]["C3"] > top["metrics"]["C2"] > top["metrics"]["C1"] > 0


def test_three_stage_why(example3: Path) -> None:
    r = _run(str(example3), "--why", "250", "220", "200", "160", "140", "63")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "3 stages: d1 = 250 mm, d2 = 220 mm, d3 = 200 mm, d4 = 160 mm, d5 = 140 mm, d6 = 63 mm"
    assert "  pass  stroke    closed_length margin    +18%: closed length: largest stage stroke 650" in r.stdout
    assert "  pass  force     push3         margin   +358%: stage 3 pushes 323.3 kN" in r.stdout
    assert lines[-1] == "verdict: FEASIBLE, passes every check"
    msg = _one_line_error(_run(str(example3), "--why", "220", "200", "140", "80"))
    assert "design: --why takes 6 diameters d1 d2 d3 d4 d5 d6 for stages = 3, got 4" in msg
    msg = _one_line_error(_run(str(example3), "--why", "250", "220", "200", "160", "170", "63"))
    assert "d5 = 170 mm" in msg


@pytest.mark.parametrize(
    ("old", "new", "fragment"),
    [
        ("stages = 3 ", "stages = 9 ", "stages: expected a whole number from 2 to 6 (the cylinder's stages), got 9"),
        ('total = "1950 mm"', 'x1max = "650 mm"', "stroke.x1max: for stages = 2; with stages = 3 give stroke.strokes"),
        ('dead_length = "250 mm"', "", "stroke.dead_length: required key is missing"),
        ('total = "1950 mm"', 'total = "1950"', "stroke.total: "),
    ],
)
def test_bad_three_stage_file(tmp_path: Path, old: str, new: str, fragment: str) -> None:
    assert fragment in _one_line_error(_run(str(_stage_variant(tmp_path, 3, old, new))))


def test_four_stages_say_no_nesting_meets_the_constraint(tmp_path: Path) -> None:
    p = tmp_path / "req4.toml"
    p.write_text(example_requirements_text("req4.toml", 4))
    r = _run(str(p), "--top", "3")
    assert r.returncode == 1, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "no feasible design: no 4-stage standard nesting meets C1 < C2 < C3 < C4"
    text = " ".join(r.stdout.split())
    assert "6302591 nestings of 8 diameters" in text and "smallest relative pair margin of -23.5%" in text
    assert "closest designs (of the 20002 nearest the constraint) and the checks they fail" in text
    assert "220/200/180/160/125/100/90/50 │ 206.7 │ C2-C1 -12.6 │ lambda -0.52" in r.stdout
    assert max(len(line) for line in lines) <= 80


def test_three_stage_out_csv(example3: Path, tmp_path: Path) -> None:
    path = tmp_path / "all3.csv"
    r = _run(str(example3), "--out", str(path), "--top", "1")
    assert r.returncode == 0, r.stderr
    df = pd.read_csv(path)
    assert len(df) == 265 and {"d6", "margin_push3", "margin_closed_length", "mass3"} <= set(df.columns)
    assert df["feasible"].sum() == 3


def test_three_stage_verify(example3: Path) -> None:
    r = _run(str(example3), "--verify", "1", "--top", "1", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["verify_rig"].startswith("simulated the requirements' rig: 3 stages, strokes 650 + 650 + 650 mm")
    (v,) = out["verify"]
    assert v["d6"] == pytest.approx(0.056) and len(v["masses"]) == 3
    assert v["error"] is None, v["error"]
    assert v["agrees"] == (v["erected"] and not v["overspeed_descent"])


def test_three_stage_no_feasible_design_lists_the_closest(tmp_path: Path) -> None:
    r = _run(str(_stage_variant(tmp_path, 3, 'erect_max = "60 s"', 'erect_max = "20 s"')), "--top", "2")
    assert r.returncode == 1, r.stderr
    text = " ".join(r.stdout.split())
    assert text.startswith("no feasible design: none of the 265 3-stage designs that meet C1 < C2 < C3 passes")
    assert "closest designs and the checks they fail" in text and "erect_time" in text
