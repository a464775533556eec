"""dathc.model.components.directional_valve: the PDCV's metering edges (Eqs. 13-14) and spool lag.

Table 1: 100 L/min at full opening; assumed rating 1 MPa per edge, so
K_v = (100 / 60000) / sqrt(1e6) = 1.6666667e-6 m^3/(s Pa^0.5). Each edge passes |x_s| K_v sqrt(dp),
regularised below p_tr = 0.05 MPa. Sign convention (module docstring): q_A and q_B are flows OUT of
the ports toward the cylinder, q_P the flow drawn from the supply.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from dathc.errors import DesignError
from dathc.model.components.directional_valve import DirectionalValveParameters, port_flows, spool_rate

# abs=0 in pytest.approx: flow coefficients are ~1e-9 and leakage ~1e-12, where pytest's default absolute
# tolerance (1e-12) would hide a wrong value.

LPM = 1e-3 / 60.0
K_V = 100 / 60000 / 1000  # 1.6666667e-6
P_TR = 0.05e6


def test_defaults_and_edge_coefficient() -> None:
    v = DirectionalValveParameters()
    assert v.q_rated == pytest.approx(100 * LPM) and v.dp_rated == 1e6 and v.tau == 0.05 and v.p_tr == 0.05e6
    assert v.K_v == pytest.approx(K_V, rel=1e-12, abs=0)
    assert v.K_v == pytest.approx(1.6666667e-6, rel=1e-7, abs=0)


def test_full_opening_at_the_rated_drop_passes_the_rated_flow() -> None:
    # x_s = 1, p_s - p_A = 1 MPa: 1.6667e-6 * 1000 = 1.6667e-3 m^3/s = 100 L/min; B -> T at 1 MPa likewise
    q_A, q_B, q_P = port_flows(1.0, 11e6, 10e6, 1e6, 0.0, K_V, P_TR)
    assert q_A / LPM == pytest.approx(100.0, rel=1e-12, abs=0)
    assert q_B / LPM == pytest.approx(-100.0, rel=1e-12, abs=0)  # into port B from the cylinder
    assert q_P == q_A


@pytest.mark.parametrize(
    ("x_s", "p_s", "p_A", "expected_q_A"),
    [
        (0.5, 21e6, 17e6, 0.5 * K_V * 2000.0),  # 4 MPa: 0.5 * 1.6667e-6 * 2000 = 1.6667e-3 m^3/s (100 L/min)
        (0.3, 10e6, 9.75e6, 0.3 * K_V * 500.0),  # 0.25 MPa: 0.3 * 1.6667e-6 * 500 = 2.5e-4 m^3/s (15 L/min)
        (1.0, 21e6, 20e6, K_V * 1000.0),  # 1 MPa: 100 L/min
    ],
)
def test_extend_metering_edge(x_s: float, p_s: float, p_A: float, expected_q_A: float) -> None:
    q_A, _, q_P = port_flows(x_s, p_s, p_A, 0.5e6, 0.0, K_V, P_TR)
    assert q_A == pytest.approx(expected_q_A, rel=1e-12, abs=0)
    assert q_P == q_A


def test_extend_literals() -> None:
    assert port_flows(0.5, 21e6, 17e6, 0.0, 0.0, K_V, P_TR)[0] / LPM == pytest.approx(100.0, rel=1e-12, abs=0)
    assert port_flows(0.3, 10e6, 9.75e6, 0.0, 0.0, K_V, P_TR)[0] / LPM == pytest.approx(15.0, rel=1e-12, abs=0)


def test_extend_return_edge_b_to_tank() -> None:
    # x_s = 0.5, p_B = 2.25 MPa, p_o = 0.25 MPa: dp = 2 MPa, q_B = -0.5 * K_v * sqrt(2e6) = -0.5 * 1.6667e-6 * 1414.2136
    _, q_B, _ = port_flows(0.5, 21e6, 17e6, 2.25e6, 0.25e6, K_V, P_TR)
    assert q_B == pytest.approx(-0.5 * K_V * math.sqrt(2e6), rel=1e-12, abs=0)
    assert q_B == pytest.approx(-1.1785113e-3, rel=1e-7, abs=0)


def test_retract_at_minus_twenty_percent() -> None:
    """x_s = -0.2 (the scenario's retraction): P -> B and A -> T.

    q_B = 0.2 K_v sqrt(21 - 12 MPa) = 0.2 * 1.6667e-6 * 3000 = 1e-3 m^3/s (60 L/min);
    q_A = -0.2 K_v sqrt(4 MPa - 0) = -0.2 * 1.6667e-6 * 2000 = -6.6667e-4 m^3/s (-40 L/min).
    """
    q_A, q_B, q_P = port_flows(-0.2, 21e6, 4e6, 12e6, 0.0, K_V, P_TR)
    assert q_B == pytest.approx(0.2 * K_V * 3000.0, rel=1e-12, abs=0)
    assert q_B / LPM == pytest.approx(60.0, rel=1e-12, abs=0)
    assert q_A / LPM == pytest.approx(-40.0, rel=1e-12, abs=0)
    assert q_P == q_B


def test_paper_sign_of_eqs_13_14() -> None:
    """Eq. 13's q_A = C_d W_v x_d sqrt(|dp_A|) sign(dp_A) is the module's q_A for both spool directions;
    Eq. 14's q_B (B -> T positive for x_d > 0) is minus the module's q_B (out of B toward the cylinder)."""
    for x_d, p_s, p_A, p_B in ((0.6, 15e6, 11e6, 3e6), (-0.6, 15e6, 3e6, 11e6)):
        dp_A = p_s - p_A if x_d > 0 else p_A - 0.0
        dp_B = p_B - 0.0 if x_d > 0 else p_s - p_B
        paper_q_A = K_V * x_d * math.sqrt(abs(dp_A)) * math.copysign(1.0, dp_A)
        paper_q_B = K_V * x_d * math.sqrt(abs(dp_B)) * math.copysign(1.0, dp_B)
        q_A, q_B, _ = port_flows(x_d, p_s, p_A, p_B, 0.0, K_V, P_TR)
        assert q_A == pytest.approx(paper_q_A, rel=1e-12, abs=0)
        assert q_B == pytest.approx(-paper_q_B, rel=1e-12, abs=0)


def test_negative_pressure_drop_reverses_the_flow() -> None:
    # x_s = 1 with p_A 1 MPa above p_s (load drives oil back into P): q_A = -K_v * 1000 = -100 L/min
    q_A, _, q_P = port_flows(1.0, 10e6, 11e6, 0.0, 0.0, K_V, P_TR)
    assert q_A / LPM == pytest.approx(-100.0, rel=1e-12, abs=0)
    assert q_P == q_A
    # x_s = 1 with port B below tank (cavitating): oil is drawn from tank into B, q_B > 0
    _, q_B, _ = port_flows(1.0, 10e6, 9e6, -0.09e6, 0.0, K_V, P_TR)
    # -0.09 MPa: |dp| = 0.09 MPa > p_tr, q_B = +K_v sqrt(9e4) = 1.6667e-6 * 300 = 5e-4 m^3/s
    assert q_B == pytest.approx(K_V * 300.0, rel=1e-12, abs=0)


@pytest.mark.parametrize("p_A", [0.0, 10e6, 30e6])
def test_zero_opening_is_closed_centre(p_A: float) -> None:
    assert port_flows(0.0, 21e6, p_A, 5e6, 0.0, K_V, P_TR) == (0.0, 0.0, 0.0)


def test_continuous_through_zero_opening() -> None:
    up = port_flows(1e-9, 21e6, 10e6, 5e6, 0.0, K_V, P_TR)
    down = port_flows(-1e-9, 21e6, 10e6, 5e6, 0.0, K_V, P_TR)
    for a, b in zip(up, down, strict=True):
        assert abs(a) < 1e-11 and abs(b) < 1e-11


def test_regularised_near_zero_pressure_drop() -> None:
    # 1 kPa across the P -> A edge at full opening: x = 0.02, r = 223.6068 * 0.02 * 4.9996 / 4 = 5.58972 Pa^0.5
    q_A = port_flows(1.0, 10.001e6, 10e6, 0.0, 0.0, K_V, P_TR)[0]
    assert q_A == pytest.approx(K_V * math.sqrt(5e4) * 0.02 * 4.9996 / 4, rel=1e-6, abs=0)
    assert q_A == pytest.approx(9.3162e-6, rel=1e-4, abs=0)
    # continuous and finite-slope through dp = 0: slope K_v * 5 / (4 sqrt(p_tr)) = 9.3169e-9 m^3/(s Pa)
    h = 10.0
    lo = port_flows(1.0, 10e6 - h, 10e6, 0.0, 0.0, K_V, P_TR)[0]
    hi = port_flows(1.0, 10e6 + h, 10e6, 0.0, 0.0, K_V, P_TR)[0]
    assert (hi - lo) / (2 * h) == pytest.approx(K_V * 5 / (4 * math.sqrt(5e4)), rel=1e-6, abs=0)


def test_spool_rate_first_order_lag() -> None:
    # (u - x_s) / tau: (1 - 0) / 0.05 = 20 1/s; (-0.2 - 1) / 0.05 = -24 1/s
    assert spool_rate(1.0, 0.0, 0.05) == pytest.approx(20.0, rel=1e-12, abs=0)
    assert spool_rate(-0.2, 1.0, 0.05) == pytest.approx(-24.0, rel=1e-12, abs=0)
    assert spool_rate(0.5, 0.5, 0.05) == 0.0


def test_spool_command_saturates_at_full_opening() -> None:
    # u is clipped to [-1, 1]: u = 2 acts as 1, u = -3 as -1
    assert spool_rate(2.0, 0.0, 0.05) == pytest.approx(20.0, rel=1e-12, abs=0)
    assert spool_rate(-3.0, 0.0, 0.05) == pytest.approx(-20.0, rel=1e-12, abs=0)
    assert spool_rate(5.0, 1.0, 0.05) == 0.0


def test_ninety_percent_step_response_time() -> None:
    # first-order lag: x_s(t) = 1 - exp(-t / tau), 90 % at t = tau ln 10 = 0.05 * 2.302585 = 0.1151 s (~0.1 s)
    tau, dt, x, t = 0.05, 1e-5, 0.0, 0.0
    while x < 0.9:
        x += dt * spool_rate(1.0, x, tau)
        t += dt
    assert t == pytest.approx(0.05 * math.log(10.0), rel=1e-3, abs=0)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"q_rated": 0.0}, r"^pdcv\.q_rated = 0 must be greater than zero$"),
        ({"dp_rated": -1e6}, r"^pdcv\.dp_rated = -1e\+06 must be greater than zero$"),
        ({"tau": 0.0}, r"^pdcv\.tau = 0 must be greater than zero$"),
        ({"p_tr": math.nan}, r"^pdcv\.p_tr = nan must be finite$"),
    ],
)
def test_validation_names_the_field(kw: dict[str, float], match: str) -> None:
    with pytest.raises(DesignError, match=match) as info:
        DirectionalValveParameters(**kw)
    assert "\n" not in str(info.value)


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        DirectionalValveParameters().tau = 1.0  # type: ignore[misc]
