"""dathc.model.components.fluid: the effective bulk modulus law and FluidParameters.

beta_eff(p) = beta (eps + (1 - eps) s(x)), x = (p - p_low) / dp_low, s = 3x^2 - 2x^3 on [0, 1], and
below p_low eps beta (p + p_atm) / (p_low + p_atm), zero at absolute vacuum
(module docstring; docs/model.md "Low pressure"). Defaults: beta = 1.2 GPa, p_low = -0.09 MPa,
dp_low = 1 MPa, eps = 1e-3, so beta_eff = beta from p_low + dp_low = 0.91 MPa up.
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from dathc.errors import DesignError
from dathc.model.components.fluid import FluidParameters, effective_bulk_modulus

BETA, P_LOW, DP_LOW, EPS = 1.2e9, -0.09e6, 1.0e6, 1e-3


def beff(p: float) -> float:
    return effective_bulk_modulus(p, BETA, P_LOW, DP_LOW, EPS)


def test_defaults_are_the_documented_values() -> None:
    f = FluidParameters()
    assert (f.beta, f.p_tank, f.p_low, f.dp_low, f.eps) == (1.2e9, 0.0, -0.09e6, 1.0e6, 1e-3)


@pytest.mark.parametrize("p", [0.91e6, 1.0e6, 5.0e6, 21e6, 105e6])
def test_full_bulk_modulus_at_operating_pressures(p: float) -> None:
    # x = (p + 0.09e6) / 1e6 >= 1 from p = 0.91 MPa: beta_eff = beta exactly
    assert beff(p) == 1.2e9


@pytest.mark.parametrize(
    ("p", "expected"),
    [
        (-0.09e6, 1.2e6),  # at p_low: eps beta = 1e-3 * 1.2e9
        (-0.095e6, 1.2e6 * 6325.0 / 11325.0),  # absolute 6325 Pa of p_low's 11 325 Pa: 6.7020e5 Pa
        (-0.1e6, 1.2e6 * 1325.0 / 11325.0),  # 1.4040e5 Pa
        (-0.101325e6, 0.0),  # absolute vacuum
        (-1e6, 0.0),  # below it (a numerical overshoot): no further fall
    ],
)
def test_below_p_low_a_cavity_whose_modulus_is_its_absolute_pressure(p: float, expected: float) -> None:
    # x <= 0: beta_eff = eps beta (p + 101325) / (p_low + 101325), zero at and below absolute vacuum
    assert beff(p) == pytest.approx(expected, rel=1e-12, abs=1e-9)


def test_an_emptying_chamber_never_reaches_vacuum() -> None:
    """A sealed chamber whose volume grows: dp/dt = -beta_eff(p) / V dV/dt. Integrated with the exact
    law the absolute pressure decays exponentially once below p_low and stays positive; with the old
    constant floor eps beta it fell below absolute zero."""
    from scipy.integrate import solve_ivp

    V0, rate = 1e-3, 1e-3  # 1 L growing at 1 L/s (a runaway's stroke rate)

    def dpdt(t: float, y: list[float]) -> list[float]:
        return [-beff(y[0]) / (V0 + rate * t) * rate]

    sol = solve_ivp(dpdt, (0.0, 2.0), [0.5e6], rtol=1e-10, atol=1e-6, method="LSODA")
    assert sol.success and sol.y[0].min() > -101325.0 - 1e-6  # at most the solver's absolute tolerance below
    assert sol.y[0][-1] < -0.1e6  # close to vacuum: the cavity has formed
    old = solve_ivp(lambda t, y: [-1.2e6 / (V0 + rate * t) * rate], (0.0, 2.0), [0.5e6], rtol=1e-10, atol=1e-6)
    assert old.y[0][-1] < -0.5e6  # the old constant floor: far below absolute zero


def test_midpoint_of_the_transition() -> None:
    # p = p_low + dp_low / 2 = -0.09e6 + 0.5e6 = 0.41e6 Pa: x = 0.5, s = 3*0.25 - 2*0.125 = 0.5
    # beta_eff = 1.2e9 * (1e-3 + 0.999 * 0.5) = 1.2e9 * 0.5005 = 6.006e8 Pa
    assert beff(0.41e6) == pytest.approx(1.2e9 * (1e-3 + 0.999 * 0.5), rel=1e-12)
    assert beff(0.41e6) == pytest.approx(6.006e8, rel=1e-12)


def test_at_atmospheric_tank_pressure() -> None:
    # p = 0 (gauge): x = 0.09, s = 3*0.09^2 - 2*0.09^3 = 0.0243 - 0.001458 = 0.022842
    # beta_eff = 1.2e9 * (1e-3 + 0.999 * 0.022842) = 1.2e9 * 0.023819158 = 2.85829896e7 Pa
    s = 3 * 0.09**2 - 2 * 0.09**3
    assert s == pytest.approx(0.022842, rel=1e-12)
    assert beff(0.0) == pytest.approx(1.2e9 * (1e-3 + 0.999 * s), rel=1e-12)
    assert beff(0.0) == pytest.approx(2.85829896e7, rel=1e-8)


@pytest.mark.parametrize("p_edge", [P_LOW, P_LOW + DP_LOW])
def test_c1_at_both_ends_of_the_transition(p_edge: float) -> None:
    """Value and slope continuous where the smoothstep meets the constant pieces (the model's C1 claim).

    A distance h into the ramp from either edge, beta_eff differs from the edge value by
    beta (1 - eps) (3 (h/dp_low)^2 - 2 (h/dp_low)^3): the secant slope goes to zero with h (C1),
    where a kink would leave it at the linear ramp's beta / dp_low = 1200 Pa/Pa.
    """
    inside = 1.0 if p_edge < 0 else -1.0  # direction into the ramp
    for h in (1e4, 1e3, 1e2):
        r = h / DP_LOW
        expected_step = 1.2e9 * 0.999 * (3 * r**2 - 2 * r**3)  # h = 1e3 Pa: 3.5964 Pa -> slope 3.6e-3 Pa/Pa
        step = abs(beff(p_edge + inside * h) - beff(p_edge))
        assert step == pytest.approx(expected_step, rel=1e-4)
        assert step / h < 1200.0 * 3.1 * r  # secant slope -> 0 linearly in h
        if p_edge > 0:  # the constant side above: exactly flat
            assert beff(p_edge - inside * h) == beff(p_edge)
        else:  # the cavity side below: linear in the absolute pressure, eps beta / 11 325 Pa = 106 Pa/Pa
            assert beff(p_edge - inside * h) == pytest.approx(1.2e6 * (1 - h / 11325.0), rel=1e-9)
    assert beff(p_edge) == pytest.approx(1.2e9 if p_edge > 0 else 1.2e6, rel=1e-12)


def test_slope_in_the_middle_matches_the_smoothstep_derivative() -> None:
    # d beta_eff/dp at x = 0.5: beta (1 - eps) * 6 x (1 - x) / dp_low = 1.2e9 * 0.999 * 1.5 / 1e6 = 1798.2 Pa/Pa
    h = 10.0
    slope = (beff(0.41e6 + h) - beff(0.41e6 - h)) / (2 * h)
    assert slope == pytest.approx(1.2e9 * 0.999 * 6 * 0.5 * 0.5 / 1e6, rel=1e-6)
    assert slope == pytest.approx(1798.2, rel=1e-6)


def test_monotone_non_decreasing_in_pressure() -> None:
    ps = [P_LOW - 0.5e6 + k * 1e3 for k in range(2500)]
    vals = [beff(p) for p in ps]
    assert all(b >= a for a, b in zip(vals, vals[1:], strict=False))
    assert vals[0] == 0.0 and vals[-1] == 1.2e9


def test_other_parameters_shift_the_transition() -> None:
    # p_low = -0.05 MPa, dp_low = 0.2 MPa, eps = 0.01, beta = 1.5 GPa at p = 0: x = 0.05 / 0.2 = 0.25
    # s = 3/16 - 2/64 = 0.15625; beta_eff = 1.5e9 * (0.01 + 0.99 * 0.15625) = 1.5e9 * 0.1646875 = 2.4703125e8
    assert effective_bulk_modulus(0.0, 1.5e9, -0.05e6, 0.2e6, 0.01) == pytest.approx(2.4703125e8, rel=1e-12)


def _one_line_error(match: str, **kw: float) -> None:
    with pytest.raises(DesignError, match=match) as info:
        FluidParameters(**kw)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"beta": 0.0}, r"^fluid\.beta = 0 must be greater than zero$"),
        ({"beta": -1e9}, r"^fluid\.beta = -1e\+09 must be greater than zero$"),
        ({"dp_low": 0.0}, r"^fluid\.dp_low = 0 must be greater than zero$"),
        ({"eps": 0.0}, r"^fluid\.eps = 0 must be greater than zero$"),
        ({"p_tank": math.nan}, r"^fluid\.p_tank = nan must be finite$"),
        ({"p_low": -math.inf}, r"^fluid\.p_low = -inf must be finite$"),
        ({"beta": math.inf}, r"^fluid\.beta = inf must be finite$"),
    ],
)
def test_validation_names_the_field(kw: dict[str, float], match: str) -> None:
    _one_line_error(match, **kw)


def test_gauge_pressures_may_be_negative() -> None:
    f = FluidParameters(p_tank=-0.05e6, p_low=-0.1e6)
    assert f.p_tank == -0.05e6 and isinstance(f, FluidParameters)
    assert issubclass(DesignError, ValueError)


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        FluidParameters().beta = 1.0  # type: ignore[misc]


def test_eps_above_one_is_rejected() -> None:
    with pytest.raises(DesignError, match=r"fluid\.eps = 2 must not exceed 1"):
        FluidParameters(eps=2.0)


@pytest.mark.parametrize("p_low", [-0.2e6, -101325.0, 0.0, 0.05e6])
def test_p_low_must_lie_between_vacuum_and_zero(p_low: float) -> None:
    with pytest.raises(DesignError, match=r"fluid\.p_low = .* must lie between absolute vacuum"):
        FluidParameters(p_low=p_low)
