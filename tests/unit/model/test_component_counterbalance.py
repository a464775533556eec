"""dathc.model.components.counterbalance: main-stage opening (Eq. 18), its lag, and the valve flow (Eqs. 15-16, 19).

Table 1: p_mk = 21 MPa, pilot ratio kappa = 3, pilot differential for maximum opening 0.7 MPa
(entering Eq. 18 as p_mmax - p_mk = kappa * 0.7 MPa = 2.1 MPa, docs/model.md), 60 L/min at maximum
opening (rated at an assumed 1 MPa: K_m = 1e-3 / 1e3 = 1e-6 m^3/(s Pa^0.5)), check stage cracking at
0.17 MPa with 450 L/(min MPa) = 7.5e-9 m^3/(s Pa).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dathc.errors import DesignError
from dathc.model.components.counterbalance import CounterbalanceParameters, opening_rate, static_opening, valve_flow

# abs=0 in pytest.approx: flow coefficients are ~1e-9 and leakage ~1e-12, where pytest's default absolute
# tolerance (1e-12) would hide a wrong value.

LPM = 1e-3 / 60.0
P_MK, KAPPA = 21e6, 3.0
DP_OPEN = 3.0 * 0.7e6  # p_mmax - p_mk
P_MMAX = P_MK + DP_OPEN  # 23.1 MPa
K_M = 60 * LPM / math.sqrt(1e6)  # 1e-6
P_TR, P_CK, K_C = 0.05e6, 0.17e6, 450 * LPM / 1e6  # 7.5e-9


def chi(p_c: float, p_pilot: float) -> float:
    return static_opening(p_c, p_pilot, P_MK, DP_OPEN, KAPPA)


def q(chi_m: float, p_v: float, p_c: float) -> float:
    return valve_flow(chi_m, p_v, p_c, K_M, P_TR, P_CK, K_C)


def test_table1_defaults() -> None:
    c = CounterbalanceParameters()
    assert (c.p_mk, c.kappa, c.p_ck) == (21e6, 3.0, 0.17e6)
    assert c.dp_open == pytest.approx(2.1e6, rel=1e-12, abs=0)
    assert c.q_main / LPM == pytest.approx(60.0, rel=1e-12, abs=0)
    assert c.k_c == pytest.approx(7.5e-9, rel=1e-12, abs=0)
    assert c.K_m == pytest.approx(1e-6, rel=1e-12, abs=0)
    assert (c.tau_m, c.tau_lag, c.V_line, c.p_tr) == (0.02, 1.0, 1e-3, 0.05e6)
    assert (c.d_x, c.V_x) == (0.5e-3, 0.5e-6)


def _eq18(p_1: float, p_B: float) -> float:
    """Eq. 18 as printed, with p_mmax = 23.1 MPa, clipped to [0, 1]."""
    return min(1.0, max(0.0, (p_1 + p_B * KAPPA - P_MK) / (P_MMAX - P_MK)))


@pytest.mark.parametrize(
    ("p_1", "p_B", "expected"),
    [
        (21e6, 0.0, 0.0),  # load pressure at the setting p_mk, no pilot: cracking, (21 - 21) / 2.1 = 0
        (23.1e6, 0.0, 1.0),  # at p_mmax: (23.1 - 21) / 2.1 = 1
        (21.7e6, 0.0, 1.0 / 3.0),  # 0.7 MPa above the setting: 0.7 / 2.1
        (15e6, 2.0e6, 0.0),  # piloted: 15 + 3 * 2 - 21 = 0, cracking pilot (21 - 15) / 3 = 2 MPa
        (15e6, 2.35e6, 0.5),  # 15 + 7.05 - 21 = 1.05 -> 1.05 / 2.1 = 0.5
        (15e6, 2.7e6, 1.0),  # pilot 0.7 MPa above its cracking value (Table 1): 15 + 8.1 - 21 = 2.1 -> 1
        (0.0, 7.7e6, 1.0),  # no load pressure: cracking pilot 7 MPa, full at 7.7 MPa
        (0.0, 7.35e6, 0.5),  # 22.05 - 21 = 1.05 -> 0.5
    ],
)
def test_eq18_opening(p_1: float, p_B: float, expected: float) -> None:
    assert chi(p_1, p_B) == pytest.approx(expected, abs=1e-12)
    assert chi(p_1, p_B) == pytest.approx(_eq18(p_1, p_B), abs=1e-12)


@pytest.mark.parametrize(("p_1", "p_B"), [(20e6, 0.0), (15e6, 1.9e6), (0.0, 0.0), (-0.09e6, -0.09e6)])
def test_eq18_closed_below_cracking(p_1: float, p_B: float) -> None:
    assert chi(p_1, p_B) == 0.0


@pytest.mark.parametrize(("p_1", "p_B"), [(30e6, 0.0), (15e6, 5e6), (21e6, 21e6)])
def test_eq18_saturates_at_full_opening(p_1: float, p_B: float) -> None:
    assert chi(p_1, p_B) == 1.0


def test_eq18_is_continuous_at_both_corners() -> None:
    # across a corner only the ramp side moves: a change of h / 2.1 MPa, no jump
    h = 1.0  # [Pa]
    for p_c in (P_MK, P_MMAX):
        assert abs(chi(p_c + h, 0.0) - chi(p_c - h, 0.0)) == pytest.approx(h / 2.1e6, rel=1e-6, abs=0)


def test_opening_lag() -> None:
    # d chi/dt = (chi_static - chi) / tau_m: static 0.5 (p_1 = 15 MPa, p_B = 2.35 MPa), chi = 0.2, tau 1 s -> 0.3 1/s
    assert opening_rate(0.2, 15e6, 2.35e6, P_MK, DP_OPEN, KAPPA, 1.0) == pytest.approx(0.3, rel=1e-9, abs=0)
    assert opening_rate(0.2, 15e6, 2.35e6, P_MK, DP_OPEN, KAPPA, 0.1) == pytest.approx(3.0, rel=1e-9, abs=0)
    assert opening_rate(0.5, 15e6, 2.35e6, P_MK, DP_OPEN, KAPPA, 1.0) == pytest.approx(0.0, abs=1e-12)
    # closing: no pilot, load below the setting, chi = 1 -> -1 1/s
    assert opening_rate(1.0, 10e6, 0.0, P_MK, DP_OPEN, KAPPA, 1.0) == -1.0


@pytest.mark.parametrize(
    ("chi_m", "p_v", "p_c", "expected"),
    [
        (1.0, 10e6, 11e6, -1e-6 * 1000.0),  # full opening, 1 MPa from cylinder to port: -60 L/min
        (0.5, 5e6, 9e6, -0.5 * 1e-6 * 2000.0),  # half opening, 4 MPa: -1e-3 m^3/s (-60 L/min)
        (0.25, 0.0, 16e6, -0.25 * 1e-6 * 4000.0),  # quarter opening, 16 MPa to a tank-pressure port: -1e-3
    ],
)
def test_main_stage_flow_lowering(chi_m: float, p_v: float, p_c: float, expected: float) -> None:
    # Eq. 16 (the check stage is shut against reverse pressure)
    assert q(chi_m, p_v, p_c) == pytest.approx(expected, rel=1e-12, abs=0)


def test_main_stage_literal() -> None:
    assert q(1.0, 10e6, 11e6) / LPM == pytest.approx(-60.0, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("dp", "expected"),
    [
        (0.37e6, 7.5e-9 * 0.2e6),  # 0.2 MPa above cracking: 1.5e-3 m^3/s = 90 L/min
        (0.32e6, 7.5e-9 * 0.15e6),  # the pump's 67.5 L/min = 1.125e-3 m^3/s passes at 0.32 MPa
        (0.17e6 + 1.0, 7.5e-9),  # continuous from zero at cracking
    ],
)
def test_check_stage_free_flow(dp: float, expected: float) -> None:
    # main stage shut (chi = 0): only the check stage, linear in dp - p_ck
    assert q(0.0, 10e6 + dp, 10e6) == pytest.approx(expected, rel=1e-6, abs=0)


def test_check_stage_literals() -> None:
    assert q(0.0, 10.37e6, 10e6) / LPM == pytest.approx(90.0, rel=1e-9, abs=0)
    assert q(0.0, 10.32e6, 10e6) / LPM == pytest.approx(67.5, rel=1e-9, abs=0)


@pytest.mark.parametrize("dp", [0.1e6, 0.17e6, 0.0, -1e6, -21e6])
def test_shut_valve_holds_the_load(dp: float) -> None:
    # chi = 0 and dp at or below the check's cracking pressure: no flow in either direction (no leakage modelled)
    assert q(0.0, 10e6 + dp, 10e6) == 0.0


def test_both_stages_in_parallel() -> None:
    # chi = 1, dp = +1 MPa: q_m = 1e-6 * 1000 = 1e-3, q_c = 7.5e-9 * (1e6 - 0.17e6) = 6.225e-3 -> 7.225e-3 m^3/s
    assert q(1.0, 11e6, 10e6) == pytest.approx(1e-3 + 7.5e-9 * 0.83e6, rel=1e-12, abs=0)
    assert q(1.0, 11e6, 10e6) == pytest.approx(7.225e-3, rel=1e-12, abs=0)


def test_opening_is_clipped() -> None:
    assert q(1.5, 10e6, 11e6) == q(1.0, 10e6, 11e6)
    assert q(-0.3, 10e6, 11e6) == 0.0


def test_main_stage_regularised_near_zero_drop() -> None:
    # chi = 1, 10 kPa reverse drop: -K_m * 223.6068 * 0.2 * 4.96 / 4 = -1e-6 * 55.4545 = -5.54545e-5 m^3/s
    assert q(1.0, 10e6, 10.01e6) == pytest.approx(-1e-6 * math.sqrt(5e4) * 0.2 * 4.96 / 4, rel=1e-12, abs=0)
    # continuous through dp = 0 (the check stage is still shut there): slope K_m * 5 / (4 sqrt(p_tr))
    h = 10.0
    slope = (q(1.0, 10e6 + h, 10e6) - q(1.0, 10e6 - h, 10e6)) / (2 * h)
    assert slope == pytest.approx(1e-6 * 5 / (4 * math.sqrt(5e4)), rel=1e-6, abs=0)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"p_mk": 0.0}, r"^counterbalance\.p_mk = 0 must be greater than zero$"),
        ({"dp_open": -2.1e6}, r"^counterbalance\.dp_open = -2\.1e\+06 must be greater than zero$"),
        ({"kappa": 0.0}, r"^counterbalance\.kappa = 0 must be greater than zero$"),
        ({"k_c": math.inf}, r"^counterbalance\.k_c = inf must be finite$"),
        ({"tau_m": 0.0}, r"^counterbalance\.tau_m = 0 must be greater than zero$"),
        ({"q_main": math.nan}, r"^counterbalance\.q_main = nan must be finite$"),
    ],
)
def test_validation_names_the_field(kw: dict[str, float], match: str) -> None:
    with pytest.raises(DesignError, match=match) as info:
        CounterbalanceParameters(**kw)
    assert "\n" not in str(info.value)


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        CounterbalanceParameters().kappa = 1.0  # type: ignore[misc]


def test_step_response_of_the_opening_is_the_hand_calculated_lag() -> None:
    """A pilot step from 0 to 2.35 MPa at p_1 = 15 MPa (static opening 0.5): Eq. 18 through its lag gives
    chi(t) = 0.5 (1 - exp(-t / tau_m)); 0.316 at t = tau_m, 0.475 at 3 tau_m (integrated with scipy)."""
    from scipy.integrate import solve_ivp

    tau = CounterbalanceParameters().tau_m
    sol = solve_ivp(
        lambda t, y: [opening_rate(y[0], 15e6, 2.35e6, P_MK, DP_OPEN, KAPPA, tau)],
        (0.0, 3 * tau), [0.0], t_eval=[tau, 3 * tau], rtol=1e-10, atol=1e-12,
    )  # fmt: skip
    assert sol.y[0] == pytest.approx([0.5 * (1 - math.exp(-1)), 0.5 * (1 - math.exp(-3))], rel=1e-7)


def test_relief_function_holds_a_slowly_pushed_blocked_cylinder_at_the_setting() -> None:
    """The relief function, quasi-statically: a blocked cap chamber (1 L of oil, beta = 1.5 GPa, no pilot,
    port at tank) pushed by the load at 0.2 L/min. The valve opens on the load pressure alone (Eq. 18 with
    p_B = 0) and holds p_1 where it passes the flow: p_1 = p_mk + dp_open chi with
    chi = q / (K_m sqrt(p_1)), by hand 21.0016 MPa; the simulated pressure settles there and never
    passes the setting by more than the lag's overshoot, tau_m times the rate of rise (here 5 MPa/s)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    beta, V, q_in = 1.5e9, 1e-3, 0.2 * LPM
    tau = CounterbalanceParameters().tau_m

    def rhs(t: float, y: list[float]) -> list[float]:
        p, c = y
        out = -q(c, 0.0, p)  # flow out of the chamber to the port
        return [beta / V * (q_in - out), opening_rate(c, p, 0.0, P_MK, DP_OPEN, KAPPA, tau)]

    sol = solve_ivp(rhs, (0.0, 60.0), [20e6, 0.0], method="LSODA", rtol=1e-9, atol=[1.0, 1e-12], max_step=0.01)
    hand = brentq(lambda p: p - P_MK - DP_OPEN * q_in / (K_M * math.sqrt(p)), P_MK, P_MMAX)
    assert hand == pytest.approx(21.0016e6, rel=1e-5)
    assert sol.y[0, -1] == pytest.approx(hand, rel=1e-4)
    rise = beta / V * q_in  # [Pa/s] while the valve is shut
    assert sol.y[0].max() < P_MK + 1.2 * tau * rise


