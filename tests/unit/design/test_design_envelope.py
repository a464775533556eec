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


def test_envelope_rule_keeps_every_constraint_design_and_admits_more(tmp_path: Path) -> None:
    base = screen(load_requirements(_req(tmp_path, False)))
    env = screen(load_requirements(_req(tmp_path, True)))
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


def test_cli_legend_and_verify(tmp_path: Path) -> None:
    r = run_cli("design", _req(tmp_path, True), "--top", "2", "--verify", "2")  # in process; the runs in workers
    assert r.returncode == 0, r.stderr
    assert "shown only: the envelope rule decides" in " ".join(r.stdout.split())
    assert "160/125/110/63 │ feasible │     no │        ok" in r.stdout  # admitted, lambda -0.80, simulated safe
