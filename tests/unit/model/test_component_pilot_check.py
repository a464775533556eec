"""dathc.model.components.pilot_check and the load-holding interface (dathc.model.components.load_holding).

Defaults: pilot ratio R = 4, spring 0.2 MPa on the seat, full opening 0.5 MPa of pilot above first
opening, 60 L/min at 1 MPa (K_m = 1e-6 m^3/(s Pa^0.5)), check cracking 0.17 MPa, 7.5e-9 m^3/(s Pa).

Worked numbers: a load pressure p_c = 10 MPa over a port at p_v = 1 MPa needs
R p_pilot > 9 + 0.2 MPa, p_pilot > 2.3 MPa to start opening, and 2.3 + 0.5 = 2.8 MPa to open fully;
at p_pilot = 2.55 MPa the poppet is half open: (4 x 2.55 - 9 - 0.2) / (4 x 0.5) = 0.5.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dathc.errors import DesignError
from dathc.model.components import load_holding as lh
from dathc.model.components.counterbalance import CounterbalanceParameters
from dathc.model.components.counterbalance import opening_rate as cbv_rate
from dathc.model.components.counterbalance import valve_flow as cbv_flow
from dathc.model.components.pilot_check import PilotCheckParameters, opening_rate, static_opening

R, P_SPRING, DP_OPEN, TAU = 4.0, 0.2e6, 0.5e6, 0.02


def chi(p_c: float, p_v: float, p_pilot: float) -> float:
    return static_opening(p_c, p_v, p_pilot, R, P_SPRING, DP_OPEN)


def test_defaults_and_coefficient() -> None:
    v = PilotCheckParameters()
    assert (v.pilot_ratio, v.p_spring, v.dp_open, v.tau_m) == (R, P_SPRING, DP_OPEN, TAU)
    assert v.K_m == pytest.approx(1e-6, rel=1e-12)


def test_worked_opening() -> None:
    assert chi(10e6, 1e6, 2.29e6) == 0.0
    assert chi(10e6, 1e6, 2.55e6) == pytest.approx(0.5, rel=1e-12)
    assert chi(10e6, 1e6, 2.81e6) == 1.0


def test_load_pressure_closes_it_unlike_a_counterbalance_valve() -> None:
    """More load pressure closes the POCV; it opens the counterbalance valve (its relief function)."""
    assert chi(12e6, 1e6, 2.55e6) < chi(10e6, 1e6, 2.55e6)
    cbv = CounterbalanceParameters()
    more = cbv_rate(0.0, 20e6, 1e6, cbv.p_mk, cbv.dp_open, cbv.kappa, cbv.tau_m)
    less = cbv_rate(0.0, 18e6, 1e6, cbv.p_mk, cbv.dp_open, cbv.kappa, cbv.tau_m)
    assert more > less


def test_no_pilot_holds_any_load() -> None:
    for p_c in (0.5e6, 5e6, 30e6):
        assert chi(p_c, 0.0, 0.0) == 0.0


def test_lag() -> None:
    assert opening_rate(0.0, 10e6, 1e6, 2.55e6, R, P_SPRING, DP_OPEN, TAU) == pytest.approx(0.5 / TAU, rel=1e-12)
    assert opening_rate(1.0, 10e6, 1e6, 0.0, R, P_SPRING, DP_OPEN, TAU) == pytest.approx(-1.0 / TAU, rel=1e-12)


@pytest.mark.parametrize("valve", [CounterbalanceParameters(), PilotCheckParameters()])
def test_the_interface_dispatches_to_the_valve_kind(valve: lh.LoadHoldingParameters) -> None:
    kind, block = lh.pack(valve)
    blk = np.array(block)
    assert len(block) == lh.BLOCK and list(lh.KINDS)[kind] == lh.kind_of(valve)
    p_x = 2.4e6  # the pilot chamber, behind the pilot line at 2.55 MPa
    if isinstance(valve, PilotCheckParameters):  # its law reads the pilot line; its chamber follows with tau_m
        expected = opening_rate(0.3, 10e6, 1e6, 2.55e6, R, P_SPRING, DP_OPEN, TAU)
        assert lh.pilot_rate(kind, p_x, 2.55e6, blk) == pytest.approx(0.15e6 / TAU, rel=1e-12)
    else:  # as built: Eq. 18 on the chamber's pressure with the poppet's tau_m; lagged: on the line with tau_lag
        expected = cbv_rate(0.3, 10e6, p_x, valve.p_mk, valve.dp_open, valve.kappa, valve.tau_m)
        lagged = cbv_rate(0.3, 10e6, 2.55e6, valve.p_mk, valve.dp_open, valve.kappa, valve.tau_lag)
        assert lh.opening_rate(kind, 1, 0.3, 10e6, 1e6, 2.55e6, p_x, blk) == lagged
        assert lh.pilot_rate(kind, p_x, 2.55e6, blk) == pytest.approx(0.15e6 / valve.tau_p, rel=1e-12)
    assert lh.opening_rate(kind, 0, 0.3, 10e6, 1e6, 2.55e6, p_x, blk) == expected
    # one flow law: the counterbalance valve's Eq. 15 with the kind's coefficients
    assert lh.valve_flow(0.4, 1e6, 10e6, blk) == cbv_flow(0.4, 1e6, 10e6, valve.K_m, valve.p_tr, valve.p_ck, valve.k_c)


def test_the_system_chooses_the_kind() -> None:
    from dathc import paper

    sp = paper.system(8, "F1")
    assert isinstance(sp.load_holding_valve, CounterbalanceParameters)
    sp = dataclasses.replace(sp, holding="pilot_check")
    assert isinstance(sp.load_holding_valve, PilotCheckParameters)
    with pytest.raises(DesignError, match=r"^holding: 'relief' is not a load-holding valve"):
        dataclasses.replace(sp, holding="relief")


@pytest.mark.parametrize("field", ["pilot_ratio", "p_spring", "tau_m", "V_line"])
def test_validation_names_the_field(field: str) -> None:
    with pytest.raises(DesignError, match=rf"^pilot_check\.{field} = 0 must be greater than zero$"):
        PilotCheckParameters(**{field: 0.0})
    with pytest.raises(DesignError, match=rf"^pilot_check\.{field} = nan must be finite$"):
        PilotCheckParameters(**{field: math.nan})


def test_the_paper_rig_runs_with_pilot_check_valves() -> None:
    """Case 8 under F1 with both valves pilot-operated checks: erected and lowered without a runaway;
    the result names the valve kind that ran."""
    from dathc import paper
    from dathc.simulation import simulate

    res = simulate(dataclasses.replace(paper.system(8, "F1"), holding="pilot_check"))
    assert res.meta["load_holding"] == "pilot_check"
    assert res.summary["erected"] and not res.summary["overspeed_descent"]
