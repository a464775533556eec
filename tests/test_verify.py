"""``design --verify`` simulates the rig the requirements describe (strokes, pump, relief, beam)."""

from __future__ import annotations

import tomllib

import pytest

from dathc.design import example_requirements_text, requirements_from_dict, why
from dathc.design.requirements import Requirements
from dathc.design.verify import describe, rig, verify
from dathc.simulation import simulate

DESIGN = (0.14, 0.125, 0.11, 0.063)  # the lightest feasible design of the shipped example [m]


def _req(*changes: tuple[str, str]) -> Requirements:
    text = example_requirements_text()
    for old, new in changes:
        assert old in text
        text = text.replace(old, new, 1)
    return requirements_from_dict(tomllib.loads(text))


def test_rig_carries_the_requirements_strokes_pump_relief_and_beam() -> None:
    req = _req(
        ('x1max = "911 mm"', 'x1max = "800 mm"'),
        ('x12max = "848 mm"', 'x12max = "900 mm"'),
        ('displacement = "45 mL"', 'displacement = "32 mL"'),
        ('speed = "1500 rpm"', 'speed = "1800 rpm"'),
        ("volumetric_efficiency = 1.0", "volumetric_efficiency = 0.9"),
        ('max_pressure = "21 MPa"', 'max_pressure = "25 MPa"'),
        ('erect_max = "60 s"', 'erect_max = "45 s"'),
    )
    sp = rig(req, *DESIGN)
    assert (sp.cylinder.d1, sp.cylinder.d2, sp.cylinder.d3, sp.cylinder.d4) == DESIGN
    assert sp.cylinder.x1max == pytest.approx(0.8) and sp.cylinder.x12max == pytest.approx(0.9)
    assert sp.pump.displacement == pytest.approx(32e-6) and sp.pump.speed == pytest.approx(30.0)
    assert sp.pump.volumetric_efficiency == 0.9 and sp.pump.rated_pressure == pytest.approx(25e6)
    assert sp.supply.p_k3 == pytest.approx(25e6)
    assert sp.beam == req.beam_parameters()
    assert sp.command.times == (0.0, 45.0, 45.0, 95.0) and sp.command.values == (1.0, 1.0, -0.2, -0.2)
    # what the requirements do not describe: the paper's rig
    from dathc.paper import system

    paper = system(8, "F1")
    assert sp.counterbalance == paper.counterbalance and sp.pdcv == paper.pdcv and sp.fluid == paper.fluid
    assert sp.cylinder.m1 == paper.cylinder.m1 and sp.cylinder.K01 == paper.cylinder.K01


def test_describe_says_what_was_simulated() -> None:
    assert describe(_req()) == (
        "simulated the requirements' rig: strokes 911 + 848 mm, pump 45 mL x 1500 rpm, relief 21 MPa, "
        "beam G = 58.4 kN, extend command 60 s (times.erect_max); other values: the paper's rig (docs/parameters.md)"
    )


def test_a_different_stroke_gives_a_different_simulated_result() -> None:
    default = simulate(rig(_req(), *DESIGN))
    longer = simulate(rig(_req(('x1max = "911 mm"', 'x1max = "1000 mm"')), *DESIGN))
    assert default.data["x1"].max() == pytest.approx(0.911, abs=2e-3)
    assert longer.data["x1"].max() == pytest.approx(1.0, abs=2e-3)
    # too short to reach the upright stop (1348 mm of the 1495 mm needed): not erected, and why
    req = _req(('x1max = "911 mm"', 'x1max = "500 mm"'))
    short = simulate(rig(req, *DESIGN)).summary
    assert not short["erected"]
    assert short["not_erected_reason"].startswith("the cylinder is fully extended (500 + 848 mm) at ")


def test_a_smaller_pump_reaches_the_simulation() -> None:
    req = _req(('displacement = "45 mL"', 'displacement = "4.5 mL"'))
    s = simulate(rig(req, *DESIGN)).summary
    assert not s["erected"] and s["not_erected_reason"].startswith("still rising at ")


def test_verify_runs_the_requirements_rig() -> None:
    """Through the process pool: the default stroke erects, a short stroke does not."""
    good, short = _req(), _req(('x1max = "911 mm"', 'x1max = "500 mm"'))
    (a,) = verify([why(good, *DESIGN)], good)
    (b,) = verify([why(short, *DESIGN)], short)
    assert a.error is None and a.erected is True and a.overspeed_descent is False and a.agrees is True
    assert b.error is None and b.erected is False and b.reason and "fully extended" in b.reason
    assert b.to_dict()["not_erected_reason"] == b.reason and b.to_dict()["warnings"] == list(b.warnings)
