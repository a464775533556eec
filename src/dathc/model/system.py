"""Assembly of the erecting system of the paper's Fig. 5: connects the components.

The right-hand side has one documented signature, ``rhs(t, y, p, tc, uc) -> dy/dt``:

* ``t`` time [s]; ``y`` the state (slots named in :mod:`dathc.model.state`);
* ``p`` the packed parameter vector (:func:`pack`, slots named ``K_*`` below), SI;
* ``tc, uc`` the PDCV command profile, piecewise linear through the points ``(tc[i], uc[i])``.

Physics lives in :mod:`dathc.model.components`; this module only wires flows and forces between
the pump node, supply node, PDCV ports A and B, and the cylinder's two chamber groups, and
couples the beam to stage 2 through the moment arm ``dL/dphi`` (no algebraic loop: the beam's
inertia ``J`` is reflected onto stage 2 as the mass ``J / (dL/dphi)^2``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.errors import DesignError
from dathc.model.components import beam as bm
from dathc.model.components import counterbalance as cbv
from dathc.model.components import cylinder as cyl
from dathc.model.components import directional_valve as pdcv
from dathc.model.components import pump as pmp
from dathc.model.components import supply as sup
from dathc.model.components.beam import STANDARD_GRAVITY, BeamParameters, cylinder_length, geometry
from dathc.model.components.counterbalance import CounterbalanceParameters
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.components.directional_valve import DirectionalValveParameters
from dathc.model.components.fluid import FluidParameters, effective_bulk_modulus
from dathc.model.components.pump import PumpParameters
from dathc.model.components.supply import SupplyParameters
from dathc.model.state import CHI1, CHI2, N_STATES, P1, P2, P_A, P_B, P_PUMP, P_S, V1, V2, X1, X2, XS


@dataclass(frozen=True)
class CommandProfile:
    """PDCV command ``u(t)``, piecewise linear through the points; a repeated time is a step.

    Attributes
    ----------
    times : tuple of float
        Non-decreasing times [s], starting at 0. Paper §4.1: extend from 0 to 50 s, retract from 50 s
        to 100 s.
    values : tuple of float
        Command at each time [-], in [-1, 1]; positive extends. Paper §4.1: +100 % while extending;
        -20 % while retracting is assumed (the paper gives no retraction amplitude).
    """

    times: tuple[float, ...] = (0.0, 50.0, 50.0, 100.0)
    values: tuple[float, ...] = (1.0, 1.0, -0.2, -0.2)

    def __post_init__(self) -> None:
        if len(self.times) != len(self.values) or len(self.times) < 2:
            raise DesignError("command: times and values must have the same length, at least 2")
        for i, (t, u) in enumerate(zip(self.times, self.values, strict=True)):
            if not (math.isfinite(t) and math.isfinite(u)):
                raise DesignError(f"command[{i}]: time and value must be finite")
            if not -1.0 <= u <= 1.0:
                raise DesignError(f"command[{i}]: value {u:g} must lie in [-1, 1]")
        if self.times[0] != 0.0:
            raise DesignError(f"command[0]: the first time must be 0 s, got {self.times[0]:g} s")
        for i in range(1, len(self.times)):
            if self.times[i] < self.times[i - 1]:
                raise DesignError(
                    f"command[{i}]: times must not decrease ({self.times[i]:g} s after {self.times[i - 1]:g} s)"
                )
        if not self.times[-1] > 0:
            raise DesignError("command: the last time must be after 0 s")

    @property
    def t_end(self) -> float:
        """End of the profile [s]."""
        return self.times[-1]

    def breakpoints(self) -> list[float]:
        """Distinct times where the integrator restarts [s]."""
        return sorted(set(self.times))

    def arrays(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(tc, uc)`` for the right-hand side."""
        return np.asarray(self.times, dtype=float), np.asarray(self.values, dtype=float)


@dataclass(frozen=True)
class SystemParameters:
    """The whole erecting system: one frozen parameter object per component."""

    cylinder: CylinderParameters
    beam: BeamParameters
    fluid: FluidParameters = field(default_factory=FluidParameters)
    pump: PumpParameters = field(default_factory=PumpParameters)
    supply: SupplyParameters = field(default_factory=SupplyParameters)
    pdcv: DirectionalValveParameters = field(default_factory=DirectionalValveParameters)
    counterbalance: CounterbalanceParameters = field(default_factory=CounterbalanceParameters)
    command: CommandProfile = field(default_factory=CommandProfile)


