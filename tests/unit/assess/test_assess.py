"""``dathc assess`` and dathc.assess: the levels, the evidence, the Monte Carlo, the uncertainty file, and
the rule that a verdict agrees with the simulation on the paper's 45 erected runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from clitools import run_cli
from dathc import paper
from dathc.assess.uncertainty import case_system, default_factors, monte_carlo, read_uncertainty
from dathc.assess.verdict import LEVELS, assess, level_of
from dathc.errors import ConfigError
from dathc.io.config import load_system_file, system_file_from_dict
from dathc.model.envelope import envelope

_run = run_cli  # the one CLI runner (tests/clitools.py)


@pytest.fixture(scope="module")
def study(paper_study: list) -> list:  # type: ignore[type-arg]
    return paper_study  # paper.study(), simulated once per session (tests/conftest.py)


def test_levels_agree_with_the_simulation_in_every_erected_paper_run(study) -> None:  # type: ignore[no-untyped-def]
    """Done-when of issues 12 and 21: cases 1-12 x F1-F4, no Monte Carlo; every erected run runs away exactly
    when the simulation finds an overspeed descent, the rest are safe by design except case 6, which the
    envelope and the nominal run find safe but no Monte Carlo confirmed ("not confirmed", nominal only);
    a run that never erected "does not erect"."""
    seen: dict[str, int] = dict.fromkeys(LEVELS, 0)
    for res in study:
        s = res.summary
        a = assess(paper.system(s["case"], s["load"]), s)
        seen[a.level] += 1
        if s["erected"]:
            assert (a.level == "runs away") == bool(s["overspeed_descent"]), (s["case"], s["load"], a.level)
            if s["case"] == 6:
                assert a.level == "not confirmed" and "nominal only" in a.why
            elif not s["overspeed_descent"]:
                assert a.level == "safe by design", (s["case"], s["load"], a.level)
        else:
            assert a.level == "does not erect" and "never reached the upright stop" in a.why
    assert seen["runs away"] == 19 and seen["safe by design"] == 23 and seen["not confirmed"] == 3
    assert seen["does not erect"] == 3 and seen["safe for this rig"] == 0


def test_level_rules_in_order() -> None:
    env_safe, env_unsafe = envelope(paper.system(6, "F1")), envelope(paper.system(5, "F1"))
    ok = {"erected": True, "overspeed_descent": False}
    fault = {"erected": True, "overspeed_descent": True, "onset_time": 61.0}
    assert level_of(True, env_safe, fault, None)[0] == "runs away"  # the simulation overrides the constraint
    assert level_of(True, env_safe, ok, None)[0] == "safe by design"
    assert level_of(False, env_safe, ok, None)[0] == "not confirmed"  # nominal only: no Monte Carlo
    assert level_of(False, env_unsafe, ok, None)[0] == "at risk"
    assert level_of(True, env_safe, {"erected": False}, None)[0] == "does not erect"


def test_case_system_is_the_papers_rig() -> None:
    for case, load in ((1, "F1"), (6, "F3"), (12, "F4")):
        assert system_file_from_dict(case_system(case, load)).system == paper.system(case, load)


def test_monte_carlo_counts_faults_with_an_interval() -> None:
    """Case 5 under F1 runs away nominally, and in every draw around it; case 8 in none."""
    bad = system_file_from_dict(case_system(5, "F1"))
    mc = monte_carlo(case_system(5, "F1"), read_uncertainty(None, bad, 6), jobs=1)
    assert (mc.samples, mc.erected, mc.faults) == (6, 6, 6) and mc.low > 0.5 and mc.high == pytest.approx(1.0)
    assert mc.worst is not None and set(mc.worst) == set(mc.factors) and mc.min_margin < 0
    good = system_file_from_dict(case_system(8, "F1"))
    mc = monte_carlo(case_system(8, "F1"), read_uncertainty(None, good, 6), jobs=2)
    assert mc.faults == 0 and mc.low == 0.0 and 0.3 < mc.high < 0.5 and mc.min_margin > 0 and mc.worst is None


def test_default_uncertainty_follows_the_rig() -> None:
    loaded = system_file_from_dict(case_system(6, "F3"))
    f = default_factors(loaded)
    assert f["cylinder.coulomb_friction[0]"] == {"low": "1000 N", "high": "4000 N"}
    assert f["supply.p_k3"] == {"low": "19.95 MPa", "high": "22.05 MPa"}
    assert "counterbalance.kappa" in f and not any(k.startswith("pilot_check") for k in f)


def test_the_issue_rig(tmp_path: Path) -> None:
    """Issue 12's rig: d = 200/180/125/90 mm, relief 250 bar, a 70 kN beam. `check` says VIOLATES; `assess`
    gives safe for this rig, with the envelope's margin, the nominal run and the Monte Carlo, in JSON."""
    assert _run("init", "rig.toml", cwd=tmp_path).returncode == 0
    rig = tmp_path / "rig.toml"
    text = rig.read_text()
    for old, new in (
        ('d1 = "220 mm"', 'd1 = "200 mm"'),
        ('d2 = "200 mm"', 'd2 = "180 mm"'),
        ('d3 = "140 mm"', 'd3 = "125 mm"'),
        ('d4 = "80 mm"', 'd4 = "90 mm"'),
        ('p_k3 = "21 MPa"', 'p_k3 = "250 bar"'),
        ('G = "58.3798 kN"', 'G = "70 kN"'),
    ):
        assert old in text
        text = text.replace(old, new)
    rig.write_text(text)
    r = _run("check", "--rig", "rig.toml", cwd=tmp_path)
    assert r.returncode == 1 and "VIOLATES" in r.stdout and "envelope on rig.toml: cannot float" in r.stdout
    # 0 of 12 bounds the runaway probability below 24.3 % (95 %): safe for this rig at a 30 % threshold
    r = _run("assess", "rig.toml", "--samples", "12", "--threshold", "30", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["level"] == "safe for this rig" and out["constraint"]["lambda"] == pytest.approx(-0.9936, abs=1e-4)
    assert out["envelope"]["margin"] > 20e3 and out["envelope"]["retract"]["seat"] == "retracted"
    assert out["nominal"]["overspeed_descent"] is False and out["monte_carlo"]["samples"] == 12
    assert out["monte_carlo"]["faults"] == 0 and out["monte_carlo"]["high"] < 0.3
    assert out["threshold"] == pytest.approx(0.30) and "the Monte Carlo (0 of 12" in " ".join(out["rests_on"])
    nominal = _run("assess", "rig.toml", "--samples", "0", cwd=tmp_path)
    text_out = nominal.stdout
    assert nominal.returncode == 1 and text_out.startswith("rig.toml: NOT CONFIRMED") and "nominal only" in text_out
    assert re.search(r"envelope +cannot float: .* kN", text_out) and "monte carlo " not in text_out


def test_runs_away_exits_1() -> None:
    r = _run("assess", "--case", "5", "--load", "F1", "--samples", "0")
    assert r.returncode == 1 and r.stdout.startswith("case 5 under F1: RUNS AWAY") and "CAN FLOAT" in r.stdout


@pytest.mark.parametrize(
    "args, text",
    [
        (("assess", "missing.toml"), "missing.toml"),
        (("assess", "--case", "13", "--load", "F1"), "case: 13"),
        (("assess", "--case", "3"), "both --case and --load"),
        (("assess", "--case", "3", "--load", "F9"), "F9"),
        (("assess", "--case", "3", "--load", "F1", "--samples", "-1"), "samples"),
        (("assess", "--case", "3", "--load", "F1", "--jobs", "0"), "--jobs"),
    ],
)
def test_bad_input_is_one_line_exit_2(args: tuple[str, ...], text: str, tmp_path: Path) -> None:
    r = _run(*args, cwd=tmp_path)
    assert r.returncode == 2 and r.stdout == "" and r.stderr.count("\n") == 1 and text in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_uncertainty_file_rules(tmp_path: Path) -> None:
    loaded = system_file_from_dict(case_system(8, "F1"))
    bad = tmp_path / "u.toml"
    bad.write_text('base = "rig.toml"\n')
    with pytest.raises(ConfigError, match="base: not a key of an uncertainty file .*dathc assess SYSTEM.toml"):
        read_uncertainty(bad, loaded, None)
    bad.write_text('samples = "many"\n')
    with pytest.raises(ConfigError, match="samples: expected a whole number"):
        read_uncertainty(bad, loaded, None)
    bad.write_text('[factors]\n"beam.G" = { low = "90 kN", high = "80 kN" }\n')
    r = _run("assess", "--case", "8", "--load", "F1", "--uncertainty", str(bad), "--samples", "2")
    assert r.returncode == 2 and "beam.G" in r.stderr and "must be below high" in r.stderr


def test_init_uncertainty_writes_a_file_assess_reads(tmp_path: Path) -> None:
    assert _run("init", "rig.toml", cwd=tmp_path).returncode == 0
    r = _run("init", "--uncertainty", "u.toml", "--rig", "rig.toml", cwd=tmp_path)
    assert r.returncode == 0 and "dathc assess rig.toml --uncertainty u.toml" in r.stdout
    before = (tmp_path / "u.toml").read_text()
    assert '"cylinder.coulomb_friction[1]" = { low = "750 N", high = "3000 N" }' in before
    again = _run("init", "--uncertainty", "u.toml", "--rig", "rig.toml", cwd=tmp_path)
    assert again.returncode == 2 and (tmp_path / "u.toml").read_text() == before  # never overwritten
    table = read_uncertainty(tmp_path / "u.toml", load_system_file(tmp_path / "rig.toml"), 3)
    assert table["samples"] == 3 and table["method"] == "lhs" and len(table["factors"]) == 8
    r = _run("assess", "rig.toml", "--uncertainty", "u.toml", "--samples", "3", cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.startswith("rig.toml: SAFE BY DESIGN") and "0 of 3 erected" in r.stdout
