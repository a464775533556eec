"""Quasi-static operating point of the circuit while a group of stages moves at constant speed.

A *group* is stage ``j`` with every stage inside it seated on its retracted stop, the stages
outside it on their outer stops; it moves as one body with cap area ``B_j`` (the bore it slides
in) and rod-side area ``C_j`` (its annulus). At constant speed every pressure node is steady, so
the flows through pump, relief valve, PDCV edges and load-holding valves match the group's
displacement flows ``B_j v`` and ``C_j v``, and the group's axial balance fixes the pressure it
meters out against. This module solves that for one angle: the same component laws as the
compiled model (Eqs. 10-20), with the valves' openings at their static values (the lags settled).
Derivation: ``docs/constraint.md`` §11. All values SI.

Parameters of the kernels, in order:

``sup``: ``(q_g, c_p, p_tank, p_k4, k_c4, p_k3, k_r3)`` pump and supply (Eqs. 10-12);
``edge``: ``(K_v, p_tr_v)`` PDCV edge at full opening (Eqs. 13-14);
``kind, blk``: the load-holding valves (:mod:`dathc.model.components.load_holding`).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.model.components import load_holding as lhv
from dathc.model.components.orifice import pressure_drop

_ITER = 60
"""Bisection steps: the bracket shrinks by 2^-60, below any float's resolution of the speed."""


@njit(cache=True, error_model="numpy")
def supply_pressure(q: float, sup: NDArray[np.float64]) -> float:
    """Supply pressure ``p_s`` [Pa] at which pump, check valve and relief valve deliver ``q`` [m^3/s].

    Pump (Eq. 10, steady) and check valve (Eq. 11) in series give ``q_c(p_s)``, linear in ``p_s``;
    the relief valve (Eq. 12) takes ``k_r3 (p_s - p_o - p_k3)`` above its setting. NaN when the
    pump cannot deliver ``q`` at any pressure above tank.
    """
    q_g, c_p, p_t, p_k4, k_c4, p_k3, k_r3 = sup[0], sup[1], sup[2], sup[3], sup[4], sup[5], sup[6]
    # q_c(p_s) = a - b p_s with the pump outlet eliminated from Eqs. 10-11
    b = k_c4 * c_p / (c_p + k_c4)
    a = k_c4 * (q_g + c_p * p_t - c_p * p_k4) / (c_p + k_c4)
    if q > a - b * p_t:
        return np.nan
    ps = (a - q) / b
    if ps > p_t + p_k3:  # the relief valve is open
        ps = (a - q + k_r3 * (p_t + p_k3)) / (b + k_r3)
    return ps


@njit(cache=True, error_model="numpy")
def supply_capacity(sup: NDArray[np.float64]) -> float:
    """The most the pump and check valve deliver, at a supply pressure of tank [m^3/s]."""
    q_g, c_p, p_k4, k_c4 = sup[0], sup[1], sup[3], sup[4]
    return k_c4 * (q_g - c_p * p_k4) / (c_p + k_c4)


@njit(cache=True, error_model="numpy")
def _valve_inlet(q: float, p_v: float, p_pilot: float, kind: int, blk: NDArray[np.float64]) -> float:
    """Cylinder-port pressure [Pa] at which a load-holding valve passes ``q`` >= 0 from its valve
    port (at ``p_v``) into the cylinder, its opening at the static value. Bisection: the flow falls
    as the cylinder pressure rises."""
    lo, hi = p_v - 1e8, p_v
    for _ in range(_ITER):
        mid = 0.5 * (lo + hi)
        chi = lhv.static_opening(kind, mid, p_v, p_pilot, blk)
        if lhv.valve_flow(chi, p_v, mid, blk) > q:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@njit(cache=True, error_model="numpy")
