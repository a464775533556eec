"""dathc.model.components.orifice: the regularised turbulent orifice (Eqs. 13, 14, 16).

q = K sign(dp) sqrt(|dp|) for |dp| >= p_tr; below, sqrt is replaced by
r(dp) = sqrt(p_tr) x (5 - x^2) / 4, x = dp / p_tr (C1 at |dp| = p_tr, linear near 0).
The transition of every metering edge is p_tr = 0.05 MPa (docs/parameters.md).
"""

from __future__ import annotations

import math

import pytest

from dathc.model.components.orifice import coefficient_from_rating, flow, signed_sqrt

# abs=0 in pytest.approx: flow coefficients are ~1e-9 and leakage ~1e-12, where pytest's default absolute
# tolerance (1e-12) would hide a wrong value.

P_TR = 0.05e6
SQRT_PTR = 223.60679774997897  # sqrt(5e4) [Pa^0.5]
LPM = 1e-3 / 60.0


@pytest.mark.parametrize(
    ("dp", "expected"), [(1e6, 1000.0), (4e6, 2000.0), (21e6, 4582.575694955840), (P_TR, SQRT_PTR)]
)
def test_turbulent_root_above_the_transition(dp: float, expected: float) -> None:
    # |dp| >= p_tr: sqrt(1e6) = 1000, sqrt(4e6) = 2000, sqrt(21e6) = 4582.5757 [Pa^0.5]
    assert signed_sqrt(dp, P_TR) == pytest.approx(expected, rel=1e-14, abs=0)
    assert signed_sqrt(-dp, P_TR) == pytest.approx(-expected, rel=1e-14, abs=0)  # negative pressure drop: reverse flow


@pytest.mark.parametrize(
    ("dp", "expected"),
    [
        # x = 0.2: 223.6068 * 0.2 * (5 - 0.04) / 4 = 223.6068 * 0.248 = 55.45448584 (sqrt would give 100)
        (0.01e6, SQRT_PTR * 0.2 * 4.96 / 4),
        # x = 0.5: 223.6068 * 0.5 * 4.75 / 4 = 132.7665 (sqrt would give 158.1139)
        (0.025e6, SQRT_PTR * 0.5 * 4.75 / 4),
        # x = 0.02 (1 kPa): 223.6068 * 0.02 * 4.9996 / 4 = 5.58972 (sqrt would give 31.62)
        (1e3, SQRT_PTR * 0.02 * 4.9996 / 4),
    ],
)
def test_cubic_below_the_transition(dp: float, expected: float) -> None:
    assert signed_sqrt(dp, P_TR) == pytest.approx(expected, rel=1e-12, abs=0)
    assert signed_sqrt(-dp, P_TR) == pytest.approx(-expected, rel=1e-12, abs=0)


def test_literal_values_below_the_transition() -> None:
    assert signed_sqrt(0.01e6, P_TR) == pytest.approx(55.45448584, rel=1e-9, abs=0)
    assert signed_sqrt(0.025e6, P_TR) == pytest.approx(132.76653616, rel=1e-9, abs=0)


def test_zero_pressure_drop_gives_zero_flow() -> None:
    assert signed_sqrt(0.0, P_TR) == 0.0
    assert flow(1e-6, 0.0, P_TR) == 0.0