# the valve as built (issue 20): pilot chamber behind its restrictor, poppet on Eq. 18 --------------------


def test_the_pilot_time_constant_by_hand() -> None:
    """tau_p = V_x / q_x(dp_span): 0.5 mL through a 0.5 mm orifice (C_d 0.61, 870 kg/m^3) at 0.7 MPa.
    q_x = 0.61 * pi/4 * (0.5e-3)^2 * sqrt(2 * 0.7e6 / 870) = 1.1977e-7 * 40.114 = 4.805e-6 m^3/s,
    tau_p = 0.5e-6 / 4.805e-6 = 0.1041 s."""
    c = CounterbalanceParameters()
    assert c.tau_p == pytest.approx(0.1041, rel=1e-3)
    # a larger restrictor is faster with the square of its diameter, a larger pilot volume slower
    assert dataclasses.replace(c, d_x=1e-3).tau_p == pytest.approx(c.tau_p / 4, rel=1e-12)
    assert dataclasses.replace(c, V_x=1e-6).tau_p == pytest.approx(2 * c.tau_p, rel=1e-12)


def _block(valve: CounterbalanceParameters | None = None) -> tuple[int, np.ndarray]:
    from dathc.model.components import load_holding as lh

    kind, block = lh.pack(valve or CounterbalanceParameters())
    return kind, np.array(block)


