"""Two-stage double-acting telescopic cylinder (Eqs. 1-2, 21-30).

``x1`` is stage 1's displacement from the barrel, ``x2`` stage 2's (both from full
retraction), ``x_rel = x2 - x1``. Pressure ``p1`` acts on chambers 1 and 3 (areas S1 and
S3), ``p2`` on chambers 2 and 4 (areas S2 and S4). Forces are positive outward (extending).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from numba import njit

from dathc.model.components._validate import require_positive
from dathc.model.constraint import Areas, areas, validate_diameters


@dataclass(frozen=True)
class CylinderParameters:
    """Telescopic cylinder.

    Attributes
    ----------
    d1, d2, d3, d4 : float
        Barrel bore, rod-1 (tube) outer diameter, tube bore (piston 2), rod-2 diameter [m]. Table 3.
    x1max : float
        Stroke of stage 1 [m]. Table 1: 911 mm.
    x12max : float
        Stroke of stage 2 relative to stage 1 [m]. Table 1: 848 mm.
    m1, m2 : float
        Stage masses [kg]. Assumed: 120 and 60, steel tube and rod of the Table 3 sizes about 1 m
        long; much less than the beam, as the paper's assumption (a) says. The same for every case.
    F_coul1, F_coul2 : float
        Coulomb friction of barrel-stage 1 and stage 1-stage 2 seals [N] (Eqs. 27-28). Assumed:
        2000 and 1500, about 0.3 % of the 21 MPa force of a 220 mm bore (Tran et al. 2012 measured
        comparable seal friction on smaller cylinders).
    k_f1, k_f2 : float
        Viscous friction coefficients [N s/m] (Eqs. 27-28). Assumed: 1e4.
    v_s : float
        Velocity scale of the smoothed Coulomb sign, ``tanh(v/v_s)`` [m/s]. Assumed: 1e-3; stiction
        equal to Coulomb friction and no Stribeck effect, as the paper assumes.
    K01, K12 : float
        End-stop contact stiffnesses [N/m] (Eqs. 29-30). Assumed: 1e9, a steel stop ring.
    c01, c12 : float
        End-stop damping [N s/m] (Eqs. 29-30). Assumed: 2e6.
    delta_c : float
        Penetration over which the stop damping builds up [m]. Assumed: 1e-4, a tenth of a
        millimetre, so the contact force is continuous (see :func:`stop_force`).
    V_dead1, V_dead2 : float
        Dead volume plus hose between counterbalance valve and cylinder, cap and rod side [m^3]
        (V10, and V20 less the stroke volumes, Eqs. 22, 24). Assumed: 0.5e-3, valves mounted on the
        cylinder.
    """

    d1: float
    d2: float
    d3: float
    d4: float
    x1max: float = 0.911
    x12max: float = 0.848
    m1: float = 120.0
    m2: float = 60.0
    F_coul1: float = 2000.0
    F_coul2: float = 1500.0
    k_f1: float = 1e4
    k_f2: float = 1e4
    v_s: float = 1e-3
    K01: float = 1e9
    K12: float = 1e9
    c01: float = 2e6
    c12: float = 2e6
    delta_c: float = 1e-4
    V_dead1: float = 0.5e-3
    V_dead2: float = 0.5e-3

    def __post_init__(self) -> None:
        validate_diameters(self.d1, self.d2, self.d3, self.d4)
        require_positive(self, "cylinder")

    @cached_property
    def areas(self) -> Areas:
        """S1-S4 [m^2]."""
        return areas(self.d1, self.d2, self.d3, self.d4)

    @property
    def V10(self) -> float:
        """Cap-side volume at full retraction V10 [m^3] (Eq. 22)."""
        return self.V_dead1

    @property
    def V20(self) -> float:
        """Rod-side volume at full retraction V20 [m^3] (Eq. 24): stroke volumes plus dead volume."""
        a = self.areas
        return self.x1max * a.S2 + self.x12max * a.S4 + self.V_dead2


@njit(cache=True, error_model="numpy")
def volumes(x1: float, x2: float, S1: float, S2: float, S3: float, S4: float, V10: float, V20: float):  # type: ignore[no-untyped-def]
    """Eqs. 22 and 24: ``V1 = x1 (S1 + S3) + (x2 - x1) S3 + V10``, ``V2 = -x1 S2 - (x2 - x1) S4 + V20`` [m^3]."""
    return x1 * (S1 + S3) + (x2 - x1) * S3 + V10, -x1 * S2 - (x2 - x1) * S4 + V20


@njit(cache=True, error_model="numpy")
def volume_rates(v1: float, v2: float, S1: float, S2: float, S3: float, S4: float):  # type: ignore[no-untyped-def]
    """Displacement flows of Eqs. 21 and 23 [m^3/s]: ``dV1/dt = v1 S1 + v2 S3``, ``dV2/dt = -v1 (S2 - S4) - v2 S4``."""
    return v1 * S1 + v2 * S3, -v1 * (S2 - S4) - v2 * S4


@njit(cache=True, error_model="numpy")
def friction(v: float, F_coul: float, k_f: float, v_s: float) -> float:
    """Eqs. 27-28: ``f = F_coul tanh(v / v_s) + k_f v`` [N], opposing the relative velocity ``v``.

    The paper writes ``F_coul + k_f v``; the Coulomb part follows the sign of the relative
    velocity, smoothed over ``v_s``.
    """
    return F_coul * math.tanh(v / v_s) + k_f * v


@njit(cache=True, error_model="numpy")
def stop_force(x: float, v: float, x_max: float, K: float, c: float, delta_c: float) -> float:
    """One-sided end-stop force on the moving part [N], positive outward (Eqs. 29-30).

    Beyond the outer stop (penetration ``delta = x - x_max > 0``) ``-(K delta + c_eff v)``, below
    the inner stop (``delta = -x > 0``) ``+(K delta - c_eff v)``; clipped so the stop pushes and
    never pulls. Eq. 29 applies the full damping ``c`` from first touch, which makes the force
    jump by ``c v`` at contact; here the damping grows over the first ``delta_c`` of
    penetration, ``c_eff = c min(1, delta/delta_c)``, so the force is continuous and the
    integrator's error control stays effective.
    """
    if x > x_max:
        d = x - x_max
        f = -(K * d + c * min(1.0, d / delta_c) * v)
        return f if f < 0.0 else 0.0
    if x < 0.0:
        d = -x
        f = K * d - c * min(1.0, d / delta_c) * v
        return f if f > 0.0 else 0.0
    return 0.0


@njit(cache=True, error_model="numpy")
def hydraulic_forces(p1: float, p2: float, S1: float, S2: float, S3: float, S4: float):  # type: ignore[no-untyped-def]
    """Pressure forces on stage 1 and stage 2 [N], positive outward (Eqs. 1-2).

    Stage 1: ``p1 S1 + p2 S4 - p2 S2``; stage 2: ``p1 S3 - p2 S4``.
    """
    return p1 * S1 + p2 * (S4 - S2), p1 * S3 - p2 * S4
