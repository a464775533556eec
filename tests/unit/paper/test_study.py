"""The paper's study: 12 designs x 4 loads with one parameter set, verdicts from the motion alone."""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from dathc.model.components.beam import BeamParameters
from dathc.model.constraint import structural_parameter
from dathc.model.tables import load_geometry
from dathc.paper import simulate_design, summary_row
from dathc.simulation.result import SimulationResult


@pytest.fixture(scope="module")
def all48(paper_study: list[SimulationResult]) -> list[SimulationResult]:
    return paper_study  # study() over all cores, simulated once per session (tests/conftest.py)


def test_48_runs(all48: list[SimulationResult]) -> None:
    assert len(all48) == 48
    assert {(r.summary["case"], r.summary["load"]) for r in all48} == {
        (c, ld) for c in range(1, 13) for ld in ("F1", "F2", "F3", "F4")
    }


def test_violating_designs_run_away_when_erected(all48: list[SimulationResult]) -> None:
    """Cases 1-5 (lambda > -1): every erected run shows overspeed descent."""
    erected = [r for r in all48 if r.summary["case"] <= 5 and r.summary["erected"]]
    assert len(erected) >= 15
    for r in erected:
        assert r.summary["overspeed_descent"], summary_row(r)
        assert r.summary["onset_time"] > r.summary["retract_start"]


def test_meeting_designs_never_run_away(all48: list[SimulationResult]) -> None:
    """Cases 7-12 (lambda < -1): no overspeed descent under any load."""
    for r in all48:
        if r.summary["case"] >= 7:
            assert not r.summary["overspeed_descent"], summary_row(r)
            assert r.summary["reversal_distance"] < 5e-3


def test_not_erected_is_a_result_with_a_reason(all48: list[SimulationResult]) -> None:
    not_up = [r for r in all48 if not r.summary["erected"]]
    for r in not_up:
        assert r.summary["max_angle"] < math.radians(90.0)
        assert r.summary["not_erected_reason"]
    # stage 2 of d3 = 110 mm cannot lift load F2 at the 21 MPa relief setting
    stalled = {(r.summary["case"], r.summary["load"]) for r in not_up if "stalled" in r.summary["not_erected_reason"]}
    assert (3, "F2") in stalled and (6, "F2") in stalled


def _standard_designs() -> list[tuple[float, float, float, float]]:
    from dathc.model.standards import bores, rods

    b = [x for x in bores() if 0.14 <= x <= 0.25]
    r = [x for x in rods() if 0.05 <= x <= 0.25]
    return [
        (d1, d2, d3, d4)
        for d1 in b
        for d2 in r
        for d3 in b
        for d4 in r
        if d1 > d2 > d3 > d4 and d2 - d3 >= 0.01 and d1 - d2 >= 0.01
    ]


_DESIGNS = _standard_designs()
_SAFE = [d for d in _DESIGNS if structural_parameter(*d) < -1.1]


@given(st.sampled_from(_SAFE))
@settings(max_examples=15, deadline=None, derandomize=True)
def test_random_designs_meeting_the_constraint_never_run_away(d: tuple[float, float, float, float]) -> None:
    """Property over random standard designs with lambda < -1.1 on the paper's rig (load F1)."""
    res = simulate_design(*d, BeamParameters(**load_geometry("F1")))
    s = res.summary
    assume(s["erected"])
    assert not s["overspeed_descent"], (d, s["lambda"])
    assert s["reversal_distance"] < 5e-3