def _valve(t_end: float, p_c: float, p_pilot: float, t_eval: list[float]) -> np.ndarray:
    """The packed valve's pilot chamber and poppet (dathc.model.components.load_holding) from rest at tank
    pressure under a step of the load pressure ``p_c`` and the pilot line ``p_pilot`` at t = 0."""
    from scipy.integrate import solve_ivp

    from dathc.model.components import load_holding as lh

    kind, blk = _block()

    def rhs(t: float, y: list[float]) -> list[float]:
        p_x, c = y
        return [lh.pilot_rate(kind, p_x, p_pilot, blk), lh.opening_rate(kind, 0, c, p_c, 0.0, p_pilot, p_x, blk)]

    sol = solve_ivp(rhs, (0.0, t_end), [0.0, 0.0], t_eval=t_eval, rtol=1e-10, atol=[1e-3, 1e-12], method="LSODA")
    return sol.y


def test_step_response_of_the_pilot_path_is_the_hand_calculated_cascade() -> None:
    """Load pressure at the setting (21 MPa), the pilot line stepped to 0.35 MPa: the chamber follows,
    p_x = 0.35 MPa (1 - exp(-t/tau_p)); Eq. 18 on it asks chi* = 3 p_x / 2.1 MPa = 0.5 (1 - exp(-t/tau_p));
    the poppet follows that with tau_m: chi = 0.5 [1 - (tau_p e^(-t/tau_p) - tau_m e^(-t/tau_m)) / (tau_p - tau_m)]."""
    c = CounterbalanceParameters()
    tp, tm = c.tau_p, c.tau_m
    times = [0.02, 0.1, 0.3]
    p_x, chi_m = _valve(0.3, 21e6, 0.35e6, times)
    for t, px, ch in zip(times, p_x, chi_m, strict=True):
        assert px == pytest.approx(0.35e6 * (1 - math.exp(-t / tp)), rel=1e-6)
        hand = 0.5 * (1 - (tp * math.exp(-t / tp) - tm * math.exp(-t / tm)) / (tp - tm))
        assert ch == pytest.approx(hand, rel=1e-5)
    assert chi_m[0] < 0.05 < 0.35 < chi_m[2]  # the pilot path is damped: 20 ms opens it by under a tenth