def _residual(
    v: float, load: float, B: float, C: float, u: float, extend: bool,
    sup: NDArray[np.float64], edge: NDArray[np.float64], kind: int, blk: NDArray[np.float64], out: NDArray[np.float64],
) -> float:  # fmt: skip
    """Metered-out flow the valve passes minus the group's displacement flow [m^3/s] at speed ``v``;
    fills ``out`` with ``p_s, p_A, p_B, p1, p2``. ``load`` is the axial force the pressures must
    balance, ``p1 B - p2 C`` [N]."""
    p_t = sup[2]
    K = abs(u) * edge[0]
    q_cap, q_rod = B * v, C * v
    if extend:  # in through A and valve 1's check, out through valve 2 (piloted by p_A) and B
        ps = supply_pressure(q_cap, sup)
        pA = ps - pressure_drop(K, q_cap, edge[1])
        pB = p_t + pressure_drop(K, q_rod, edge[1])
        p1 = _valve_inlet(q_cap, pA, pB, kind, blk)
        p2 = (p1 * B - load) / C
        chi = lhv.static_opening(kind, p2, pB, pA, blk)
        passed = -lhv.valve_flow(chi, pB, p2, blk)
        metered = q_rod
    else:  # in through B and valve 2's check, out through valve 1 (piloted by p_B) and A
        ps = supply_pressure(q_rod, sup)
        pB = ps - pressure_drop(K, q_rod, edge[1])
        pA = p_t + pressure_drop(K, q_cap, edge[1])
        p2 = _valve_inlet(q_rod, pB, pA, kind, blk)
        p1 = (load + p2 * C) / B
        chi = lhv.static_opening(kind, p1, pA, pB, blk)
        passed = -lhv.valve_flow(chi, pA, p1, blk)
        metered = q_cap
    out[0], out[1], out[2], out[3], out[4] = ps, pA, pB, p1, p2
    return passed - metered


@njit(cache=True, error_model="numpy")
def operating_point(
    load: float, B: float, C: float, u: float, extend: bool,
    sup: NDArray[np.float64], edge: NDArray[np.float64], kind: int, blk: NDArray[np.float64],
) -> NDArray[np.float64]:  # fmt: skip
    """Steady operating point of a group moving under PDCV command ``u``.

    Parameters
    ----------
    load : float
        Axial force the pressures balance, ``p1 B - p2 C`` [N]: the load, the group's weight
        along the axis and its friction (signs in :func:`dathc.model.envelope.group_load`).
    B, C : float
        Cap area and rod-side area of the moving group [m^2].
    u : float
        PDCV command [-], the spool's steady opening.
    extend : bool
        Extending (meter-in on the cap side) or retracting.
    sup, edge, kind, blk
        The circuit (module docstring).

    Returns
    -------
    ndarray
        ``[v, p_s, p_A, p_B, p1, p2]``: speed [m/s] (0 when the valve holds the group, the largest
        speed the supply can feed when the valve passes more), then pressures [Pa].
    """
    out = np.empty(5)
    v_hi = supply_capacity(sup) / (B if extend else C) * (1.0 - 1e-9)
    res = np.empty(6)
    if _residual(1e-9 * v_hi, load, B, C, u, extend, sup, edge, kind, blk, out) <= 0.0:
        res[0] = 0.0  # the valve holds the group: no speed at which it meters the flow out
    elif _residual(v_hi, load, B, C, u, extend, sup, edge, kind, blk, out) >= 0.0:
        res[0] = v_hi  # the valve passes more than the pump can feed: the group overruns the supply
    else:
        lo, hi = 1e-9 * v_hi, v_hi
        for _ in range(_ITER):
            mid = 0.5 * (lo + hi)
            if _residual(mid, load, B, C, u, extend, sup, edge, kind, blk, out) > 0.0:
                lo = mid
            else:
                hi = mid
        res[0] = 0.5 * (lo + hi)
    _residual(max(res[0], 1e-9 * v_hi), load, B, C, u, extend, sup, edge, kind, blk, out)
    res[1:] = out
    return res
