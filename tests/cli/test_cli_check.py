"""``dathc check`` end to end, through a real subprocess (exit codes, no tracebacks)."""

from __future__ import annotations

import json

import pytest

from clitools import run_cli

_run = run_cli  # the one CLI runner (tests/clitools.py)


def test_case1_json() -> None:
    r = _run("check", "220", "180", "140", "125", "--json")
    assert r.returncode == 1, r.stderr  # the constraint fails: exit 1, in JSON too
    out = json.loads(r.stdout)
    assert round(out["lambda"], 2) == 1.06
    assert out["meets_constraint"] is False
    for key in ("S1", "S2", "S3", "S4", "annulus_margin", "warnings"):
        assert key in out
    assert out["annulus_margin"] == pytest.approx(out["S4"] - out["S2"])


def test_units_accepted() -> None:
    a = json.loads(_run("check", "0.22m", "180mm", "14cm", "125", "--json").stdout)
    b = json.loads(_run("check", "220", "180", "140", "125", "--json").stdout)
    assert a["lambda"] == pytest.approx(b["lambda"])


def test_paper_table() -> None:
    r = _run("check", "--paper")
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("violates") == 6 and r.stdout.count("meets") == 6
    assert "-2.37" in r.stdout and "1.06" in r.stdout


def test_text_output_names_reason() -> None:
    r = _run("check", "220", "200", "140", "80")
    assert r.returncode == 0
    assert "MEETS" in r.stdout and "S4 - S2" in r.stdout


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["200", "220", "140", "125"], "d2"),
        (["220", "180", "140", "150"], "d4"),
        (["-220", "180", "140", "125"], "d1"),
        (["220", "0", "140", "125"], "d2"),
        (["220", "180", "nan", "125"], "d3"),
        (["220", "180", "140", "inf"], "d4"),
        (["220", "abc", "140", "125"], "d2"),
        (["220", "180", "140", "125xyz"], "d4"),
        (["220", "180", "21MPa", "125"], "d3"),
        (["220", "180", "140"], "four diameters"),
    ],
)
def test_bad_input_exits_2_without_traceback(args: list[str], fragment: str) -> None:
    r = _run("check", *args)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert fragment in lines[0]


def test_help_lists_commands() -> None:
    r = _run("--help")
    assert r.returncode == 0 and "check" in r.stdout


# ------------------------------------------------------------------ N stages (issue 9), N = 2 unchanged

TWO_STAGE_TEXT = """\
d1 = 220 mm, d2 = 180 mm, d3 = 140 mm, d4 = 125 mm
S1 =   226.19 cm^2  (piston 1 ring, pi (d1^2 - d3^2)/4)
S2 =   125.66 cm^2  (stage-1 annulus, pi (d1^2 - d2^2)/4)
S3 =   153.94 cm^2  (piston 2, pi d3^2/4)
S4 =    31.22 cm^2  (stage-2 annulus, pi (d3^2 - d4^2)/4)
lambda = 1.06  (Eq. 9)
verdict: VIOLATES the constraint lambda < -1 (Eq. 8)
reason: violates lambda < -1: the stage-1 annulus S2 = 125.7 cm^2 is not smaller than the stage-2 annulus \
S4 = 31.2 cm^2 (margin S4 - S2 = -94.4 cm^2); rod-side pressure can move stage 1 against the command and let the \
load run away (overspeed descent). Enlarge S4 (thinner rod 2 or larger d3) or shrink S2 (thicker rod 1)
"""


def test_two_stage_text_is_unchanged() -> None:
    r = _run("check", "220", "180", "140", "125")
    assert r.returncode == 1 and r.stderr == ""
    assert r.stdout == TWO_STAGE_TEXT


def test_two_stage_json_is_the_two_stage_check() -> None:
    from dathc.model.constraint import check

    r = _run("check", "220", "200", "140", "120", "--json")
    assert json.loads(r.stdout) == check(0.220, 0.200, 0.140, 0.120).to_dict()
    assert "stages" not in r.stdout and "terms" not in r.stdout


def test_three_stage_acceptance() -> None:
    r = _run("check", "250", "240", "200", "185", "150", "120")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == "3 stages: d1 = 250 mm, d2 = 240 mm, d3 = 200 mm, d4 = 185 mm, d5 = 150 mm, d6 = 120 mm"
    assert lines[1].startswith("stage 1: B1 =   490.87 cm^2") and "C1 =    38.48 cm^2" in lines[1]
    assert "C3 =    63.62 cm^2" in lines[3]
    assert lines[4] == "term 1-2: C2 - C1 =    +6.87 cm^2, lambda_12 = -1.27 (Eq. 9 on d1-d4)  meets"
    assert lines[5] == "term 2-3: C3 - C2 =   +18.26 cm^2, lambda_23 = -1.37 (Eq. 9 on d3-d6)  meets"
    assert lines[6].startswith("verdict: MEETS the 3-stage constraint C1 < C2 < C3")
    assert lines[7].startswith("reason: meets every term: the annuli grow inward, C1 = 38.5 < C2 = 45.4 < C3 = 63.6")
    assert "lambda = " not in r.stdout  # the paper's lambda is for two stages only