def test_step_response_of_the_load_path_is_the_poppets_lag() -> None:
    """No pilot, the load pressure stepped to 21.7 MPa (0.7 MPa above the setting): chi* = 0.7 / 2.1 = 1/3 at
    once (the load pressure is not filtered), chi = (1 - exp(-t / tau_m)) / 3: 0.2107 at 20 ms, 0.3167 at 60 ms."""
    tm = CounterbalanceParameters().tau_m
    _, chi_m = _valve(0.06, 21.7e6, 0.0, [tm, 3 * tm])
    assert chi_m == pytest.approx([(1 - math.exp(-1)) / 3, (1 - math.exp(-3)) / 3], rel=1e-6)


def test_relief_function_holds_a_fast_pushed_blocked_port_within_50_ms() -> None:
    """A blocked load port (1 L of oil, beta 1.2 GPa, no pilot, valve port at tank) pushed by the load at
    30 L/min: the pressure rises at 600 MPa/s through the setting. The poppet opens on the load pressure
    within tens of milliseconds and holds p where it passes the flow, p = p_mk + dp_open q / q_max with
    q_max = K_m sqrt(p) the flow at full opening (by hand 21.228 MPa). The relief acts within the poppet's lag:
    the pressure overshoots the hand value (by 7 %: the rise during a few milliseconds of the lag) but never
    reaches p_mmax = 23.1 MPa, the pressure of full opening, swings once below
    it as the poppet overshoots open, and from 50 ms after crossing the setting stays within 5 % of it
    (2.7 % at 50 ms), within 0.5 % from 200 ms."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    from dathc.model.components import load_holding as lh

    kind, blk = _block()
    beta, V, q_in = 1.2e9, 1e-3, 30 * LPM

    def rhs(t: float, y: list[float]) -> list[float]:
        p, p_x, c = y
        out = -lh.valve_flow(c, 0.0, p, blk)  # out of the port to the valve's tank side
        return [
            beta / V * (q_in - out),
            lh.pilot_rate(kind, p_x, 0.0, blk),
            lh.opening_rate(kind, 0, c, p, 0.0, 0.0, p_x, blk),
        ]

    sol = solve_ivp(rhs, (0.0, 0.3), [20e6, 0.0, 0.0], method="LSODA", rtol=1e-9, atol=[1.0, 1.0, 1e-12], max_step=1e-3)
    hand = brentq(lambda p: p - P_MK - DP_OPEN * q_in / (K_M * math.sqrt(p)), P_MK, P_MMAX)
    assert hand == pytest.approx(21.228e6, rel=1e-4)
    t, p = sol.t, sol.y[0]
    crossed = t[np.argmax(p > P_MK)]
    assert crossed < 0.005  # a fast rise: 1 MPa at 600 MPa/s
    assert hand < p.max() < P_MMAX
    assert np.all(np.abs(p[t > crossed + 0.05] - hand) < 0.05 * hand)
    assert np.all(np.abs(p[t > 0.2] - hand) < 0.005 * hand)
