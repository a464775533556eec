"""Double-acting telescopic cylinder of N stages (Eqs. 1-2, 21-30, generalised to N stages).

Stages k = 1..N, outer to inner; ``x[k-1]`` is stage k's displacement from the barrel, from full
retraction (for N = 2 the paper's ``x1`` and ``x2``), so stage k's stroke relative to stage k-1 is
``x_k - x_(k-1)`` with ``x_0 = 0``. The cap pressure ``p1`` acts on every piston ring, the rod-side
pressure ``p2`` on every annulus (all cap chambers connected, all annulus chambers connected).
Areas, as in :mod:`dathc.model.nstage` and ``docs/constraint.md`` [m^2]:

* ``B_k = pi d(2k-1)^2 / 4``, the bore stage k slides in;
* ``A_k = B_k - B_(k+1)`` (``A_N = B_N``), the piston-k ring under ``p1``;
* ``C_k = pi (d(2k-1)^2 - d(2k)^2) / 4``, the stage-k annulus under ``p2`` (``C_(N+1) = 0``).

For N = 2: ``A_1 = S1``, ``A_2 = S3``, ``C_1 = S2``, ``C_2 = S4``. Forces are positive outward
(extending). The compiled functions take the area and stage arrays; they loop over the stages.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.errors import DesignError
from dathc.model.components._param import declared, documented, param
from dathc.model.components._ranges import STROKE, VOLUME
from dathc.model.components._validate import require_positive
from dathc.model.constraint import DIAMETER_MAX, DIAMETER_MIN, validate_diameters
from dathc.model.nstage import STAGES_MAX, STAGES_MIN, StageAreas, stage_areas

PAPER_STROKES = (0.911, 0.848)
"""Strokes of the paper's two stages [m]. Table 1: x1max = 911 mm, x12max = 848 mm."""
PAPER_MASSES = (120.0, 60.0)
"""Stage masses of the paper's rig [kg]. Assumed: steel tube and rod of the Table 3 sizes about 1 m
long; much less than the beam, as the paper's assumption (a) says."""
COULOMB_OUTER, COULOMB_INNER = 2000.0, 1500.0
"""Default Coulomb friction [N]: barrel-stage 1 seals, and every inner stage's seals."""
VISCOUS, STOP_STIFFNESS, STOP_DAMPING = 1e4, 1e9, 2e6
"""Default viscous friction [N s/m], end-stop stiffness [N/m] and damping [N s/m] of each stage."""

_PER_STAGE = ("strokes", "masses", "coulomb_friction", "viscous_friction", "stop_stiffness", "stop_damping")


