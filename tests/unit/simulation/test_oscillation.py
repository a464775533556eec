"""The oscillation detector (simulation/oscillation.py) on synthetic speeds of known amplitude and frequency."""

from __future__ import annotations

import math

import numpy as np
import pytest

from dathc.simulation.oscillation import cause, detect_oscillation

DT = 0.01


def _series(t_end: float = 40.0):  # type: ignore[no-untyped-def]
    t = np.arange(0.0, t_end + DT / 2, DT)
    phi = np.radians(90.0) * t / t_end
    u = np.ones_like(t)
    return t, phi, u


def test_a_sustained_sine_is_found_with_its_amplitude_frequency_and_interval() -> None:
    t, phi, u = _series()
    on = (t >= 10.0) & (t <= 30.0)
    speed = 0.03 + 0.2e-3 * t + np.where(on, 0.033 * np.sin(2 * math.pi * 4.7 * t), 0.0)  # +-33 mm/s
    (o,) = detect_oscillation(t, speed, phi, u)
    assert o.phase == "raising"
    assert o.amplitude == pytest.approx(0.033, rel=0.05)
    assert o.frequency == pytest.approx(4.7, abs=0.05)
    assert o.t_start == pytest.approx(10.0, abs=1.0) and o.t_end == pytest.approx(30.0, abs=1.0)
    assert math.degrees(o.phi_start) == pytest.approx(22.5, abs=2.5)


def test_decaying_ringing_small_ripple_and_a_speed_step_are_not_oscillation() -> None:
    t, phi, u = _series()
    ring = np.where(t >= 10.0, 0.07 * np.exp(-1.7 * (t - 10.0)) * np.sin(2 * math.pi * 3.8 * (t - 10.0)), 0.0)
    ripple = 1e-3 * np.sin(2 * math.pi * 6.0 * t)  # +-1 mm/s: below the threshold
    step = np.where(t >= 25.0, 0.06, 0.03)  # a stage change
    assert detect_oscillation(t, 0.03 + ring + ripple + step, phi, u) == []


def test_the_phase_follows_the_command_and_a_window_never_straddles_it() -> None:
    t, phi, _ = _series()
    u = np.where(t < 20.0, 1.0, -0.2)
    speed = np.where(t < 20.0, 0.03, -0.02) + 0.01 * np.sin(2 * math.pi * 2.0 * t)
    found = detect_oscillation(t, speed, phi, u)
    assert [o.phase for o in found] == ["raising", "lowering"]
    assert found[0].t_end < 20.0 <= found[1].t_start


def test_the_cause_names_the_outlet_valve_and_the_load() -> None:
    valve = "counterbalance valve"
    assert cause("raising", 1e5, 5e6, 0.0, valve) == "the rod-side counterbalance valve meters a resistive load"
    assert cause("lowering", 1e5, 0.0, 8e6, valve) == "the cap-side counterbalance valve meters an overrunning load"
    assert cause("raising", 1e5, 0.1e6, 0.0, valve) == ""  # the outlet passes freely: nothing meters


@pytest.mark.parametrize(("fc", "fs"), [(0.3, 100.0), (0.3, 1000.0), (2.0, 50.0)])
def test_the_high_pass_is_scipys_butterworth_filtfilt(fc: float, fs: float) -> None:
    from scipy import signal

    from dathc.simulation.oscillation import butter2_highpass, hann, highpass

    b, a = butter2_highpass(fc, fs)
    bs, as_ = signal.butter(2, fc, btype="highpass", fs=fs)
    np.testing.assert_allclose(b, bs, rtol=0, atol=1e-14)
    np.testing.assert_allclose(a, as_, rtol=0, atol=1e-14)
    x = np.cumsum(np.random.default_rng(0).normal(size=4000)) + np.sin(np.arange(4000) * 0.3)
    sos = signal.butter(2, fc, btype="highpass", fs=fs, output="sos")
    np.testing.assert_allclose(highpass(x, fc, fs), signal.sosfiltfilt(sos, x), rtol=0, atol=1e-9 * np.ptp(x))
    np.testing.assert_allclose(hann(200), signal.get_window("hann", 200), rtol=0, atol=1e-15)