# Slots of the packed parameter vector.
K_BETA, K_PT, K_PLOW, K_DPLOW, K_EPS = 0, 2, 3, 4, 5  # slot 1 unused
K_QG, K_CP, K_VP = 6, 7, 8
K_PK4, K_KC4, K_PK3, K_KR3, K_VR = 9, 10, 11, 12, 13
K_KV, K_TAU, K_PTR = 14, 15, 16
K_PMK, K_DPO, K_KAP, K_KM, K_PCK, K_KC, K_TAUM, K_VCV, K_PTRM = 17, 18, 19, 20, 21, 22, 23, 24, 25
K_S1, K_S2, K_S3, K_S4, K_V10, K_V20, K_X1M, K_X12M = 26, 27, 28, 29, 30, 31, 32, 33
K_M1, K_M2, K_FC1, K_FC2, K_KF1, K_KF2, K_VS = 34, 35, 36, 37, 38, 39, 40
K_K01, K_K12, K_C01, K_C12 = 41, 42, 43, 44
K_L1, K_L2, K_ALPHA, K_LG, K_THETA, K_G, K_J, K_L0, K_PHIMAX, K_KST, K_CST, K_B2, K_YO1 = (
    45,
    46,
    47,
    48,
    49,
    50,
    51,
    52,
    53,
    54,
    55,
    56,
    57,
)
K_DC, K_DCB = 58, 59
N_PARAMS = 60


def pack(sp: SystemParameters) -> NDArray[np.float64]:
    """Pack a :class:`SystemParameters` into the SI parameter vector of :func:`rhs`."""
    p = np.zeros(N_PARAMS)
    f, pu, s, v, c, cy, b = sp.fluid, sp.pump, sp.supply, sp.pdcv, sp.counterbalance, sp.cylinder, sp.beam
    p[K_BETA], p[K_PT], p[K_PLOW], p[K_DPLOW], p[K_EPS] = f.beta, f.p_tank, f.p_low, f.dp_low, f.eps
    p[K_QG], p[K_CP], p[K_VP] = pu.geometric_flow, pu.c_p, pu.V_p
    p[K_PK4], p[K_KC4], p[K_PK3], p[K_KR3], p[K_VR] = s.p_k4, s.k_c4, s.p_k3, s.k_r3, s.V_r
    p[K_KV], p[K_TAU], p[K_PTR] = v.K_v, v.tau, v.p_tr
    p[K_PMK], p[K_DPO], p[K_KAP], p[K_KM] = c.p_mk, c.dp_open, c.kappa, c.K_m
    p[K_PCK], p[K_KC], p[K_TAUM], p[K_VCV], p[K_PTRM] = c.p_ck, c.k_c, c.tau_m, c.V_line, c.p_tr
    a = cy.areas
    p[K_S1], p[K_S2], p[K_S3], p[K_S4], p[K_V10], p[K_V20] = a.S1, a.S2, a.S3, a.S4, cy.V10, cy.V20
    p[K_X1M], p[K_X12M], p[K_M1], p[K_M2] = cy.x1max, cy.x12max, cy.m1, cy.m2
    p[K_FC1], p[K_FC2], p[K_KF1], p[K_KF2], p[K_VS] = cy.F_coul1, cy.F_coul2, cy.k_f1, cy.k_f2, cy.v_s
    p[K_K01], p[K_K12], p[K_C01], p[K_C12], p[K_DC] = cy.K01, cy.K12, cy.c01, cy.c12, cy.delta_c
    g = geometry(b)
    p[K_L1], p[K_L2], p[K_ALPHA], p[K_LG], p[K_THETA] = g.l1, g.l2, g.alpha, g.l_g, g.theta
    p[K_G], p[K_J], p[K_L0] = b.G, b.inertia, float(cylinder_length(0.0, g.l1, g.l2, g.alpha))
    p[K_PHIMAX], p[K_KST], p[K_CST], p[K_DCB] = b.phi_max, b.K_stop, b.c_stop, b.delta_c
    p[K_B2], p[K_YO1] = math.atan2(b.y_o2, b.x_o2), b.y_o1
    return p


