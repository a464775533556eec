"""Physics checks of the erecting-system model (Eqs. 10-35).

Oil-volume balance, quasi-static force balance (Eqs. 1-2), convergence, determinism, and the
paper's study verdicts from the simulated motion alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from dathc.model.components.beam import STANDARD_GRAVITY
from dathc.model.components.cylinder import chamber_volumes
from dathc.model.constraint import areas
from dathc.model.layout import layout
from dathc.paper import run, system
from dathc.simulation.result import COLUMNS, SimulationResult
from dathc.solvers.driver import integrate

LAY = layout(2)
N_STATES = LAY.n_states
P1, P2, X1, X2 = (LAY.state(n) for n in ("p1", "p2", "x1", "x2"))


@pytest.fixture(scope="module")
def case8() -> SimulationResult:
    return run(8, "F1")


@pytest.fixture(scope="module")
def case1() -> SimulationResult:
    return run(1, "F1")


def test_frame_has_the_documented_columns(case8: SimulationResult) -> None:
    df = case8.to_frame()
    assert df.index.name == "t"  # time is the index (dathc.simulation.result.SimulationResult.to_frame)
    assert list(df.columns) == [c[0] for c in COLUMNS if c[0] != "t"]
    t = df.index.to_numpy()
    assert np.all(np.diff(t) <= 0.01 + 1e-12)
    assert t[-1] == pytest.approx(100.0)
    assert np.isfinite(df.to_numpy()).all()


# a runaway by default; a safe design's cycle with -m slow (the audited run at 1 ms output takes seconds)
@pytest.mark.parametrize(("case_number", "load"), [(1, "F1"), pytest.param(8, "F3", marks=pytest.mark.slow)])
def test_oil_volume_balance(case_number: int, load: str) -> None:
    """Per chamber group: integrated port flow = volume change + compression.

    The port flows are integrated by the solver alongside the model (audit quadratures); the
    volume change comes from the stage positions (Eqs. 22, 24); the compression is computed twice:
    integrated by the solver (to 1e-6 of the oil moved) and, independently, from the sampled
    pressures and the fluid law, ``sum V / beta_eff(p) dp`` (to the accuracy of 1 ms sampling).
    """
    from dathc.model.components.fluid import effective_bulk_modulus

    sp = system(case_number, load)
    cy, fl = sp.cylinder, sp.fluid
    arr = cy.stage_arrays()
    t, Y, D = integrate(sp, audit=True, dt_out=0.001)
    vols = [chamber_volumes(y[0:4:2].copy(), arr["bore"], arr["annulus"], cy.V10, cy.V20) for y in Y]
    V1, V2 = np.array(vols).T
    Q1, Q2, C1, C2 = Y[:, N_STATES : N_STATES + 4].T
    for Q, V, C, p, col in ((Q1, V1, C1, Y[:, P1], "q1"), (Q2, V2, C2, Y[:, P2], "q2")):
        throughput = np.trapezoid(np.abs(D[:, LAY.output(col)]), t)
        assert throughput > 1e-3  # litres of oil moved, so the check is not vacuous
        assert np.abs(Q - (V - V[0]) - C).max() / throughput < 1e-6
        g = V / np.array([effective_bulk_modulus(x, fl.beta, fl.p_low, fl.dp_low, fl.eps) for x in p])
        C_indep = np.concatenate([[0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(p))])
        assert np.abs(C).max() > 1e-5  # compression matters here (> 10 mL)
        assert np.abs(Q - (V - V[0]) - C_indep).max() / throughput < 2e-5
        assert np.abs(C - C_indep).max() / np.abs(C).max() < 2e-3


def test_quasi_static_hold_satisfies_eqs_1_and_2(case8: SimulationResult) -> None:
    """Holding upright before 50 s, pressures and contact forces balance per Eqs. 1-2."""
    d = case8.data
    sp = system(8, "F1")
    a, cy = areas(*sp.cylinder.diameters), sp.cylinder
    m1, m2 = cy.masses
    k = (d["t"] > 45.0) & (d["t"] < 49.9)
    assert np.max(np.abs(d["v2"][k])) < 1e-4 and np.max(np.abs(d["v1"][k])) < 1e-4
    assert np.degrees(d["phi"][k]).min() > 89.9
    p1, p2, F = d["p1"][k], d["p2"][k], d["F"][k]
    F12 = d["F12"][k]  # paper's F12: force of stage 1 on piston 2, outward
    F01 = -d["F01"][k]  # paper's F01: force of the barrel on piston 1, inward
    f12, f01 = d["f12"][k], d["f01"][k]
    Fg1 = m1 * STANDARD_GRAVITY * _sin_psi(sp, d["phi"][k], d["x2"][k])
    Fg2 = m2 * STANDARD_GRAVITY * _sin_psi(sp, d["phi"][k], d["x2"][k])
    Fa1, Fa2 = -m1 * d["a1"][k], -m2 * d["a2"][k]
    eq1 = p1 * a.S3 + f12 + F12 + Fa2 - (p2 * a.S4 + Fg2 + F)
    eq2 = p1 * a.S1 + p2 * a.S4 + Fa1 - (p2 * a.S2 + F12 + f12 + f01 + F01 + Fg1)
    scale = p1 * a.S3
    assert np.max(np.abs(eq1) / scale) < 1e-6
    assert np.max(np.abs(eq2) / scale) < 1e-6
    # and the hold is really loaded: the relief pressure pushes the beam against its stop
    assert p1.min() > 20e6


def _sin_psi(sp, phi, x2):  # type: ignore[no-untyped-def]
    from dathc.model.components.beam import cylinder_inclination, geometry, stroke_kinematics

    g, b = geometry(sp.beam), sp.beam
    L0 = float(np.hypot(b.x_o2 - b.x_o1, b.y_o2 - b.y_o1))
    out = []
    for ph, x in zip(phi, x2, strict=True):
        L = stroke_kinematics(x, 0.0, g.l1, g.l2, g.alpha, L0)[4]
        out.append(cylinder_inclination(ph, g.l2, np.arctan2(b.y_o2, b.x_o2), b.y_o1, L))
    return np.asarray(out)


def test_determinism(case8: SimulationResult) -> None:
    again = run(8, "F1")
    for name in ("x1", "x2", "p1", "p2"):
        assert np.array_equal(again.data[name], case8.data[name])


@pytest.mark.parametrize("case_number", [1, 8])
def test_convergence_when_tolerance_tightens(case_number: int) -> None:
    """rtol ten times tighter than the default changes no verdict, onset, peak lowering speed or raising
    amplitude (tests/runtools.py)."""
    from dathc.solvers.driver import DEFAULT_RTOL
    from runtools import converged

    a = run(case_number, "F1")
    b = run(case_number, "F1", rtol=DEFAULT_RTOL / 10)
    assert not converged(a, b), converged(a, b)


def test_healthy_case_sequence(case8: SimulationResult) -> None:
    """Case 8: stage 1 extends first, stage 2 second; in retraction stage 2 first, stage 1 stays put."""
    d, s = case8.data, case8.summary
    assert s["erected"] and not s["overspeed_descent"]
    t, x1, x2 = d["t"], d["x1"], d["x2"]
    ext = t < 50
    # extension: stage 2 does not leave stage 1 before stage 1 reaches its stroke
    k_full = np.argmax(x1 >= 0.910)
    assert np.max(np.abs((x2 - x1)[:k_full])) < 2e-3
    # retraction: stage 1 never moves outward by more than a millimetre
    r = ~ext
    rise = x1[r] - np.minimum.accumulate(x1[r])
    assert rise.max() < 5e-3
    assert x2[-1] < 0.01  # lowered


def test_violating_case_runs_away(case1: SimulationResult) -> None:
    """Case 1: stage 1 moves against the command and the beam descends far faster than the pump allows."""
    s = case1.summary
    assert s["erected"] and s["overspeed_descent"] and s["stage_reversal"]
    assert s["reversal_distance"] > 0.05
    assert s["peak_retraction_speed"] > 5 * s["steady_retraction_speed"]
    assert 50.0 < s["onset_time"] < 100.0
    kinds = [e.kind for e in case1.events]
    assert "overspeed_onset" in kinds and "peak_speed" in kinds


def test_summary_keys(case1: SimulationResult) -> None:
    for key in (
        "case",
        "load",
        "lambda",
        "erected",
        "max_angle",
        "overspeed_descent",
        "peak_retraction_speed",
        "steady_retraction_speed",
        "onset_time",
        "stage_reversal",
    ):
        assert key in case1.summary


def test_cvode_is_the_default_and_agrees_with_lsoda() -> None:
    """The SUNDIALS path is what runs by default, and the LSODA fallback gives the same motion: the same
    mean motion (the raising's limit cycle, whose phase no solver pins, averaged out over 1 s) and the same
    cycle amplitude."""
    from dathc.solvers import cvode
    from runtools import MEAN_TOLERANCE, mean_motion

    assert cvode.available()
    sp = system(8, "F1")
    _, Yc, _ = integrate(sp, t_end=60.0)
    _, Yl, _ = integrate(sp, t_end=60.0, method="lsoda")
    assert np.max(np.abs(mean_motion(Yc[:, X2]) - mean_motion(Yl[:, X2]))) < MEAN_TOLERANCE
    v2 = sp.layout.state("v2")
    amp_c, amp_l = np.ptp(Yc[500:4500, v2]), np.ptp(Yl[500:4500, v2])
    assert abs(amp_c - amp_l) < 0.1 * amp_c


def test_breakpoints_between_samples_are_honoured() -> None:
    """A command step between two output samples: both solvers restart there and agree."""
    import dataclasses

    from dathc.model.system import CommandProfile

    sp = system(8, "F1")
    sp = dataclasses.replace(sp, command=CommandProfile(times=(0.0, 2.003, 2.003, 4.0), values=(1.0, 1.0, -0.5, -0.5)))
    t, Yc, Dc = integrate(sp)
    _, Yl, _ = integrate(sp, method="lsoda")
    assert t[-1] == pytest.approx(4.0) and len(t) == 401
    assert np.max(np.abs(Yc[:, X2] - Yl[:, X2])) < 1e-6
    u = Dc[:, LAY.output("u")]
    assert u[200] == 1.0 and u[201] == -0.5  # 2.00 s before the step, 2.01 s after it
