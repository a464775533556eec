"""``[constraint] overspeed = "envelope"`` in dathc design (dathc.design.float_check): the envelope rule admits
designs the constraint rejects, keeps every design the constraint admits, and says which check decides."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from clitools import run_cli
from dathc.design import example_requirements_text, load_requirements, screen, why
from dathc.errors import DesignError

ENVELOPE = '[constraint]\noverspeed = "envelope"'


def _req(tmp_path: Path, envelope: bool, stages: int = 2) -> Path:
    text = example_requirements_text("req.toml", stages)
    if envelope:
        assert "[constraint]" in text
        text = text.replace("[constraint]", ENVELOPE, 1)
    p = tmp_path / f"req-{envelope}-{stages}.toml"
    p.write_text(text)
    return p


def _no_marginal_runs(monkeypatch: pytest.MonkeyPatch) -> list[tuple[float, ...]]:
    """Stand in for the simulation of the marginal designs (each passes), so that a test of the screen's
    other rules costs no runs; returns the designs it was asked to simulate."""
    from dathc.design import float_check

    asked: list[tuple[float, ...]] = []

    def passed(req, designs, workers=None):  # type: ignore[no-untyped-def]
        asked.extend(designs)
        return np.ones(len(designs))

    monkeypatch.setattr(float_check, "simulate_designs", passed)
    return asked


def test_envelope_rule_keeps_every_constraint_design_and_admits_more(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from dathc.model.envelope_band import MARGIN_BAND

    asked = _no_marginal_runs(monkeypatch)
    base = screen(load_requirements(_req(tmp_path, False)))
    env = screen(load_requirements(_req(tmp_path, True)))
    p = env.columns["float_pressure"]
    marginal = (p > 0) & (p < MARGIN_BAND)
    assert len(asked) == marginal.sum() > 0 and np.all(env.columns["float_simulated"][marginal] == 1.0)
    assert np.all(np.isnan(env.columns["float_simulated"][~marginal]))  # the others: the envelope decides
    assert "float" in env.check_names and "lambda" not in env.check_names and "lambda" in base.check_names
    assert np.all(env.feasible[base.feasible])  # lambda < -1 implies the envelope's verdict (sufficient)
    admitted = env.feasible & ~base.feasible
    assert admitted.sum() > 0 and np.all(env.columns["lambda"][admitted] >= -1.0)
    assert np.all(env.columns["float_force"][env.feasible] > 0)
    # evaluated only where every other check passes; elsewhere "not evaluated"
    evaluated = ~np.isnan(env.columns["float_force"])
    assert evaluated.sum() < len(env) and np.all(env.feasible <= evaluated)
    best_env, best_base = env.ranked()[0], base.ranked()[0]
    assert env.columns["mass"][best_env] <= base.columns["mass"][best_base]


def test_why_names_the_float_check(tmp_path: Path) -> None:
    v = why(load_requirements(_req(tmp_path, True)), 0.16, 0.125, 0.11, 0.063)
    check = next(c for c in v.checks if c.name == "float")
    assert v.feasible and check.passed and "smallest contact force of the retraction +" in check.detail
    v = why(load_requirements(_req(tmp_path, True)), 0.22, 0.18, 0.14, 0.125)  # case 1: lambda = 1.06
    assert not v.feasible


def test_envelope_rule_takes_two_stages(tmp_path: Path) -> None:
    with pytest.raises(DesignError, match='constraint.overspeed: "envelope" takes two stages'):
        screen(load_requirements(_req(tmp_path, True, stages=3)))


def test_cli_legend_and_verify(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _no_marginal_runs(monkeypatch)  # the two lightest are above the band: --verify simulates them
    r = run_cli("design", _req(tmp_path, True), "--top", "2", "--verify", "2")  # in process; the runs in workers
    assert r.returncode == 0, r.stderr
    assert "shown only: the envelope rule decides" in " ".join(r.stdout.split())
    assert "160/125/110/63 │ feasible │     no │        ok" in r.stdout  # admitted, lambda -0.80, simulated safe


RUNAWAY = (0.16, 0.125, 0.11, 0.07)
"""Issue 21, item 1: lambda -0.65, envelope margin +13.6 kN (1.43 MPa on its seat's bore), runs away on the
requirements' rig of the shipped example."""


def test_issue_21_a_marginal_design_that_runs_away_is_not_feasible(tmp_path: Path) -> None:
    from clitools import run_cli
    from dathc.model.envelope_band import MARGIN_BAND

    req = load_requirements(_req(tmp_path, True))
    v = why(req, *RUNAWAY)
    check = next(c for c in v.checks if c.name == "float")
    assert 0 < v.metrics["float_pressure"] < MARGIN_BAND and v.metrics["float_simulated"] == 0.0
    assert not v.feasible and not check.passed
    assert "marginal, decided by simulation: simulated on the requirements' rig: ran away" in check.detail
    r = run_cli("design", str(_req(tmp_path, True)), "--why", "160", "125", "110", "70")
    assert r.returncode == 1 and "FAIL  overspeed float" in r.stdout and "NOT FEASIBLE" in r.stdout
    safe = why(req, 0.16, 0.125, 0.11, 0.063)  # +28.9 kN, above the band: the envelope decides, no simulation
    assert safe.feasible and np.isnan(safe.metrics["float_simulated"])


def test_a_verify_that_refutes_a_listed_design_exits_1_with_a_warning(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """With no band (the envelope's margin > 0 alone, as before issue 21) the runaway is listed as feasible;
    --verify then shows it running away: one warning line and exit status 1."""
    from clitools import run_cli
    from dathc.model import envelope_band

    monkeypatch.setattr(envelope_band, "MARGIN_BAND", 1.0)  # 1 Pa: every positive margin "cannot float"
    r = run_cli("design", str(_req(tmp_path, True)), "--top", "5", "--verify", "5")
    assert "160/125/110/70 │ feasible │     no │ OVERSPEED" in r.stdout
    warnings = [w for w in r.stderr.splitlines() if w.startswith("warning: ")]
    assert warnings == [
        "warning: 160/125/110/70 mm is listed as feasible, but its simulation on the requirements' rig ran away "
        "(overspeed descent)"
    ]
    assert r.returncode == 1


@pytest.mark.slow
def test_issue_21_the_runaway_is_no_longer_listed(tmp_path: Path) -> None:
    """The shipped example with the envelope rule, the marginal designs simulated for real (some 40 runs):
    160/125/110/70 mm, fifth lightest before the band, is not listed; the search still finds designs (exit 0)."""
    from clitools import run_cli

    r = run_cli("design", str(_req(tmp_path, True)), "--top", "10")
    assert r.returncode == 0, r.stderr
    rows = [line for line in r.stdout.splitlines() if line.startswith("│")]
    assert len(rows) == 10 and not any("│  160 │  125 │  110 │   70 │" in line for line in rows)
    assert any("│  160 │  125 │  110 │   63 │" in line for line in rows)  # above the band: still listed
