"""Quasi-static operating point of the circuit while a group of stages moves at constant speed.

A *group* is stage ``j`` with every stage inside it seated on its retracted stop, the stages
outside it on their outer stops; it moves as one body with cap area ``B_j`` (the bore it slides
in) and rod-side area ``C_j`` (its annulus). At constant speed every pressure node is steady, so
the flows through pump, relief valve, PDCV edges and load-holding valves match the group's
displacement flows ``B_j v`` and ``C_j v``, and the group's axial balance fixes the pressure it
meters out against. This module solves that for one angle: the same component laws as the
compiled model (Eqs. 10-20), with the valves' openings at their static values (the lags settled).
Derivation: ``docs/constraint.md`` §11. All values SI.

Parameters of the kernels, each array's slots declared once, here:

``sup``: :data:`SUPPLY`, pump and supply (Eqs. 10-12);
``edge``: :data:`EDGE`, the PDCV edge at full opening (Eqs. 13-14);
``kind, blk``: the load-holding valves (:mod:`dathc.model.components.load_holding`).
:func:`operating_point` returns :data:`POINT`.

The roots (the cylinder pressure a valve passes a flow at, the group's speed) are found by Brent's
method on the bracket a bisection would halve, to a few ulps: the same roots as a 60-step bisection
(margins agree to 1e-12 relative) with about a twentieth of the evaluations (some 160 valve
evaluations per operating point instead of some 3700).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.model.components import load_holding as lhv
from dathc.model.components.orifice import pressure_drop

SUPPLY = ("q_g", "c_p", "p_tank", "p_k4", "k_c4", "p_k3", "k_r3")
"""Slots of ``sup``: geometric pump flow [m^3/s], pump leakage coefficient [m^3/(s Pa)], tank pressure,
check valve's cracking pressure [Pa] and coefficient [m^3/(s Pa)], relief valve's setting [Pa] and
coefficient [m^3/(s Pa)] (Eqs. 10-12)."""
EDGE = ("K_v", "p_tr")
"""Slots of ``edge``: the PDCV edge's flow coefficient at full opening and its transition pressure [Pa]."""
PRESSURES = ("p_s", "p_A", "p_B", "p1", "p2")
"""The pressures of an operating point [Pa]: supply, PDCV ports A and B, cap side, rod side."""
POINT = ("v", *PRESSURES)
"""Slots of :func:`operating_point`'s result: the group's speed [m/s], then :data:`PRESSURES`."""
Q_G, C_P, P_T, P_K4, K_C4, P_K3, K_R3 = (SUPPLY.index(n) for n in SUPPLY)
E_K, E_TR = (EDGE.index(n) for n in EDGE)
O_PS, O_PA, O_PB, O_P1, O_P2 = (PRESSURES.index(n) for n in PRESSURES)

_MAXIT = 200
"""Most evaluations of one root search (Brent's method needs 10-40 to reach a few ulps; bisection
alone, its fallback, 60-70)."""
_PRESSURE_TOL = 1e-9
"""Absolute resolution of a pressure root [Pa], besides the relative 2 eps."""
_SPEED_TOL = 1e-15
"""Resolution of the speed root relative to the speed bracket [-], besides the relative 2 eps."""
_EPS = 2.220446049250313e-16
_A, _B, _C, _FA, _FB, _FC, _D, _E = range(8)
"""Slots of a Brent search's state (:func:`_brent_init`)."""


@njit(cache=True, error_model="numpy")
def _brent_init(s: NDArray[np.float64], a: float, fa: float, b: float, fb: float) -> None:
    """Start a root search on ``[a, b]`` with ``f(a)``, ``f(b)`` of opposite signs (state ``s``, 8 slots)."""
    s[_A], s[_FA], s[_B], s[_FB] = a, fa, b, fb
    s[_C], s[_FC] = b, fb
    s[_D] = s[_E] = b - a