@documented
@dataclass(frozen=True)
class CylinderParameters:
    """Telescopic cylinder of N = 2..6 stages, stage tuples outer to inner; every field declared once
    (:func:`param`; a stage tuple's range is that of each element)."""

    diameters: tuple[float, ...] = param(
        unit="m", display="mm", low=DIAMETER_MIN, high=DIAMETER_MAX,
        meaning="2N diameters, outer to inner: barrel bore, stage-1 outer diameter, stage-1 bore, ..., stage-N rod, "
        f"for N = {STAGES_MIN} to {STAGES_MAX} stages",
        source="for two stages d1-d4 (Table 3)",
        keys=(("d1", "barrel bore; Table 3"), ("d2", "rod-1 (tube) outer diameter; Table 3"),
              ("d3", "tube bore (piston 2); Table 3"), ("d4", "rod-2 diameter; Table 3")),
        doc="2N diameters, outer to inner [m]: barrel bore, stage-1 outer diameter, stage-1 bore, ..., stage-N "
        "rod. For N = 2 the paper's d1-d4 (Table 3).",
    )  # fmt: skip
    strokes: tuple[float, ...] = param(
        (), unit="m", display="mm", low=STROKE[0], high=STROKE[1], bounds="(]",
        meaning="stroke of each stage relative to the one outside it", source="for two stages x1max, x12max (Table 1)",
        keys=(("x1max", "stroke of stage 1; Table 1"), ("x12max", "stroke of stage 2 relative to stage 1; Table 1")),
        doc="Stroke of each stage relative to the one outside it [m]. For N = 2 default Table 1's 911 and 848 mm; "
        "required for other N.",
    )  # fmt: skip
    masses: tuple[float, ...] = param(
        (), unit="kg", display="kg", low=0.0, high=1e5, bounds="(]", stiff=-1,
        meaning="mass of each stage", source="assumed",
        keys=(("m1", "stage-1 mass; assumed"), ("m2", "stage-2 mass; assumed")),
        doc="Stage masses [kg]. For N = 2 default 120 and 60 (assumed: steel tube and rod of the Table 3 sizes "
        "about 1 m long; much less than the beam, as the paper's assumption (a) says); required for other N.",
    )  # fmt: skip
    coulomb_friction: tuple[float, ...] = param(
        (), unit="N", display="N", low=0.0, high=1e7, bounds="(]",
        meaning="Coulomb friction of each stage's seals on the part outside it (Eqs. 27-28)", source="assumed",
        keys=(("F_coul1", "Coulomb friction, barrel-stage 1 (Eq. 27); assumed"),
              ("F_coul2", "Coulomb friction, stage 1-stage 2 (Eq. 28); assumed")),
        doc="Coulomb friction of each stage's seals against the part outside it [N] (Eqs. 27-28). Assumed: 2000 "
        "for stage 1, 1500 for every inner stage, about 0.3 % of the 21 MPa force of a 220 mm bore (Tran et al. "
        "2012 measured comparable seal friction on smaller cylinders).",
    )  # fmt: skip
    viscous_friction: tuple[float, ...] = param(
        (), unit="N*s/m", display="N*s/m", low=0.0, high=1e9, bounds="(]", stiff=1,
        meaning="viscous friction coefficient of each stage (Eqs. 27-28)", source="assumed",
        keys=(("k_f1", "viscous friction coefficient, stage 1; assumed"),
              ("k_f2", "viscous friction coefficient, stage 2; assumed")),
        doc="Viscous friction coefficients k_f [N s/m] (Eqs. 27-28). Assumed: 1e4 each.",
    )  # fmt: skip
    v_s: float = param(
        1e-3, unit="m/s", display="mm/s", low=0.0, high=1.0, bounds="(]", packed=True, stiff=-1,
        meaning="velocity scale of the smoothed Coulomb sign", source="assumed",
        doc="Velocity scale of the smoothed Coulomb sign, ``tanh(v/v_s)`` [m/s]. Assumed: 1e-3; stiction equal "
        "to Coulomb friction and no Stribeck effect, as the paper assumes.",
    )  # fmt: skip
    stop_stiffness: tuple[float, ...] = param(
        (), unit="N/m", display="N/m", low=0.0, high=1e13, bounds="(]", stiff=1,
        meaning="end-stop stiffness of each stage on the part outside it (Eqs. 29-30)", source="assumed",
        keys=(("K01", "end-stop stiffness, barrel-stage 1 (Eq. 29); assumed"),
              ("K12", "end-stop stiffness, stage 1-stage 2 (Eq. 30); assumed")),
        doc="End-stop contact stiffness of each stage on the part outside it [N/m] (Eqs. 29-30). Assumed: 1e9 "
        "each, a steel stop ring.",
    )  # fmt: skip
    stop_damping: tuple[float, ...] = param(
        (), unit="N*s/m", display="N*s/m", low=0.0, high=1e10, bounds="(]", stiff=1,
        meaning="end-stop damping of each stage on the part outside it (Eqs. 29-30)", source="assumed",
        keys=(("c01", "end-stop damping, barrel-stage 1; assumed"),
              ("c12", "end-stop damping, stage 1-stage 2; assumed")),
        doc="End-stop damping [N s/m] (Eqs. 29-30). Assumed: 2e6 each.",
    )  # fmt: skip
    delta_c: float = param(
        1e-4, unit="m", display="mm", low=0.0, high=0.01, bounds="(]", packed=True, stiff=-1,
        meaning="penetration over which the end-stop damping builds up", source="assumed",
        doc="Penetration over which the stop damping builds up [m]. Assumed: 1e-4, a tenth of a millimetre, so "
        "the contact force is continuous (see :func:`stop_force`).",
    )  # fmt: skip
    V_dead1: float = param(
        0.5e-3, unit="m^3", display="L", low=VOLUME[0], high=VOLUME[1], stiff=-1,
        meaning="cap-side dead volume V10", source="assumed",
        doc="Dead volume plus hose between load-holding valve and cylinder, cap side [m^3] (V10, Eq. 22). "
        "Assumed: 0.5e-3, valves mounted on the cylinder.",
    )  # fmt: skip
    V_dead2: float = param(
        0.5e-3, unit="m^3", display="L", low=VOLUME[0], high=VOLUME[1], stiff=-1,
        meaning="rod-side dead volume (V20 less the stroke volumes)", source="assumed",
        doc="Dead volume plus hose between load-holding valve and cylinder, rod side [m^3] (V20 less the stroke "
        "volumes, Eq. 24). Assumed: 0.5e-3, valves mounted on the cylinder.",
    )  # fmt: skip

    def __post_init__(self) -> None:
        d = tuple(float(x) for x in self.diameters)
        if len(d) == 4:
            validate_diameters(*d)  # the paper's messages for two stages
        stage_areas(d)  # any N: count and nesting
        object.__setattr__(self, "diameters", d)
        n = len(d) // 2
        defaults = {
            # n == 2: Table 1 gives strokes and masses for the paper's two stages only; other N must give them
            "strokes": PAPER_STROKES if n == 2 else None,
            "masses": PAPER_MASSES if n == 2 else None,
            "coulomb_friction": (COULOMB_OUTER,) + (COULOMB_INNER,) * (n - 1),
            "viscous_friction": (VISCOUS,) * n,
            "stop_stiffness": (STOP_STIFFNESS,) * n,
            "stop_damping": (STOP_DAMPING,) * n,
        }
        for name in _PER_STAGE:
            value = tuple(float(x) for x in getattr(self, name))
            if not value:
                if defaults[name] is None:
                    raise DesignError(f"cylinder.{name}: give {n} values, one per stage (no default for {n} stages)")
                value = defaults[name]  # type: ignore[assignment]
            if len(value) != n:
                raise DesignError(f"cylinder.{name}: expected {n} values (one per stage), got {len(value)}")
            for i, v in enumerate(value):
                if not math.isfinite(v):
                    raise DesignError(f"cylinder.{name}[{i}] = {v} must be finite")
                if v <= 0:
                    raise DesignError(f"cylinder.{name}[{i}] = {v:g} must be greater than zero")
            object.__setattr__(self, name, value)
        require_positive(self, "cylinder")

    @property
    def n_stages(self) -> int:
        """N, the number of stages."""
        return len(self.diameters) // 2

    @cached_property
    def stage_areas(self) -> StageAreas:
        """Bores B_k, annuli C_k and piston rings A_k [m^2] (:class:`~dathc.model.nstage.StageAreas`)."""
        return stage_areas(self.diameters)

    @property
    def V10(self) -> float:
        """Cap-side volume at full retraction V10 [m^3] (Eq. 22)."""
        return self.V_dead1

    @property
    def V20(self) -> float:
        """Rod-side volume at full retraction V20 [m^3] (Eq. 24): stroke volumes plus dead volume."""
        vol = 0.0
        for s, c in zip(self.strokes, self.stage_arrays()["annulus"].tolist(), strict=True):
            vol += s * c
        return vol + self.V_dead2

    @property
    def closed_stroke(self) -> float:
        """Full stroke of the cylinder, the sum of the stage strokes [m]."""
        return float(sum(self.strokes))

    def stage_arrays(self) -> dict[str, NDArray[np.float64]]:
        """The per-stage arrays the compiled model takes: ``bore``, ``piston``, ``annulus`` [m^2] and
        the stage tuples, each of length N.

        Computed as :func:`dathc.model.constraint.areas` computes S1-S4 (``A_k = pi (d(2k-1)^2 -
        d(2k+1)^2)/4``, ``C_k = pi (d(2k-1)^2 - d(2k)^2)/4``) and ``B_k = A_k + B_(k+1)``, so for two
        stages the model sees the paper's areas to the last bit (``B_1 = S1 + S3``).
        """
        q = math.pi / 4.0
        d = self.diameters
        n = self.n_stages
        piston = [q * (d[2 * k] ** 2 - d[2 * k + 2] ** 2) for k in range(n - 1)] + [q * d[2 * n - 2] ** 2]
        annulus = [q * (d[2 * k] ** 2 - d[2 * k + 1] ** 2) for k in range(n)]
        bore = list(piston)
        for k in range(n - 2, -1, -1):
            bore[k] = piston[k] + bore[k + 1]
        return {
            "bore": np.array(bore),
            "piston": np.array(piston),
            "annulus": np.array(annulus),
            **{name: np.array(getattr(self, name)) for name in _PER_STAGE},
        }


