"""The impact at the end stops (issue 20): speed and kinetic energy into each stop, the energy's pressure
peak in the oil, and a peak above the lines' rated pressure reported as beyond the model's validity."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dathc.simulation.impact import ARRIVAL, impacts
from dathc.simulation.plausibility import PlausibilityLimits, check


def test_an_arrival_at_each_stop_by_hand() -> None:
    """Stage 1 rests at 0 then runs out at 0.2 m/s to its 0.9 m stroke; stage 2 rides seated in it, then
    runs back in at 1.5 m/s (stage 1 at rest) to its retracted stop. Masses 300 and 200 kg, 8e4 kg
    reflected onto stage 2 (its own included)."""
    t = np.arange(0.0, 12.0, 0.01)
    x1 = np.clip(0.2 * (t - 1.0), 0.0, 0.9)
    v1 = np.where((t > 1.0) & (x1 < 0.9), 0.2, 0.0)
    rel = np.where(t < 7.0, 0.0, np.where(t < 8.0, 1.5 * (t - 7.0), np.clip(1.5 - 1.5 * (t - 8.0), 0.0, None)))
    vrel = np.where((t >= 8.0) & (rel > 0.0), -1.5, np.where((t >= 7.0) & (t < 8.0), 1.5, 0.0))
    m_eff = np.full_like(t, 8e4)
    first, second = impacts(t, [x1, x1 + rel], [v1, v1 + vrel], (0.9, 1.5), (300.0, 200.0), m_eff)
    assert first.end == "extended" and first.speed == pytest.approx(0.2) and first.time == pytest.approx(5.5, abs=0.02)
    assert first.energy == pytest.approx(0.5 * (300.0 + 8e4) * 0.2**2)  # stage 1 and everything inside it
    assert second.end == "retracted" and second.time == pytest.approx(9.0, abs=0.02)  # a tie: the retracted stop
    assert second.speed == pytest.approx(1.5)
    assert second.energy == pytest.approx(0.5 * 8e4 * 1.5**2)  # 90 kJ, in the barrel's frame
    assert ARRIVAL < 0.01 * 0.2  # one sample's travel at 0.2 m/s passes the arrival band


def test_no_arrival_no_impact() -> None:
    t = np.linspace(0.0, 1.0, 101)
    x = 0.4 + 0.1 * t
    (imp,) = impacts(t, [x], [np.full_like(t, 0.1)], (0.9,), (300.0,), np.full_like(t, 1e3))
    assert (imp.speed, imp.energy, imp.time, imp.end) == (0.0, 0.0, None, "")


def test_a_runaways_peak_is_the_impact_energy_in_the_oil() -> None:
    """Case 3 / F1 runs away: stage 2 meets its retracted stop in stage 1 at about 1.5 m/s, and the cap-side
    oil (volume V at p0) takes the energy E the summary reports: its peak is sqrt(p0^2 + 2 E beta / V)
    within 10 %. E, V and p0 are read from the run at the impact; the peak is the run's own."""
    from dathc.paper import run, system

    sp = system(3, "F1")
    res = run(3, "F1", t_end=63.0)
    s, d = res.summary, res.data
    speed, energy = s["impact_speeds"][1], s["impact_energies"][1]
    assert speed > 1.0 and energy > 1e4
    rel = d["x2"] - d["x1"]
    near = np.abs(rel) < ARRIVAL
    arrivals = np.flatnonzero(near[1:] & ~near[:-1]) + 1
    i = int(arrivals[np.argmax(np.abs((d["v2"] - d["v1"])[arrivals - 1]))])  # the hardest arrival
    a = sp.cylinder.stage_areas
    V = sp.cylinder.V10 + d["x1"][i] * a.bore[0] + rel[i] * a.bore[1]
    p0 = float(d["p1"][i - 1])
    expected = math.sqrt(p0**2 + 2.0 * energy * sp.fluid.beta / V)
    assert s["peak_pressures"]["p1"] == pytest.approx(expected, rel=0.10)
    assert s["rated_pressure"] == 34.5e6 and s["beyond_rating"] is True
    assert "beyond the model's validity: a hose or seal would fail first" in s["warnings"][0]


LIM = PlausibilityLimits(valve_setting=21e6, strokes=(0.911, 0.848), phi_max=math.pi / 2, rated_pressure=34.5e6)


def _calm() -> dict[str, np.ndarray]:
    t = np.linspace(0.0, 10.0, 1001)
    s = np.minimum(t / 5.0, 1.0)
    p = 21.5e6 * s
    return {
        "t": t,
        "x1": 0.911 * s,
        "x2": (0.911 + 0.5) * s,
        "phi": (math.pi / 2) * s,
        **{name: p.copy() for name in ("p_pump", "p_supply", "p_A", "p_B", "p1", "p2")},
    }


def test_a_peak_above_the_rated_pressure_is_beyond_the_model() -> None:
    d = _calm()
    d["p1"][700] = 33e6  # above 1.5x the setting, within the lines' rating: a number still to believe
    (w,) = check(d, LIM)
    assert "beyond the model's validity" not in w
    d["p1"][700] = 69.5e6
    (w,) = check(d, LIM)
    assert w.endswith("above the lines' rated 34.5 MPa: beyond the model's validity: a hose or seal would fail first")
