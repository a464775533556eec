"""The quasi-static operating point (dathc.model.quasistatic): its pieces invert the component laws, and
the point it returns is steady in the compiled model itself."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dathc import paper
from dathc.model import system as sysm
from dathc.model.components import orifice, pump, supply
from dathc.model.envelope import beam_load, circuit_arrays, group_load
from dathc.model.layout import circuit_slot, layout
from dathc.model.packing import pack
from dathc.model.quasistatic import operating_point, supply_capacity, supply_pressure


@settings(max_examples=200, deadline=None)
@given(q=st.floats(-2e-3, 2e-3), K=st.floats(1e-8, 1e-5), p_tr=st.floats(1e3, 1e6))
def test_pressure_drop_inverts_the_orifice(q: float, K: float, p_tr: float) -> None:
    dp = orifice.pressure_drop(K, q, p_tr)
    assert orifice.flow(K, dp, p_tr) == pytest.approx(q, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("share", [0.0, 0.3, 0.9, 0.999])
def test_supply_pressure_balances_pump_check_and_relief(share: float) -> None:
    """At the returned p_s the pump's delivered flow passes the check valve (Eqs. 10-11) and, less the
    relief flow (Eq. 12), equals the demand."""
    sp = paper.system(8, "F1")
    sup = circuit_arrays(sp)[0]
    q = share * supply_capacity(sup)
    ps = supply_pressure(q, sup)
    q_g, c_p, p_t, p_k4, k_c4, p_k3, k_r3 = sup
    # the pump outlet pressure at which pump and check valve pass the same flow
    pp = (q_g + c_p * p_t + k_c4 * (ps + p_k4)) / (c_p + k_c4)
    delivered = pump.delivered_flow(q_g, c_p, pp, p_t)
    assert delivered == pytest.approx(supply.check_valve_flow(pp, ps, p_k4, k_c4), rel=1e-12)
    assert delivered - supply.relief_flow(ps, p_t, p_k3, k_r3) == pytest.approx(q, rel=1e-9, abs=1e-12)
    if share == 0.0:
        assert ps > p_k3  # dead-headed: the relief valve takes the pump's whole flow
    assert math.isnan(supply_pressure(1.01 * supply_capacity(sup), sup))


def _steady_state(sp, phi: float, extend: bool):  # type: ignore[no-untyped-def]
    """The state of the paper's rig with stage 2 seated in stage 1, both moving at the operating point."""
    from dathc.model.components import beam as bm
    from dathc.model.components.load_holding import pack as pack_valve
    from dathc.model.components.load_holding import static_opening

    sup, edge, kind, blk = circuit_arrays(sp)
    u = max(sp.command.values) if extend else min(sp.command.values)
    a = sp.cylinder.stage_areas
    g = bm.geometry(sp.beam)
    L0 = float(bm.cylinder_length(0.0, g.l1, g.l2, g.alpha))
    x = float(bm.cylinder_length(phi, g.l1, g.l2, g.alpha)) - L0
    v = 0.0
    for _ in range(3):
        F = float(beam_load(sp, np.array([phi]), np.array([v]))[0])
        sinpsi = float(bm.cylinder_inclination(phi, g.l2, math.atan2(sp.beam.y_o2, sp.beam.x_o2), sp.beam.y_o1, L0 + x))
        m = sp.cylinder.stage_arrays()
        W = 9.80665 * sinpsi * float(np.sum(m["masses"]))
        fric = float(m["coulomb_friction"][0] + m["viscous_friction"][0] * v)
        op = operating_point(group_load(F, W, fric, extend), a.bore[0], a.annulus[0], u, extend, sup, edge, kind, blk)
        v = float(op[0])
    n = 2
    lay = layout(n)
    y = np.zeros(lay.n_states)
    s = 1.0 if extend else -1.0
    y[0], y[1], y[2], y[3] = x, s * v, x, s * v  # stage 2 seated in stage 1 (x2 = x1: its retracted stop)
    c = 2 * n
    ps, pA, pB, p1, p2 = op[1:]
    slot = {name: c + circuit_slot(name) for name in ("p_pump", "p_supply", "p_A", "p_B", "p1", "p2")}
    q_g, c_p, p_t, p_k4, k_c4 = sup[:5]
    y[slot["p_pump"]] = (q_g + c_p * p_t + k_c4 * (ps + p_k4)) / (c_p + k_c4)
    y[slot["p_supply"]], y[slot["p_A"]], y[slot["p_B"]], y[slot["p1"]], y[slot["p2"]] = ps, pA, pB, p1, p2
    y[c + circuit_slot("x_spool")] = u
    _, blk_t = pack_valve(sp.load_holding_valve)
    blk_a = np.array(blk_t)
    y[c + circuit_slot("chi1")] = static_opening(kind, p1, pA, pB, blk_a)
    y[c + circuit_slot("chi2")] = static_opening(kind, p2, pB, pA, blk_a)
    return y, slot, v


@pytest.mark.parametrize("extend, phi_deg", [(True, 20.0), (False, 20.0), (False, 60.0)])
def test_operating_point_is_steady_in_the_compiled_model(extend: bool, phi_deg: float) -> None:
    """Put the operating point into the compiled model: every pressure node's dp/dt is ~0 (relative to
    the rate one full pump flow would give), so the solver's own equations agree with the solve."""
    sp = paper.system(8, "F1")
    y, slot, v = _steady_state(sp, math.radians(phi_deg), extend)
    assert v > 1e-3
    p = pack(sp)
    t = 10.0 if extend else 60.0  # inside the command's extend / retract phase
    tc, uc = np.asarray(sp.command.times, dtype=float), np.asarray(sp.command.values, dtype=float)
    dy = sysm.rhs(t, y, p, tc, uc)
    scale = sp.fluid.beta * sp.pump.geometric_flow / 1e-3  # dp/dt of one pump flow into a litre
    for name in ("p_supply", "p_A", "p_B", "p1", "p2"):
        assert abs(dy[slot[name]]) < 1e-6 * scale, name
