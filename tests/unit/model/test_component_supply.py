"""dathc.model.components.supply: pump check valve (Eq. 11), relief valve (Eq. 12), SupplyParameters.

Defaults: p_k4 = 0.05 MPa, k_c4 = 67.5 L/min / 0.5 MPa = 2.25e-9 m^3/(s Pa);
p_k3 = 21 MPa (Table 1), k_r3 = 67.5 L/min / 1 MPa = 1.125e-9 m^3/(s Pa).
"""

from __future__ import annotations

import dataclasses
import math

import pytest

from dathc.errors import DesignError
from dathc.model.components.pump import PumpParameters, delivered_flow
from dathc.model.components.supply import SupplyParameters, check_valve_flow, relief_flow

# abs=0 in pytest.approx: flow coefficients are ~1e-9 and leakage ~1e-12, where pytest's default absolute
# tolerance (1e-12) would hide a wrong value.

LPM = 1e-3 / 60.0
P_K4, K_C4 = 0.05e6, 1.125e-3 / 0.5e6  # 2.25e-9
P_K3, K_R3 = 21e6, 1.125e-3 / 1e6  # 1.125e-9


def test_defaults() -> None:
    s = SupplyParameters()
    assert s.p_k4 == 0.05e6 and s.p_k3 == 21e6 and s.V_r == 0.5e-3
    assert s.k_c4 == pytest.approx(2.25e-9, rel=1e-12, abs=0)  # 135 L/(min MPa)
    assert s.k_r3 == pytest.approx(1.125e-9, rel=1e-12, abs=0)  # 67.5 L/(min MPa)
    assert s.k_c4 / (LPM / 1e6) == pytest.approx(135.0, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("p_pump", "p_s", "expected"),
    [
        (21.55e6, 21e6, 2.25e-9 * 0.5e6),  # 0.5 MPa above cracking: full pump flow 1.125e-3 m^3/s
        (10.3e6, 10e6, 2.25e-9 * 0.25e6),  # 0.25 MPa above cracking: 5.625e-4 m^3/s = 33.75 L/min
        (0.05e6 + 1.0, 0.0, 2.25e-9),  # 1 Pa above cracking: continuous from zero
    ],
)
def test_check_valve_open(p_pump: float, p_s: float, expected: float) -> None:
    assert check_valve_flow(p_pump, p_s, P_K4, K_C4) == pytest.approx(expected, rel=1e-6, abs=0)


def test_check_valve_full_pump_flow_literal() -> None:
    assert check_valve_flow(21.55e6, 21e6, P_K4, K_C4) == pytest.approx(1.125e-3, rel=1e-9, abs=0)
    assert check_valve_flow(10.3e6, 10e6, P_K4, K_C4) / LPM == pytest.approx(33.75, rel=1e-9, abs=0)


@pytest.mark.parametrize(
    ("p_pump", "p_s"),
    [
        (10.04e6, 10e6),  # 0.04 MPa forward: below cracking
        (10.05e6, 10e6),  # exactly at cracking: Eq. 11 gives 0 for dp <= 0
        (10.05e6 - 0.5, 10e6),  # half a pascal short of cracking
        (10e6, 10e6),  # no pressure difference
        (5e6, 21e6),  # reverse pressure: the check valve holds
    ],
)
def test_check_valve_closed(p_pump: float, p_s: float) -> None:
    assert check_valve_flow(p_pump, p_s, P_K4, K_C4) == 0.0


@pytest.mark.parametrize(
    ("p_s", "p_tank", "expected"),
    [
        (22e6, 0.0, 1.125e-9 * 1e6),  # 1 MPa override: full pump flow 1.125e-3 m^3/s
        (21.5e6, 0.0, 1.125e-9 * 0.5e6),  # 5.625e-4 m^3/s = 33.75 L/min
        (22.2e6, 0.2e6, 1.125e-9 * 1e6),  # Eq. 12 uses p_s - p_o: a 0.2 MPa tank shifts the cracking point
        (21e6 + 1.0, 0.0, 1.125e-9),  # just above cracking
    ],
)
def test_relief_open(p_s: float, p_tank: float, expected: float) -> None:
    assert relief_flow(p_s, p_tank, P_K3, K_R3) == pytest.approx(expected, rel=1e-6, abs=0)