@njit(cache=True, error_model="numpy")
def _brent_next(s: NDArray[np.float64], tol: float) -> bool:
    """One step of Brent's method (Brent 1973, ``zero``) in reverse communication: True when
    ``s[_B]`` is the root to ``2 eps |b| + tol / 2``; else ``s[_B]`` is the next point, whose function
    value the caller puts in ``s[_FB]``. The root stays bracketed, so it never does worse than bisection."""
    if (s[_FB] > 0.0 and s[_FC] > 0.0) or (s[_FB] < 0.0 and s[_FC] < 0.0):
        s[_C], s[_FC] = s[_A], s[_FA]
        s[_D] = s[_E] = s[_B] - s[_A]
    if abs(s[_FC]) < abs(s[_FB]):
        s[_A], s[_B], s[_C] = s[_B], s[_C], s[_B]
        s[_FA], s[_FB], s[_FC] = s[_FB], s[_FC], s[_FB]
    tol1 = 2.0 * _EPS * abs(s[_B]) + 0.5 * tol
    xm = 0.5 * (s[_C] - s[_B])
    if abs(xm) <= tol1 or s[_FB] == 0.0:
        return True
    if abs(s[_E]) >= tol1 and abs(s[_FA]) > abs(s[_FB]):
        r1 = s[_FB] / s[_FA]
        if s[_A] == s[_C]:  # secant
            p, q = 2.0 * xm * r1, 1.0 - r1
        else:  # inverse quadratic interpolation
            q0, r2 = s[_FA] / s[_FC], s[_FB] / s[_FC]
            p = r1 * (2.0 * xm * q0 * (q0 - r2) - (s[_B] - s[_A]) * (r2 - 1.0))
            q = (q0 - 1.0) * (r2 - 1.0) * (r1 - 1.0)
        if p > 0.0:
            q = -q
        p = abs(p)
        if 2.0 * p < min(3.0 * xm * q - abs(tol1 * q), abs(s[_E] * q)):
            s[_E], s[_D] = s[_D], p / q
        else:
            s[_D] = s[_E] = xm
    else:
        s[_D] = s[_E] = xm
    s[_A], s[_FA] = s[_B], s[_FB]
    s[_B] += s[_D] if abs(s[_D]) > tol1 else (tol1 if xm > 0.0 else -tol1)
    return False


@njit(cache=True, error_model="numpy")
def supply_pressure(q: float, sup: NDArray[np.float64]) -> float:
    """Supply pressure ``p_s`` [Pa] at which pump, check valve and relief valve deliver ``q`` [m^3/s].

    Pump (Eq. 10, steady) and check valve (Eq. 11) in series give ``q_c(p_s)``, linear in ``p_s``;
    the relief valve (Eq. 12) takes ``k_r3 (p_s - p_o - p_k3)`` above its setting. NaN when the
    pump cannot deliver ``q`` at any pressure above tank.
    """
    q_g, c_p, p_t, p_k4, k_c4, p_k3, k_r3 = sup[Q_G], sup[C_P], sup[P_T], sup[P_K4], sup[K_C4], sup[P_K3], sup[K_R3]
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
    q_g, c_p, p_k4, k_c4 = sup[Q_G], sup[C_P], sup[P_K4], sup[K_C4]
    return k_c4 * (q_g - c_p * p_k4) / (c_p + k_c4)


@njit(cache=True, error_model="numpy")
def _valve_inlet(q: float, p_v: float, p_pilot: float, kind: int, blk: NDArray[np.float64]) -> float:
    """Cylinder-port pressure [Pa] at which a load-holding valve passes ``q`` >= 0 from its valve
    port (at ``p_v``) into the cylinder, its opening at the static value: the flow falls as the
    cylinder pressure rises, so the root is bracketed by ``p_v - 1e8`` and ``p_v`` (the bracket's low
    end when the valve cannot pass ``q`` even there)."""
    lo, hi = p_v - 1e8, p_v
    f_lo = _passed(lo, q, p_v, p_pilot, kind, blk)
    if f_lo <= 0.0:
        return lo
    f_hi = _passed(hi, q, p_v, p_pilot, kind, blk)
    if f_hi > 0.0:
        return hi
    s = np.empty(8)
    _brent_init(s, lo, f_lo, hi, f_hi)
    for _ in range(_MAXIT):
        if _brent_next(s, _PRESSURE_TOL):
            break
        s[_FB] = _passed(s[_B], q, p_v, p_pilot, kind, blk)
    return s[_B]