def test_c1_at_the_transition() -> None:
    """Value and slope match at |dp| = p_tr: both sqrt(p_tr) and 1 / (2 sqrt(p_tr)) = 2.2360680e-3 Pa^-0.5."""
    h = 1e-2  # [Pa]
    lo, hi = signed_sqrt(P_TR - h, P_TR), signed_sqrt(P_TR + h, P_TR)
    assert lo == pytest.approx(SQRT_PTR, abs=1e-4) and hi == pytest.approx(SQRT_PTR, abs=1e-4)
    slope_below = (signed_sqrt(P_TR, P_TR) - lo) / h  # cubic side: sqrt(p_tr) (5 - 3 x^2) / (4 p_tr) at x = 1
    slope_above = (hi - signed_sqrt(P_TR, P_TR)) / h  # root side: 1 / (2 sqrt(p_tr))
    assert math.sqrt(5e4) == pytest.approx(SQRT_PTR, rel=1e-15, abs=0)
    expected = 1.0 / (2.0 * SQRT_PTR)
    assert expected == pytest.approx(2.2360680e-3, rel=1e-7, abs=0)
    assert slope_below == pytest.approx(expected, rel=1e-5, abs=0)
    assert slope_above == pytest.approx(expected, rel=1e-5, abs=0)
    # and the same on the negative side (odd function)
    assert signed_sqrt(-P_TR - h, P_TR) == pytest.approx(-hi, rel=1e-15, abs=0)


def test_finite_slope_at_zero() -> None:
    """Near zero the law is linear with slope 5 / (4 sqrt(p_tr)) = 5.5901699e-3, not the sqrt's infinite slope."""
    h = 1.0
    slope = (signed_sqrt(h, P_TR) - signed_sqrt(-h, P_TR)) / (2 * h)
    assert slope == pytest.approx(5.0 / (4.0 * SQRT_PTR), rel=1e-8, abs=0)
    assert slope == pytest.approx(5.5901699e-3, rel=1e-7, abs=0)


def test_monotone_and_odd() -> None:
    dps = [-2 * P_TR + k * 100.0 for k in range(2001)]
    r = [signed_sqrt(dp, P_TR) for dp in dps]
    assert all(b > a for a, b in zip(r, r[1:], strict=False))
    for dp in (1.0, 0.3 * P_TR, P_TR, 3e6):
        assert signed_sqrt(-dp, P_TR) == -signed_sqrt(dp, P_TR)


def test_flow_is_coefficient_times_root() -> None:
    # main stage of the counterbalance valve: K = 60 L/min / sqrt(1 MPa) = 1e-3 / 1e3 = 1e-6 m^3/(s Pa^0.5)
    K = 60 * LPM / math.sqrt(1e6)
    assert K == pytest.approx(1e-6, rel=1e-12, abs=0)
    assert flow(K, 1e6, P_TR) == pytest.approx(1e-3, rel=1e-12, abs=0)  # 60 L/min at 1 MPa
    assert flow(K, 4e6, P_TR) == pytest.approx(2e-3, rel=1e-12, abs=0)  # 120 L/min at 4 MPa
    assert flow(K, -0.01e6, P_TR) == pytest.approx(-1e-6 * 55.45448584, rel=1e-9, abs=0)
    assert flow(0.0, 5e6, P_TR) == 0.0  # closed edge


def test_coefficient_from_rating() -> None:
    # PDCV: 100 L/min at 1 MPa per edge -> K_v = (100 / 60000) / 1000 = 1.6666667e-6 m^3/(s Pa^0.5)
    assert coefficient_from_rating(100 * LPM, 1e6) == pytest.approx(100 / 60000 / 1000, rel=1e-12, abs=0)
    assert coefficient_from_rating(100 * LPM, 1e6) == pytest.approx(1.6666667e-6, rel=1e-7, abs=0)
    # a 0.5 MPa rating: 100 L/min / sqrt(0.5e6) = 1.6667e-3 / 707.10678 = 2.3570226e-6
    assert coefficient_from_rating(100 * LPM, 0.5e6) == pytest.approx(2.3570226e-6, rel=1e-7, abs=0)


@pytest.mark.parametrize("p_tr", [1e4, 0.05e6, 0.2e6])
def test_transition_scales(p_tr: float) -> None:
    # at half the transition, r = sqrt(p_tr) * 0.5 * 4.75 / 4 = 0.59375 sqrt(p_tr)
    assert signed_sqrt(0.5 * p_tr, p_tr) == pytest.approx(0.59375 * math.sqrt(p_tr), rel=1e-12, abs=0)
