"""dathc.model.components.pump: delivered flow after leakage (Eq. 10) and PumpParameters.

Table 1: V = 45 mL/r, n = 1500 r/min, so V n = 45e-6 * 1500 / 60 = 1.125e-3 m^3/s = 67.5 L/min.
Assumed: eta_v = 0.95 at p_rated = 21 MPa, so c_p = (1 - 0.95) V n / 21 MPa = 2.6785714e-12 m^3/(s Pa).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from dathc.errors import DesignError
from dathc.model.components.pump import PumpParameters, delivered_flow

# abs=0 in pytest.approx: flow coefficients are ~1e-9 and leakage ~1e-12, where pytest's default absolute
# tolerance (1e-12) would hide a wrong value.

LPM = 1e-3 / 60.0
VN = 45e-6 * 1500 / 60  # Table 1 [m^3/s]
CP = (1 - 0.95) * VN / 21e6  # [m^3/(s Pa)]


def test_table1_values() -> None:
    p = PumpParameters()
    assert p.displacement == 45e-6  # 45 mL/r
    assert p.speed == pytest.approx(1500 / 60)  # 1500 r/min = 25 rev/s
    assert p.geometric_flow == pytest.approx(VN, rel=1e-15, abs=0)
    assert p.geometric_flow == pytest.approx(1.125e-3, rel=1e-12, abs=0)
    assert p.geometric_flow / LPM == pytest.approx(67.5, rel=1e-12, abs=0)


def test_leakage_coefficient() -> None:
    # c_p = 0.05 * 1.125e-3 / 21e6 = 5.625e-5 / 21e6 = 2.6785714e-12 m^3/(s Pa)
    assert PumpParameters().c_p == pytest.approx(0.05 * 1.125e-3 / 21e6, rel=1e-12, abs=0)
    assert PumpParameters().c_p == pytest.approx(2.6785714e-12, rel=1e-7, abs=0)


def test_delivered_flow_at_the_relief_setting() -> None:
    # Eq. 10 at 21 MPa: V n - c_p p = 1.125e-3 - 2.6785714e-12 * 21e6 = 1.125e-3 - 5.625e-5 = 1.06875e-3 m^3/s
    # = 64.125 L/min = eta_v V n
    q = delivered_flow(VN, CP, 21e6, 0.0)
    assert q == pytest.approx(1.125e-3 - 5.625e-5, rel=1e-12, abs=0)
    assert q / LPM == pytest.approx(64.125, rel=1e-12, abs=0)
    assert q == pytest.approx(0.95 * VN, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("p", "expected"),
    [
        (0.0, 1.125e-3),  # no pressure difference: geometric flow
        (10e6, 1.125e-3 - 2.6785714285714e-12 * 10e6),  # 1.0982143e-3 m^3/s = 65.89 L/min
        (5.25e6, 1.125e-3 - 1.40625e-5),  # a quarter of the rated leakage
    ],
)
def test_delivered_flow_is_linear_in_pressure(p: float, expected: float) -> None:
    assert delivered_flow(VN, CP, p, 0.0) == pytest.approx(expected, rel=1e-10, abs=0)


def test_tank_pressure_offsets_the_pressure_difference() -> None:
    # Eq. 10 uses dp_p = p_p - p_o: 21.1 MPa against a 0.1 MPa tank leaks as 21 MPa against 0
    assert delivered_flow(VN, CP, 21.1e6, 0.1e6) == pytest.approx(delivered_flow(VN, CP, 21e6, 0.0), rel=1e-12, abs=0)


def test_negative_pressure_difference_adds_flow() -> None:
    # the law is linear on both sides: 0.05 MPa below tank, 1.125e-3 + 2.6785714e-12 * 5e4 = 1.1251339e-3
    assert delivered_flow(VN, CP, -0.05e6, 0.0) == pytest.approx(1.125e-3 + CP * 5e4, rel=1e-12, abs=0)
    assert delivered_flow(VN, CP, -0.05e6, 0.0) > VN


def test_no_saturation_zero_flow_at_p_rated_over_one_minus_eta() -> None:
    # V n = c_p p at p = p_rated / (1 - eta_v) = 21e6 / 0.05 = 420 MPa: no clamp, the law goes through zero
    assert delivered_flow(VN, CP, 420e6, 0.0) == pytest.approx(0.0, abs=1e-15)
    assert delivered_flow(VN, CP, 500e6, 0.0) < 0.0


def test_ideal_pump() -> None:
    p = PumpParameters(volumetric_efficiency=1.0)
    assert p.c_p == 0.0
    assert delivered_flow(p.geometric_flow, p.c_p, 21e6, 0.0) == pytest.approx(1.125e-3, rel=1e-12, abs=0)


def test_rated_pressure_moves_the_leakage() -> None:
    # eta_v = 0.9 at 10 MPa: c_p = 0.1 * 1.125e-3 / 10e6 = 1.125e-11; at 10 MPa, 0.9 * 1.125e-3 = 1.0125e-3
    p = PumpParameters(volumetric_efficiency=0.9, rated_pressure=10e6)
    assert p.c_p == pytest.approx(1.125e-11, rel=1e-12, abs=0)
    assert delivered_flow(p.geometric_flow, p.c_p, 10e6, 0.0) == pytest.approx(1.0125e-3, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"displacement": 0.0}, r"^pump\.displacement = 0 must be greater than zero$"),
        ({"speed": -25.0}, r"^pump\.speed = -25 must be greater than zero$"),
        ({"volumetric_efficiency": 0.0}, r"^pump\.volumetric_efficiency = 0 must be greater than zero$"),
        ({"volumetric_efficiency": 1.2}, r"^pump\.volumetric_efficiency = 1\.2 must not exceed 1$"),
        ({"rated_pressure": math.nan}, r"^pump\.rated_pressure = nan must be finite$"),
        ({"V_p": 0.0}, r"^pump\.V_p = 0 must be greater than zero$"),
    ],
)
def test_validation_names_the_field(kw: dict[str, float], match: str) -> None:
    with pytest.raises(DesignError, match=match) as info:
        PumpParameters(**kw)
    assert "\n" not in str(info.value)


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        PumpParameters().speed = 30.0  # type: ignore[misc]