@njit(cache=True, error_model="numpy")
def command(t: float, tc: NDArray[np.float64], uc: NDArray[np.float64]) -> float:
    """PDCV command at ``t``, piecewise linear through ``(tc, uc)`` (right-continuous at steps).

    The segment is found by bisection (``np.searchsorted``), O(log n) in the number of points:
    ``i`` is the last point with ``tc[i] <= t``.
    """
    n = tc.shape[0]
    if t <= tc[0]:
        return uc[0]
    i = np.searchsorted(tc, t, side="right") - 1
    if i >= n - 1:
        return uc[n - 1]
    dt = tc[i + 1] - tc[i]
    if dt <= 0.0:
        return uc[i + 1]
    return uc[i] + (uc[i + 1] - uc[i]) * (t - tc[i]) / dt


@njit(cache=True, error_model="numpy")
def evaluate(
    t: float,
    y: NDArray[np.float64],
    p: NDArray[np.float64],
    tc: NDArray[np.float64],
    uc: NDArray[np.float64],
    out: NDArray[np.float64],
) -> None:
    """Fill ``out`` with ``dy/dt`` and ``out[N_STATES:]`` with the diagnostic outputs.

    Outputs, in order: ``F`` load on the cylinder [N] (Eq. 31 plus any stop reaction),
    ``q_pump`` [m^3/s] (Eq. 10), ``q1``, ``q2`` flows into ports 1 and 2 [m^3/s] (Eqs. 15, 20),
    ``F01``, ``F12`` end-stop forces [N] (Eqs. 29-30, outward positive on the moving part),
    ``f01``, ``f12`` friction forces [N] (Eqs. 27-28, paper's sign), ``phi`` [rad], ``u`` [-],
    ``sin_psi`` cylinder inclination [-], ``m_eff`` mass reflected onto stage 2 [kg].
    """
    x1, v1, x2, v2 = y[X1], y[V1], y[X2], y[V2]
    pp, ps, pA, pB, p1, p2 = y[P_PUMP], y[P_S], y[P_A], y[P_B], y[P1], y[P2]
    xs, chi1, chi2 = y[XS], y[CHI1], y[CHI2]
    pt = p[K_PT]
    S1, S2, S3, S4 = p[K_S1], p[K_S2], p[K_S3], p[K_S4]
    u = command(t, tc, uc)

    # pump, check valve and relief valve (Eqs. 10-12)
    q_pump = pmp.delivered_flow(p[K_QG], p[K_CP], pp, pt)
    q_check = sup.check_valve_flow(pp, ps, p[K_PK4], p[K_KC4])
    q_relief = sup.relief_flow(ps, pt, p[K_PK3], p[K_KR3])

    # PDCV (Eqs. 13-14): flows out of ports A and B, flow drawn from P
    q_A, q_B, q_P = pdcv.port_flows(xs, ps, pA, pB, pt, p[K_KV], p[K_PTR])

    # counterbalance valves (Eqs. 15-19): left between A and port 1 piloted by p_B, right mirrored
    q1 = cbv.valve_flow(chi1, pA, p1, p[K_KM], p[K_PTRM], p[K_PCK], p[K_KC])
    q2 = cbv.valve_flow(chi2, pB, p2, p[K_KM], p[K_PTRM], p[K_PCK], p[K_KC])

    # cylinder volumes (Eqs. 21-24)
    V1c, V2c = cyl.volumes(x1, x2, S1, S2, S3, S4, p[K_V10], p[K_V20])
    dV1, dV2 = cyl.volume_rates(v1, v2, S1, S2, S3, S4)

    # mechanics: friction (27-28), stops (29-30), pressure forces (1-2), beam (31)
    vrel = v2 - v1
    f01 = cyl.friction(v1, p[K_FC1], p[K_KF1], p[K_VS])
    f21 = cyl.friction(vrel, p[K_FC2], p[K_KF2], p[K_VS])  # on stage 2, opposing vrel
    F01 = cyl.stop_force(x1, v1, p[K_X1M], p[K_K01], p[K_C01], p[K_DC])
    F12 = cyl.stop_force(x2 - x1, vrel, p[K_X12M], p[K_K12], p[K_C12], p[K_DC])
    Fh1, Fh2 = cyl.hydraulic_forces(p1, p2, S1, S2, S3, S4)

    phi, dphi, L_phi, L_phiphi, L = bm.stroke_kinematics(x2, v2, p[K_L1], p[K_L2], p[K_ALPHA], p[K_L0])
    M_g = p[K_G] * p[K_LG] * math.cos(phi + p[K_THETA])
    # support at 0 and upright stop: the same one-sided law as the cylinder's end stops
    M_stop = cyl.stop_force(phi, dphi, p[K_PHIMAX], p[K_KST], p[K_CST], p[K_DCB])
    sin_psi = bm.cylinder_inclination(phi, p[K_L2], p[K_B2], p[K_YO1], L)
    Fg1 = p[K_M1] * STANDARD_GRAVITY * sin_psi
    Fg2 = p[K_M2] * STANDARD_GRAVITY * sin_psi
    J = p[K_J]
    m_eff = p[K_M2] + J / (L_phi * L_phi)
    a2 = (Fh2 + F12 - f21 - Fg2 + J * L_phiphi * dphi * dphi / (L_phi * L_phi) - (M_g - M_stop) / L_phi) / m_eff
    a1 = (Fh1 - F12 + f21 - f01 + F01 - Fg1) / p[K_M1]
    phi_dd = (a2 - L_phiphi * dphi * dphi) / L_phi
    F = (J * phi_dd + M_g - M_stop) / L_phi

    # pressure build-up in each volume node (Eqs. 10, 12, 20, 21, 23)
    beta, plow, dplow, eps = p[K_BETA], p[K_PLOW], p[K_DPLOW], p[K_EPS]
    out[X1] = v1
    out[V1] = a1
    out[X2] = v2
    out[V2] = a2
    out[P_PUMP] = effective_bulk_modulus(pp, beta, plow, dplow, eps) / p[K_VP] * (q_pump - q_check)
    out[P_S] = effective_bulk_modulus(ps, beta, plow, dplow, eps) / p[K_VR] * (q_check - q_relief - q_P)
    out[P_A] = effective_bulk_modulus(pA, beta, plow, dplow, eps) / p[K_VCV] * (q_A - q1)
    out[P_B] = effective_bulk_modulus(pB, beta, plow, dplow, eps) / p[K_VCV] * (q_B - q2)
    out[P1] = effective_bulk_modulus(p1, beta, plow, dplow, eps) / V1c * (q1 - dV1)
    out[P2] = effective_bulk_modulus(p2, beta, plow, dplow, eps) / V2c * (q2 - dV2)
    out[XS] = pdcv.spool_rate(u, xs, p[K_TAU])
    out[CHI1] = cbv.opening_rate(chi1, p1, pB, p[K_PMK], p[K_DPO], p[K_KAP], p[K_TAUM])
    out[CHI2] = cbv.opening_rate(chi2, p2, pA, p[K_PMK], p[K_DPO], p[K_KAP], p[K_TAUM])

    n = N_STATES
    out[n + 0] = F
    out[n + 1] = q_pump
    out[n + 2] = q1
    out[n + 3] = q2
    out[n + 4] = F01
    out[n + 5] = F12
    out[n + 6] = -f01  # paper's f01: inward on stage 1 when it moves out
    out[n + 7] = -f21  # paper's f12 = F_coul2 + k_f2 (v1 - v2)
    out[n + 8] = phi
    out[n + 9] = u
    out[n + 10] = sin_psi
    out[n + 11] = m_eff