_PAPER_DEFAULTS: dict[str, tuple[float, float]] = {
    "strokes": PAPER_STROKES,
    "masses": PAPER_MASSES,
    "coulomb_friction": (COULOMB_OUTER, COULOMB_INNER),
    "viscous_friction": (VISCOUS, VISCOUS),
    "stop_stiffness": (STOP_STIFFNESS, STOP_STIFFNESS),
    "stop_damping": (STOP_DAMPING, STOP_DAMPING),
}
TWO_STAGE_KEYS: tuple[tuple[str, tuple[str, str], tuple[float, float]], ...] = tuple(
    (name, tuple(k for k, _ in declared(CylinderParameters)[name].keys), values)  # type: ignore[misc]
    for name, values in _PAPER_DEFAULTS.items()
)
"""The paper's two-stage keys: the stage tuple each pair fills, and its defaults."""


def stage_names(n: int, stem: str) -> tuple[str, ...]:
    """``stem1..stemN`` (``x1, x2, x3``)."""
    return tuple(f"{stem}{k}" for k in range(1, n + 1))


def contact_names(n: int, stem: str) -> tuple[str, ...]:
    """The contact of every stage with the part outside it: ``F01, F12, ..., F(N-1)N``."""
    return tuple(f"{stem}{k - 1}{k}" for k in range(1, n + 1))