def test_three_stage_violation_names_the_term() -> None:
    r = _run("check", "250", "240", "200", "190mm", "0.15m", "120")
    assert r.returncode == 1, r.stderr
    assert "term 1-2: C2 - C1 =    -7.85 cm^2, lambda_12 = -0.54 (Eq. 9 on d1-d4)  FAILS under tension" in r.stdout
    assert "term 2-3: C3 - C2 =   +32.99 cm^2, lambda_23 = -1.67 (Eq. 9 on d3-d6)  meets" in r.stdout
    assert "verdict: VIOLATES the 3-stage constraint" in r.stdout
    assert "stage 1 against the command while stages 2-3 carry the load" in r.stdout


def test_n_stage_json_is_si() -> None:
    r = _run("check", "250", "240", "200", "185", "150", "120", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["stages"] == 3 and out["d1"] == 0.25 and out["d6"] == 0.12
    c = [s["annulus"] for s in out["areas"]]
    assert c[0] == pytest.approx(3.84845e-3, rel=1e-5)  # m^2
    assert [t["margin"] for t in out["terms"]] == pytest.approx([c[1] - c[0], c[2] - c[1]])
    assert [(p["outer"], p["inner"]) for p in out["pairs"]] == [(1, 2), (1, 3), (2, 3)]
    assert out["terms"][0]["lambda"] == pytest.approx(-1.2694, abs=1e-4)
    assert out["meets_constraint"] is True and out["carries_tension"] is False
    assert out["min_margin"] == pytest.approx(min(c[1] - c[0], c[2] - c[1]))
    assert out["reason"].startswith("meets every term") and len(out["warnings"]) == 4


def test_six_stages() -> None:
    meets = ["500", "490", "440", "425", "380", "360", "320", "295", "255", "220", "190", "130"]
    out = json.loads(_run("check", *meets, "--json").stdout)
    assert out["stages"] == 6 and len(out["terms"]) == 5 and len(out["pairs"]) == 15
    annuli = [s["annulus"] for s in out["areas"]]
    assert all(a < b for a, b in zip(annuli, annuli[1:], strict=False)) and out["meets_constraint"] is True
    text = _run("check", *meets).stdout
    assert text.count("\nterm ") == 5 and "verdict: MEETS the 6-stage constraint C1 < C2 < C3 < C4 < C5 < C6" in text
    fails = ["480", "470", "420", "405", "360", "340", "300", "280", "240", "215", "180", "140"]
    r = _run("check", *fails)
    assert r.returncode == 1 and "verdict: VIOLATES the 6-stage constraint" in r.stdout
    failing = [ln.split(":")[0] for ln in r.stdout.splitlines() if ln.startswith("term ") and "FAILS" in ln]
    assert failing == ["term 3-4", "term 4-5"]
    assert "violates term 3-4: " in r.stdout and "; term 4-5: " in r.stdout


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["250", "240", "200", "185", "150"], "got 5"),
        (["250", "240"], "got 2"),
        ([str(400 - 10 * i) for i in range(14)], "got 14"),
        ([], "four diameters"),
        (["250", "240", "200", "185", "190", "120"], "d5 = 190 mm must be smaller than d4 = 185 mm"),
        (["250", "240", "200", "185", "150", "abc"], "d6"),
        (["250", "240", "200", "185", "150", "0"], "d6 = 0 mm must be greater than zero"),
        (["250", "240", "200", "185", "150", "120", "--paper"], "--paper or the diameters"),
    ],
)
def test_n_stage_bad_input_is_one_line(args: list[str], fragment: str) -> None:
    r = _run("check", *args)
    assert r.returncode == 2 and "Traceback" not in r.stderr and r.stdout == ""
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("dathc: error: ") and fragment in lines[0]


def test_help_shows_a_six_diameter_example() -> None:
    r = _run("check", "--help")
    assert r.returncode == 0
    assert "dathc check 250 240 200 185 150 120" in r.stdout and "d2N" in r.stdout


def test_docs_worked_example_is_real_output() -> None:
    """docs/constraint.md §9 shows `dathc check 250 240 200 185 150 120` with its output: it must not drift."""
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "docs" / "constraint.md").read_text(encoding="utf-8")
    head = "```console\n$ dathc check 250 240 200 185 150 120\n"
    assert head in text
    shown = text.split(head, 1)[1].split("```", 1)[0]
    r = _run("check", "250", "240", "200", "185", "150", "120")
    assert r.returncode == 0 and r.stdout == shown
