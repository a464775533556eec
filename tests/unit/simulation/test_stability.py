"""The linearisation (simulation/stability.py) against the nonlinear model it linearises.

The paper's rig under F1 (case 8) with the counterbalance valve as built (issue 20): its raising's
beam mode grows from about 6 deg to 48 deg (the rod-side valve meters a resistive load); with the
lagged opening (``opening = "lagged"``, the regularisation) it does not oscillate. At a quasi-static
point of the raising, the least-damped mode's eigenvalue ``sigma + i omega`` must match a perturbation
of that point integrated by the nonlinear model: the difference between a run from the point and a run
from the point nudged along the mode's eigenvector, whose successive maxima give the frequency and the
growth rate. Tolerances: frequency 3 %, growth rate 10 % (the beam angle changes by about 1.4 deg over
the 1 s compared, so the mode itself drifts a little).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy import signal

from dathc.paper import system
from dathc.simulation import stability
from dathc.solvers.driver import backend, default_method, integrate, model_problem

T_POINT = 12.2
"""Where the raising's mode is linearised [s]: about 16 deg, inside the self-excited raising."""


@pytest.fixture(scope="module")
def rig():  # type: ignore[no-untyped-def]
    return system(8, "F1")  # the valve as built, the default


def _run_from(model, y0, t_stop, n):  # type: ignore[no-untyped-def]
    m = replace(model, y0=np.asarray(y0, dtype=float), c_data=model.c_data.copy())
    problem = model_problem(m, rtol=1e-10, t_stop=t_stop, n_samples=n)
    t, Y, _ = backend(default_method()).integrate(problem)
    return t, Y


def test_growth_and_frequency_of_the_raising_mode_match_the_nonlinear_run(rig) -> None:  # type: ignore[no-untyped-def]
    model = rig.compiled()
    t, Y, D = integrate(rig, t_end=T_POINT + 1.0)
    xs, _ = stability.stage_slots(model.state_names)
    y = None
    for at in np.arange(4.5, T_POINT + 1e-9, 0.5):  # continued along the raising, as the curve is
        i = int(np.searchsorted(t, at))
        start = Y[i - 50 : i + 51].mean(axis=0)
        seeds = [start] if y is None else [start, np.where(np.isin(np.arange(start.size), xs), start, y)]
        y = next((q for q in (stability.quasi_static(model, float(t[i]), s0) for s0 in seeds) if q is not None), None)
        assert y is not None, at
    J = stability.linearise(model, float(t[i]), y)
    mode = stability.least_damped(J)
    assert mode is not None and mode.damping < 0.0  # the raising's mode grows with the valve as built
    ev, V = np.linalg.eig(J)
    k = int(np.argmin(np.abs(ev - mode.eigenvalue)))
    _, vs = stability.stage_slots(model.state_names)
    vec = np.real(V[:, k] / V[vs[-1], k])  # unit speed of the innermost stage
    span, n = 1.0, 10001
    tb, Yb = _run_from(model, y, span, n)
    _, Yp = _run_from(model, y + 1e-6 * vec, span, n)  # 1 um/s: linear over the span
    d = Yp[:, vs[-1]] - Yb[:, vs[-1]]
    peaks, _ = signal.find_peaks(d)
    assert peaks.size >= 4
    tp, hp = tb[peaks], d[peaks]
    f_run = 1.0 / float(np.mean(np.diff(tp)))
    growth_run = float(np.polyfit(tp, np.log(hp), 1)[0])
    assert f_run == pytest.approx(mode.frequency, rel=0.03)
    assert growth_run == pytest.approx(mode.growth, rel=0.10)


def test_the_curve_spans_both_phases_and_finds_the_raising_unstable(rig) -> None:  # type: ignore[no-untyped-def]
    from dathc.simulation.run import simulate

    res = simulate(rig)
    s = res.summary
    raising = [p for p in s["stability"] if p["phase"] == "raising"]
    lowering = [p for p in s["stability"] if p["phase"] == "lowering"]
    assert len(raising) >= 15 and len(lowering) >= 15
    assert s["least_damping_raising"] < -0.05 < 0.0 < s["least_damping_lowering"]
    assert all(stability.BAND[0] <= p["frequency"] <= stability.BAND[1] for p in s["stability"])
    (osc,) = [o for o in s["oscillations"] if o["phase"] == "raising"]
    assert 4.0 < osc["frequency"] < 8.0 and osc["amplitude"] > 0.02
    assert osc["cause"] == "the rod-side counterbalance valve meters a resistive load"
    assert math.degrees(osc["phi_start"]) < 15.0 < 40.0 < math.degrees(osc["phi_end"])


def test_modes_reads_frequency_and_damping_off_a_known_oscillator() -> None:
    wn, zeta = 2 * math.pi * 5.0, -0.05  # a growing 5 Hz oscillator and a fast real pole
    J = np.array([[0.0, 1.0, 0.0], [-(wn**2), -2 * zeta * wn, 0.0], [0.0, 0.0, -1e4]])
    (m,) = stability.modes(J)
    assert m.damping == pytest.approx(zeta, rel=1e-9)
    assert m.frequency == pytest.approx(5.0 * math.sqrt(1 - zeta**2), rel=1e-9)
    assert m.growth == pytest.approx(-zeta * wn, rel=1e-9)
    fast = np.array([[0.0, 1.0], [-((2 * math.pi * 200.0) ** 2), 0.0]])
    assert stability.least_damped(fast) is None  # 200 Hz: outside the band
    assert stability.modes(np.full((2, 2), np.nan)) == []  # a Jacobian that is not finite has no modes


@pytest.mark.slow  # four runs
def test_the_suggested_fix_removes_the_raising_oscillation_and_keeps_the_lowering_verdict(rig) -> None:  # type: ignore[no-untyped-def]
    from dathc.simulation.run import simulate
    from dathc.simulation.stability_fix import verify_fixes

    base = simulate(rig)
    assert base.summary["oscillation_amplitude"] > 0.02
    fixes = verify_fixes(rig, base, simulate)
    assert [f.change.split(" ")[0] for f in fixes][:2] == ["counterbalance.kappa", "counterbalance.kappa"]
    suggested = [f for f in fixes if f.suggested]
    assert suggested, fixes
    for f in suggested:  # each was run: no raising oscillation, the same lowering verdict
        assert f.amplitude == 0.0 and f.overspeed_descent == base.summary["overspeed_descent"]
    assert all(
        f.amplitude > 0.0 or f.overspeed_descent != base.summary["overspeed_descent"] for f in fixes if not f.suggested
    )


def test_nothing_to_fix_on_a_raising_without_sustained_oscillation() -> None:
    from dathc.simulation.run import simulate
    from dathc.simulation.stability_fix import verify_fixes

    sp = replace(system(8, "F1"), opening="lagged")  # the 1 s lag's regularisation: no oscillation
    res = simulate(sp)
    assert not [o for o in res.summary["oscillations"] if o["phase"] == "raising"]
    assert verify_fixes(sp, res, simulate) == []