@njit(cache=True, error_model="numpy")
def chamber_volumes(
    x: NDArray[np.float64], bore: NDArray[np.float64], annulus: NDArray[np.float64], V10: float, V20: float
):  # type: ignore[no-untyped-def]  # noqa: E501
    """Cap and rod-side volumes [m^3] (Eqs. 22 and 24 for N stages).

    ``V1 = sum_k (x_k - x_(k-1)) B_k + V10``, ``V2 = -sum_k (x_k - x_(k-1)) C_k + V20``; for N = 2
    ``V1 = x1 (S1 + S3) + (x2 - x1) S3 + V10`` and ``V2 = -x1 S2 - (x2 - x1) S4 + V20``.
    """
    v1 = 0.0
    v2 = 0.0
    prev = 0.0
    for k in range(x.shape[0]):
        rel = x[k] - prev
        v1 += rel * bore[k]
        v2 -= rel * annulus[k]
        prev = x[k]
    return v1 + V10, v2 + V20


VOLUME_FLOOR = 0.5
"""Fraction of a dead volume that no stroke can sweep [-] (see :func:`oil_volume`). Assumed: half;
the dead volume is mostly port, valve and hose, which no piston reaches."""


@njit(cache=True, error_model="numpy")
def oil_volume(V: float, V_dead: float):  # type: ignore[no-untyped-def]
    """The volume a chamber's oil fills, and its derivative by the geometric volume ``V``: ``(V_o, dV_o/dV)``.

    ``V_o = V`` (Eqs. 22, 24) while ``V >= m``, ``m = VOLUME_FLOOR * V_dead`` [m^3]; below,
    ``V_o = m exp((V - m) / m)``, C1 at ``m`` and positive however far the stages press into their
    end stops. The penalty stops (Eqs. 29-30) let a stage sink below full retraction (or beyond
    its stroke) by their compliance, ``F / K``: each stage 69 um under the paper's beam at rest,
    3.7 mL of the cap side of case 8. That is the deflection of steel, and it cannot sweep the
    oil in a port, a valve or a hose: before issue 18 a dead volume smaller than it (1 or 2 mL)
    made ``V`` negative, ``beta / V`` negative, and inflow then lowered the pressure to vacuum,
    where the cavity law held it while the pump's oil vanished. Rigs whose dead volume exceeds
    twice the stops' swept volume (the paper's 0.5 L: 0.7 %) see ``V_o = V`` exactly.
    The pressure equation then reads ``dp/dt = beta_eff / V_o (q - dV_o/dV dV/dt)``.
    """
    m = VOLUME_FLOOR * V_dead
    if V >= m:
        return V, 1.0
    e = math.exp((V - m) / m)
    return m * e, e


@njit(cache=True, error_model="numpy")
def displacement_flows(v: NDArray[np.float64], piston: NDArray[np.float64], annulus: NDArray[np.float64]):  # type: ignore[no-untyped-def]
    """Rates of the chamber volumes [m^3/s] (Eqs. 21 and 23 for N stages).

    ``dV1/dt = sum_k v_k A_k``, ``dV2/dt = -sum_k (v_k - v_(k-1)) C_k = -sum_k v_k (C_k - C_(k+1))``
    (``C_(N+1) = 0``); for N = 2 ``v1 S1 + v2 S3`` and ``-v1 (S2 - S4) - v2 S4``.
    """
    n = v.shape[0]
    d1 = 0.0
    d2 = 0.0
    for k in range(n):
        inner = annulus[k + 1] if k + 1 < n else 0.0
        d1 += v[k] * piston[k]
        d2 -= v[k] * (annulus[k] - inner)
    return d1, d2


@njit(cache=True, error_model="numpy")
def hydraulic_force(k: int, p1: float, p2: float, piston: NDArray[np.float64], annulus: NDArray[np.float64]) -> float:
    """Pressure force on stage ``k`` (0-based) [N], positive outward (Eqs. 1-2 for N stages).

    ``p1 A_k - p2 C_k + p2 C_(k+1)``; for N = 2 stage 1 ``p1 S1 + p2 (S4 - S2)``, stage 2
    ``p1 S3 - p2 S4``.
    """
    inner = annulus[k + 1] if k + 1 < annulus.shape[0] else 0.0
    return p1 * piston[k] + p2 * (inner - annulus[k])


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
