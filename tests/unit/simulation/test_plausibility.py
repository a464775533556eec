"""Plausibility of a run: synthetic time series for each warning class, and one real runaway."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dathc.simulation.plausibility import PlausibilityLimits, check, limits, peak_pressures

LIM = PlausibilityLimits(
    valve_setting=21e6,
    strokes=(0.911, 0.848),
    phi_max=math.pi / 2,
    stroke_tolerance=2e-3,
    angle_tolerance=math.radians(0.3),
)


def _calm(n: int = 1001) -> dict[str, np.ndarray]:
    """A plausible run: pressures at the settings, stages within their strokes, beam between its stops."""
    t = np.linspace(0.0, 10.0, n)
    s = np.minimum(t / 5.0, 1.0)
    p = 21.5e6 * s
    return {
        "t": t,
        "x1": 0.911 * s,
        "x2": (0.911 + 0.5) * s,
        "phi": (math.pi / 2) * s,
        **{name: p.copy() for name in ("p_pump", "p_supply", "p_A", "p_B", "p1", "p2")},
    }


def test_a_plausible_run_has_no_warning() -> None:
    assert check(_calm(), LIM) == []


def test_pressure_far_above_every_setting() -> None:
    d = _calm()
    d["p1"][700] = 69.5e6
    d["p_A"][701] = 40e6
    d["p2"][702] = 31e6  # 1.48x: still within the proof-pressure factor 1.5
    (w,) = check(d, LIM)
    assert w.startswith("p1 peaked at 69.5 MPa at 7.00 s, 3.3x the highest valve setting 21 MPa")
    assert "also above: p_A 40 MPa" in w and "p2" not in w


def test_absolute_pressure_below_zero() -> None:
    d = _calm()
    d["p2"][500] = -0.1013e6  # 25 Pa below vacuum: within the tolerance
    assert check(d, LIM) == []
    d["p2"][600] = -0.124e6
    (w,) = check(d, LIM)
    assert w.startswith("p2 fell to -0.124 MPa gauge at 6.00 s, 22.7 kPa below vacuum")


@pytest.mark.parametrize(
    ("x1", "rel", "fragment"),
    [
        (0.911 + 0.0025, 0.0, "stage 1 went 2.5 mm beyond its stroke x1max = 911 mm at 3.00 s"),
        (-0.003, 0.0, "stage 1 went 3.0 mm below full retraction at 3.00 s"),
        (0.911, 0.848 + 0.004, "stage 2 went 4.0 mm beyond its stroke x12max = 848 mm at 3.00 s"),
        (0.911, -0.0021, "stage 2 went 2.1 mm below full retraction at 3.00 s"),
    ],
)
def test_stage_beyond_its_stroke(x1: float, rel: float, fragment: str) -> None:
    """x1 is stage 1 in the barrel, x2 - x1 stage 2 in stage 1."""
    d = _calm()
    d["x1"][-1], d["x2"][-1] = 0.911, 0.911 + 0.848  # both at their strokes: allowed
    assert check(d, LIM) == []
    d["x1"][300], d["x2"][300] = x1, x1 + rel
    (w,) = check(d, LIM)
    assert w.startswith(fragment) and w.endswith("(its end stop allows 2.0 mm)")


def test_stage_within_the_stop_allowance_is_plausible() -> None:
    d = _calm()
    d["x1"][-1] = 0.911 + 0.0019
    d["x2"][-1] = d["x1"][-1] + 0.848
    assert check(d, LIM) == []


@pytest.mark.parametrize(
    ("value", "fragment"),
    [
        (math.radians(91.0), "the beam went 1.00 deg past its upright stop phi_max = 90 deg"),
        (math.radians(-0.5), "the beam went 0.50 deg below its support"),
    ],
)
def test_beam_beyond_its_stops(value: float, fragment: str) -> None:
    d = _calm()
    d["phi"][400] = value
    (w,) = check(d, LIM)
    assert fragment in w


def test_limits_of_the_paper_rig() -> None:
    """Settings from the parameters: 21 MPa (relief and counterbalance); end-stop allowance a few mm."""
    from dathc.paper import system

    lim = limits(system(3, "F1"))
    assert lim.valve_setting == 21e6 and lim.pressure_factor == 1.5
    assert 1e-3 < lim.stroke_tolerance < 5e-3
    assert 0 < lim.angle_tolerance < math.radians(1.0)


def test_peak_pressures() -> None:
    d = _calm()
    d["p2"][10] = 30e6
    assert peak_pressures(d) == {"p1": 21.5e6, "p2": 30e6, "p_supply": 21.5e6, "p_A": 21.5e6, "p_B": 21.5e6}


def test_a_real_runaway_says_so() -> None:
    """Case 3 / F1 runs away: p1 peaks near 70 MPa (the end of a runaway, issue 10); the warning says
    so from the run's own peak; p2 stays above vacuum (the cavity law); a healthy run has none."""
    from dathc.paper import run

    res = run(3, "F1")
    s = res.summary
    p1 = float(res.data["p1"].max())
    p2 = float(res.data["p2"].min())
    assert s["peak_pressures"]["p1"] == p1 and s["relief_pressure"] == 21e6
    assert s["plausible"] is False and len(s["warnings"]) == 1
    assert s["warnings"][0].startswith(f"p1 peaked at {p1 / 1e6:.3g} MPa") and f"{p1 / 21e6:.1f}x" in s["warnings"][0]
    assert p1 > 60e6
    assert -101325.0 - 1.0 < p2 < -0.1e6  # a cavity at vacuum, not below it
    healthy = run(8, "F1").summary
    assert healthy["warnings"] == [] and healthy["plausible"] is True


def test_explain_prints_the_warnings() -> None:
    from dathc.report.explain import explain_summary

    text = explain_summary({"erected": True, "overspeed_descent": False, "warnings": ["p1 peaked at 69.5 MPa"]})
    assert text.splitlines()[-1] == "Warning: p1 peaked at 69.5 MPa"


def test_rebound_of_the_innermost_stage() -> None:
    """Worked: during the retraction x2 - x1 falls 0.5 -> 0.1 m, then is thrown back to 0.35 m: 0.25 m."""
    from dathc.simulation.plausibility import rebound

    t = np.linspace(0.0, 4.0, 9)
    u = np.array([1.0, 1.0, -0.2, -0.2, -0.2, -0.2, -0.2, -0.2, -0.2])
    x1 = np.full(9, 0.9)
    x2 = x1 + np.array([0.5, 0.5, 0.5, 0.3, 0.1, 0.35, 0.2, 0.0, 0.0])
    data = {"t": t, "u": u, "x1": x1, "x2": x2}
    assert rebound(data, 2) == pytest.approx(0.25, rel=1e-12)
    assert rebound({**data, "u": np.ones(9)}, 2) == 0.0  # no retraction, no rebound


def test_summary_reports_rebound_and_every_peak_pressure() -> None:
    from dathc.paper import run

    bad, good = run(3, "F1").summary, run(8, "F1").summary
    assert set(bad["peak_pressures"]) == {"p1", "p2", "p_supply", "p_A", "p_B"}
    assert bad["rebound"] > 0.3  # the beam thrown back up by ~390 mm after stage 2 bottoms
    assert good["rebound"] < 5e-3  # an end stop's bounce