@njit(cache=True, error_model="numpy")
def _passed(p: float, q: float, p_v: float, p_pilot: float, kind: int, blk: NDArray[np.float64]) -> float:
    """Flow a load-holding valve passes into the cylinder at cylinder pressure ``p`` less ``q`` [m^3/s]."""
    chi = lhv.static_opening(kind, p, p_v, p_pilot, blk)
    return lhv.valve_flow(chi, p_v, p, blk) - q


@njit(cache=True, error_model="numpy")
def _residual(
    v: float, load: float, B: float, C: float, u: float, extend: bool,
    sup: NDArray[np.float64], edge: NDArray[np.float64], kind: int, blk: NDArray[np.float64], out: NDArray[np.float64],
) -> float:  # fmt: skip
    """Metered-out flow the valve passes minus the group's displacement flow [m^3/s] at speed ``v``;
    fills ``out`` with :data:`PRESSURES`. ``load`` is the axial force the pressures must
    balance, ``p1 B - p2 C`` [N]."""
    p_t = sup[P_T]
    K = abs(u) * edge[E_K]
    q_cap, q_rod = B * v, C * v
    if extend:  # in through A and valve 1's check, out through valve 2 (piloted by p_A) and B
        ps = supply_pressure(q_cap, sup)
        pA = ps - pressure_drop(K, q_cap, edge[E_TR])
        pB = p_t + pressure_drop(K, q_rod, edge[E_TR])
        p1 = _valve_inlet(q_cap, pA, pB, kind, blk)
        p2 = (p1 * B - load) / C
        chi = lhv.static_opening(kind, p2, pB, pA, blk)
        passed = -lhv.valve_flow(chi, pB, p2, blk)
        metered = q_rod
    else:  # in through B and valve 2's check, out through valve 1 (piloted by p_B) and A
        ps = supply_pressure(q_rod, sup)
        pB = ps - pressure_drop(K, q_rod, edge[E_TR])
        pA = p_t + pressure_drop(K, q_cap, edge[E_TR])
        p2 = _valve_inlet(q_rod, pB, pA, kind, blk)
        p1 = (load + p2 * C) / B
        chi = lhv.static_opening(kind, p1, pA, pB, blk)
        passed = -lhv.valve_flow(chi, pA, p1, blk)
        metered = q_cap
    out[O_PS], out[O_PA], out[O_PB], out[O_P1], out[O_P2] = ps, pA, pB, p1, p2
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
        :data:`POINT`: the speed [m/s] (0 when the valve holds the group, the largest speed the
        supply can feed when the valve passes more), then :data:`PRESSURES` [Pa].
    """
    out = np.empty(len(PRESSURES))
    v_hi = supply_capacity(sup) / (B if extend else C) * (1.0 - 1e-9)
    v_lo = 1e-9 * v_hi
    res = np.empty(len(POINT))
    r_lo = _residual(v_lo, load, B, C, u, extend, sup, edge, kind, blk, out)
    r_hi = _residual(v_hi, load, B, C, u, extend, sup, edge, kind, blk, out) if r_lo > 0.0 else 0.0
    if r_lo <= 0.0:
        v = 0.0  # the valve holds the group: no speed at which it meters the flow out
    elif r_hi >= 0.0:
        v = v_hi  # the valve passes more than the pump can feed: the group overruns the supply
    else:
        s = np.empty(8)
        _brent_init(s, v_lo, r_lo, v_hi, r_hi)
        for _ in range(_MAXIT):
            if _brent_next(s, _SPEED_TOL * v_hi):
                break
            s[_FB] = _residual(s[_B], load, B, C, u, extend, sup, edge, kind, blk, out)
        v = s[_B]
    _residual(max(v, v_lo), load, B, C, u, extend, sup, edge, kind, blk, out)
    res[0] = v
    res[1:] = out
    return res


@njit(cache=True, error_model="numpy")
def operating_points(
    loads: NDArray[np.float64], B: float, C: float, u: float, extend: bool,
    sup: NDArray[np.float64], edge: NDArray[np.float64], kind: int, blk: NDArray[np.float64],
) -> NDArray[np.float64]:  # fmt: skip
    """:func:`operating_point` at each of ``loads`` [N] in one compiled loop: one row of :data:`POINT` per load."""
    res = np.empty((loads.size, len(POINT)))
    for i in range(loads.size):
        res[i] = operating_point(loads[i], B, C, u, extend, sup, edge, kind, blk)
    return res