N_OUTPUTS = 12
OUTPUT_NAMES = ("F", "q_pump", "q1", "q2", "F01", "F12", "f01", "f12", "phi", "u", "sin_psi", "m_eff")


@njit(cache=True, error_model="numpy")
def rhs(
    t: float, y: NDArray[np.float64], p: NDArray[np.float64], tc: NDArray[np.float64], uc: NDArray[np.float64]
) -> NDArray[np.float64]:
    """``dy/dt`` of the erecting system (Eqs. 10-35); see the module docstring for the signature."""
    out = np.empty(N_STATES + N_OUTPUTS)
    evaluate(t, y, p, tc, uc, out)
    return out[:N_STATES].copy()


@njit(cache=True, error_model="numpy")
def jacobian(
    t: float,
    y: NDArray[np.float64],
    p: NDArray[np.float64],
    tc: NDArray[np.float64],
    uc: NDArray[np.float64],
    scale: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Compiled forward-difference Jacobian ``d(dy/dt)/dy`` [N_STATES x N_STATES].

    Step ``h_j = 1e-7 max(|y_j|, scale_j)``; all evaluations run compiled, in one call.
    """
    n = N_STATES
    out0 = np.empty(n + N_OUTPUTS)
    out1 = np.empty(n + N_OUTPUTS)
    evaluate(t, y, p, tc, uc, out0)
    jac = np.empty((n, n))
    yp = y.copy()
    for j in range(n):
        h = 1e-7 * max(abs(y[j]), scale[j])
        yp[j] = y[j] + h
        evaluate(t, yp, p, tc, uc, out1)
        for i in range(n):
            jac[i, j] = (out1[i] - out0[i]) / h
        yp[j] = y[j]
    return jac


@njit(cache=True, error_model="numpy")
def outputs(
    t: NDArray[np.float64],
    Y: NDArray[np.float64],
    p: NDArray[np.float64],
    tc: NDArray[np.float64],
    uc: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Derivatives and outputs along a solution: ``Y`` is [n_t x N_STATES]; returns [n_t x (N_STATES + N_OUTPUTS)]."""
    m = t.shape[0]
    res = np.empty((m, N_STATES + N_OUTPUTS))
    for k in range(m):
        evaluate(t[k], Y[k], p, tc, uc, res[k])
    return res


N_AUDIT = 4
AUDIT_NAMES = ("Q1", "Q2", "C1", "C2")
"""Audit quadratures: oil volume through ports 1 and 2 [m^3] and compression volumes [m^3]."""


@njit(cache=True, error_model="numpy")
def rhs_audit(
    t: float, y: NDArray[np.float64], p: NDArray[np.float64], tc: NDArray[np.float64], uc: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Right-hand side extended by four audit quadratures (for the oil-volume balance check).

    ``dQ1/dt = q1``, ``dQ2/dt = q2`` (flows into ports 1 and 2) and ``dC/dt = V/beta_eff(p) dp/dt``
    for each chamber group; the model's states are ``y[:N_STATES]`` and do not depend on them.
    """
    n = N_STATES
    out = np.empty(n + N_OUTPUTS)
    evaluate(t, y[:n], p, tc, uc, out)
    res = np.empty(n + N_AUDIT)
    res[:n] = out[:n]
    V1c, V2c = cyl.volumes(y[X1], y[X2], p[K_S1], p[K_S2], p[K_S3], p[K_S4], p[K_V10], p[K_V20])
    b1 = effective_bulk_modulus(y[P1], p[K_BETA], p[K_PLOW], p[K_DPLOW], p[K_EPS])
    b2 = effective_bulk_modulus(y[P2], p[K_BETA], p[K_PLOW], p[K_DPLOW], p[K_EPS])
    res[n + 0] = out[n + 2]
    res[n + 1] = out[n + 3]
    res[n + 2] = V1c / b1 * out[P1]
    res[n + 3] = V2c / b2 * out[P2]
    return res


def initial_state(sp: SystemParameters) -> NDArray[np.float64]:
    """Beam at rest on its support, cylinder fully retracted, circuit at tank pressure, valves shut.

    The stage positions are the static equilibrium on the contacts (support, end stops) under
    gravity, so the run starts without an artificial settling transient.
    """
    from scipy.optimize import fsolve

    y0 = np.zeros(N_STATES)
    y0[[P_PUMP, P_S, P_A, P_B, P1, P2]] = sp.fluid.p_tank
    p = pack(sp)
    tc, uc = np.array([0.0, 1.0]), np.array([0.0, 0.0])
    out = np.empty(N_STATES + N_OUTPUTS)

    def accelerations(x: NDArray[np.float64]) -> NDArray[np.float64]:
        y = y0.copy()
        y[X1], y[X2] = x[0] * 1e-6, x[1] * 1e-6
        evaluate(0.0, y, p, tc, uc, out)
        return np.array([out[V1], out[V2]])

    sol, _, ier, _ = fsolve(accelerations, np.array([-1.0, -2.0]), full_output=True, xtol=1e-12)
    if ier == 1 and np.all(np.abs(sol) < 1e4):  # micrometres: a sane penetration
        y0[X1], y0[X2] = sol[0] * 1e-6, sol[1] * 1e-6
    return y0