@pytest.mark.parametrize(
    ("p_s", "p_tank"), [(20.9e6, 0.0), (21e6 - 0.5, 0.0), (21e6, 0.0), (21.1e6, 0.2e6), (0.0, 0.0), (-0.05e6, 0.0)]
)
def test_relief_closed(p_s: float, p_tank: float) -> None:
    assert relief_flow(p_s, p_tank, P_K3, K_R3) == 0.0


def test_relief_literal() -> None:
    assert relief_flow(22e6, 0.0, P_K3, K_R3) / LPM == pytest.approx(67.5, rel=1e-9, abs=0)


def test_steady_state_with_all_pump_flow_over_the_relief() -> None:
    """Pump (Eq. 10) -> check valve (Eq. 11) -> relief (Eq. 12) in series, PDCV closed, solved by hand.

    q = k_r3 (p_s - p_k3), p_p = p_s + p_k4 + q / k_c4, q = V n - c_p p_p, so
    q = (V n - c_p (p_k3 + p_k4)) / (1 + c_p (1/k_r3 + 1/k_c4))
      = (1.125e-3 - 2.6785714e-12 * 21.05e6) / (1 + 2.6785714e-12 * 1.3333333e9)
      = 1.0686161e-3 / 1.0035714 = 1.0648132e-3 m^3/s (63.89 L/min);
    p_s = 21e6 + q / 1.125e-9 = 21.946501 MPa; p_p = p_s + 0.05e6 + q / 2.25e-9 = 22.469751 MPa.
    """
    pump = PumpParameters()
    vn, c_p = 1.125e-3, 0.05 * 1.125e-3 / 21e6
    q = (vn - c_p * (P_K3 + P_K4)) / (1 + c_p * (1 / K_R3 + 1 / K_C4))
    assert q == pytest.approx(1.0648132e-3, rel=1e-7, abs=0)
    p_s = P_K3 + q / K_R3
    p_p = p_s + P_K4 + q / K_C4
    assert p_s == pytest.approx(21.946501e6, rel=1e-7, abs=0)
    assert p_p == pytest.approx(22.469751e6, rel=1e-7, abs=0)
    assert delivered_flow(pump.geometric_flow, pump.c_p, p_p, 0.0) == pytest.approx(q, rel=1e-12, abs=0)
    assert check_valve_flow(p_p, p_s, P_K4, K_C4) == pytest.approx(q, rel=1e-12, abs=0)
    assert relief_flow(p_s, 0.0, P_K3, K_R3) == pytest.approx(q, rel=1e-12, abs=0)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"p_k4": 0.0}, r"^supply\.p_k4 = 0 must be greater than zero$"),
        ({"k_c4": -1e-9}, r"^supply\.k_c4 = -1e-09 must be greater than zero$"),
        ({"k_r3": math.inf}, r"^supply\.k_r3 = inf must be finite$"),
        ({"V_r": 0.0}, r"^supply\.V_r = 0 must be greater than zero$"),
        ({"p_k3": math.nan}, r"^supply\.p_k3 = nan must be finite$"),
        (
            {"p_k4": 21e6},
            r"^supply\.p_k4 = 21 MPa must be below supply\.p_k3 = 21 MPa \(the check valve must crack before",
        ),
        ({"p_k3": 0.04e6}, r"^supply\.p_k4 = 0\.05 MPa must be below supply\.p_k3 = 0\.04 MPa"),
    ],
)
def test_validation_names_the_field(kw: dict[str, float], match: str) -> None:
    with pytest.raises(DesignError, match=match) as info:
        SupplyParameters(**kw)
    assert "\n" not in str(info.value)


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        SupplyParameters().p_k3 = 1.0  # type: ignore[misc]
