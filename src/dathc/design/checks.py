"""Vectorised physics of the design screen: one pure function per concern, SI units.

Every function accepts NumPy arrays (one entry per candidate design) and broadcasts.
Sources are named in each docstring; ``docs/design.md`` gives the derivations.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dathc.model.components.beam import (
    BeamParameters,
    angle_from_length,
    cylinder_length,
    geometry,
    gravity_moment,
    moment_arm,
)

FloatArray = NDArray[np.float64]

THIN_WALL_RATIO = 1.0 / 20.0
"""Thin-wall limit ``t / r_i <= 1/20`` (Budynas & Nisbett, Shigley's Mechanical Engineering Design,
section "Thin-walled vessels": the radial stress is negligible when the wall is about one-twentieth of
the radius or less)."""


def hoop_stress(p: ArrayLike, d_inner: ArrayLike, d_outer: ArrayLike) -> FloatArray:
    """Largest hoop stress of a tube under internal pressure ``p`` [Pa], open ends [Pa].

    Thin wall (``t <= r_i/20``): ``sigma = p (d_i + t) / (2 t)``, the thin-wall approximation of the
    largest tangential stress (Shigley, "Thin-walled vessels"). Thick wall: Lamé's solution at the bore,
    ``sigma = p (d_o^2 + d_i^2) / (d_o^2 - d_i^2)`` (Shigley, "Stresses in pressurized cylinders";
    Timoshenko, Strength of Materials Part II, thick-walled cylinders).

    Parameters
    ----------
    p : array_like
        Internal pressure [Pa], external pressure zero.
    d_inner, d_outer : array_like
        Bore and outer diameter [m]; ``d_outer > d_inner``.
    """
    p_ = np.asarray(p, dtype=float)
    di = np.asarray(d_inner, dtype=float)
    do = np.asarray(d_outer, dtype=float)
    t = 0.5 * (do - di)
    thin = t <= THIN_WALL_RATIO * 0.5 * di
    with np.errstate(divide="ignore", invalid="ignore"):
        sigma_thin = p_ * (di + t) / (2.0 * t)
        sigma_lame = p_ * (do**2 + di**2) / (do**2 - di**2)
    out = np.where(thin, sigma_thin, sigma_lame)
    return np.asarray(np.where(np.isfinite(do), out, p_ * np.ones_like(out)), dtype=float)


def lame_outer_diameter(p: float, d_inner: ArrayLike, sigma_allow: float) -> FloatArray:
    """Smallest outer diameter [m] whose Lamé bore hoop stress equals ``sigma_allow`` [Pa].

    From ``p (D^2 + d^2)/(D^2 - d^2) = sigma_a``: ``D = d sqrt((sigma_a + p)/(sigma_a - p))``;
    ``inf`` when ``p >= sigma_a`` (no wall is thick enough).
    """
    d = np.asarray(d_inner, dtype=float)
    if p >= sigma_allow:
        return np.full_like(d, np.inf)
    return np.asarray(d * np.sqrt((sigma_allow + p) / (sigma_allow - p)), dtype=float)


def barrel_outer_diameter(
    p: float, d1: ArrayLike, sigma_allow: float, t_min: float, step: float
) -> tuple[FloatArray, FloatArray]:
    """Barrel wall thickness and outer diameter [m] chosen by the screen.

    ``t = max(t_min, ceil(t_lame / step) * step)`` with ``t_lame = (D_lame - d1)/2`` from
    :func:`lame_outer_diameter`; the outer diameter is ``d1 + 2 t``. Since the thin-wall stress
    never exceeds Lamé's, the chosen wall passes the hoop check whenever ``p < sigma_allow``.

    Returns
    -------
    t, D : ndarray
        Wall thickness [m] and outer diameter [m] (``inf`` when no wall works).
    """
    d = np.asarray(d1, dtype=float)
    t_req = 0.5 * (lame_outer_diameter(p, d, sigma_allow) - d)
    with np.errstate(invalid="ignore"):
        t_req = np.where(np.isfinite(t_req), np.ceil(t_req / step - 1e-9) * step, np.inf)
    t = np.maximum(t_min, t_req)
    return t, d + 2.0 * t


def tube_second_moment(d_outer: ArrayLike, d_inner: ArrayLike) -> FloatArray:
    """Second moment of area of a round tube ``pi (d_o^4 - d_i^4) / 64`` [m^4] (``d_i = 0``: solid rod)."""
    do = np.asarray(d_outer, dtype=float)
    di = np.asarray(d_inner, dtype=float)
    return np.asarray(np.pi * (do**4 - di**4) / 64.0, dtype=float)


def _below_first_eigenvalue(P: FloatArray, EI1: FloatArray, EI2: FloatArray, a: float, b: float) -> NDArray[np.bool_]:
    """Whether ``P`` lies below the first buckling load of the pinned-pinned stepped column.

    Sturm comparison: ``P < P_cr`` exactly when the solution of ``EI y'' + P y = 0`` with ``y(0) = 0``,
    ``y'(0) = 1`` has no zero in ``(0, L]``. In segment 1 ``y = sin(k1 x)/k1``; in segment 2
    ``y = R sin(k2 (x - a) + psi)`` with ``psi = atan2(k2 sin(k1 a)/k1, cos(k1 a))``; so the test is
    ``k1 a < pi`` and ``psi + k2 b < pi``.
    """
    k1 = np.sqrt(P / EI1)
    k2 = np.sqrt(P / EI2)
    psi = np.arctan2(k2 * np.sin(k1 * a) / k1, np.cos(k1 * a))
    return np.asarray((k1 * a < np.pi) & (psi + k2 * b < np.pi), dtype=bool)


def stepped_column_critical_load(
    EI1: ArrayLike, EI2: ArrayLike, a: float, b: float, iterations: int = 60
) -> FloatArray:
    """First Euler buckling load [N] of a pinned-pinned two-segment stepped column.

    Segment 1 (length ``a`` [m], bending stiffness ``EI1`` [N m^2]) joins segment 2 (length ``b``,
    ``EI2``). The exact condition (Timoshenko & Gere, Theory of Elastic Stability, 2nd ed. 1961,
    ch. 2, bars with changes in cross section; the same equation for pin-ended two-segment columns
    in Fliegner et al. 2021, doi:10.3390/ma14041046) is

        k2 sin(k1 a) cos(k2 b) + k1 cos(k1 a) sin(k2 b) = 0,   k_i = sqrt(P / EI_i).

    Its first root is found by vectorised bisection of the Sturm test
    (:func:`_below_first_eigenvalue`) between the Euler loads of uniform columns with the smaller
    and the larger stiffness, which bracket it. A uniform column (``EI1 = EI2 = EI``) gives
    ``pi^2 EI / (a + b)^2``.
    """
    e1 = np.asarray(EI1, dtype=float)
    e2 = np.asarray(EI2, dtype=float)
    e1, e2 = np.broadcast_arrays(e1, e2)
    L = a + b
    if b <= 0.0:
        return np.asarray(np.pi**2 * e1 / L**2, dtype=float)
    if a <= 0.0:
        return np.asarray(np.pi**2 * e2 / L**2, dtype=float)
    lo = np.pi**2 * np.minimum(e1, e2) / L**2 * (1.0 - 1e-12)
    hi = np.pi**2 * np.maximum(e1, e2) / L**2 * (1.0 + 1e-12)
    for _ in range(iterations):
        mid = np.sqrt(lo * hi)
        below = _below_first_eigenvalue(mid, e1, e2, a, b)
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return np.asarray(np.sqrt(lo * hi), dtype=float)


def _below_first_eigenvalue_n(P: FloatArray, EI: list[FloatArray], lengths: list[float]) -> NDArray[np.bool_]:
    """Whether ``P`` lies below the first buckling load of the pinned-pinned N-segment column.

    The Sturm test of :func:`_below_first_eigenvalue`, segment by segment in Prüfer form: in segment
    i the solution of ``EI_i y'' + P y = 0`` with ``y(0) = 0, y'(0) = 1`` is ``y = R sin(theta)``,
    ``y' = R k_i cos(theta)``, ``theta`` growing by ``k_i l_i``; at a step, continuous ``y`` and
    ``y'`` give ``theta' = atan2(k_(i+1) sin(theta), k_i cos(theta))`` (same quadrant). ``y`` has a
    zero in ``(0, L]`` exactly when ``theta`` reaches ``pi`` in some segment.
    """
    k = [np.sqrt(P / e) for e in EI]
    theta = np.zeros_like(P)
    below = np.ones(P.shape, dtype=bool)
    for i, length in enumerate(lengths):
        if i > 0:
            theta = np.arctan2(k[i] * np.sin(theta), k[i - 1] * np.cos(theta))
        theta = theta + k[i] * length
        below &= theta < np.pi
    return np.asarray(below, dtype=bool)


def stepped_column_critical_load_n(
    EI: Sequence[ArrayLike], lengths: Sequence[float], iterations: int = 60
) -> FloatArray:
    """First Euler buckling load [N] of a pinned-pinned column of N segments (N >= 1).

    Segment i (length ``lengths[i]`` [m], bending stiffness ``EI[i]`` [N m^2], from one pin to the
    other) satisfies ``EI_i y'' + P y = 0`` with ``y`` and ``y'`` continuous at every step
    (Timoshenko & Gere, Theory of Elastic Stability, 2nd ed. 1961, ch. 2, bars with changes in
    cross section); for two segments the root of the equation of
    :func:`stepped_column_critical_load`. The first root is found by vectorised geometric bisection
    of the Sturm test (:func:`_below_first_eigenvalue_n`) between the Euler loads of uniform columns
    of the smallest and the largest stiffness, which bracket it. Segments of zero length are allowed.

    Parameters
    ----------
    EI : sequence of array_like
        Bending stiffness of each segment [N m^2], each broadcasting to the candidates' shape.
    lengths : sequence of float
        Segment lengths [m], same order, non-negative, with a positive sum.
    iterations : int
        Bisection steps (60 halve the bracket's logarithm to below 1e-15 of itself).
    """
    e = [np.asarray(x, dtype=float) for x in np.broadcast_arrays(*[np.asarray(x, dtype=float) for x in EI])]
    if len(e) != len(lengths):
        raise ValueError(f"EI, lengths: expected as many stiffnesses as lengths, got {len(e)} and {len(lengths)}")
    L = float(sum(lengths))
    used = [i for i, length in enumerate(lengths) if length > 0.0]
    e = [e[i] for i in used]
    segs = [float(lengths[i]) for i in used]
    lo = np.pi**2 * np.minimum.reduce(e) / L**2 * (1.0 - 1e-12)
    hi = np.pi**2 * np.maximum.reduce(e) / L**2 * (1.0 + 1e-12)
    for _ in range(iterations):
        mid = np.sqrt(lo * hi)
        below = _below_first_eigenvalue_n(mid, e, segs)
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return np.asarray(np.sqrt(lo * hi), dtype=float)


@dataclass(frozen=True)
class LoadCase:
    """Quasi-static load over the erecting motion, independent of the diameters.

    Attributes
    ----------
    L0, L_top : float
        Cylinder length with the beam horizontal and upright (``phi_max``) [m].
    stroke : float
        ``L_top - L0`` [m], the stroke the cylinder must make.
    s1, s2 : float
        Stroke of stage 1 (``min(x1max, stroke)``) and of stage 2 (the rest) [m].
    phi_switch : float
        Beam angle at which stage 1 reaches ``x1max`` and stage 2 starts [rad].
    push1, push2 : float
        Largest compressive load F [N] while stage 1, resp. stage 2, is the moving stage (0 if none).
    pull : float
        Largest pulling load ``-min F`` [N] over the motion (0 if F never pulls).
    push : float
        Largest compressive load over the whole motion [N].
    phi_push1, phi_push2, phi_pull : float
        Angles where those extremes occur [rad].
    """

    L0: float
    L_top: float
    stroke: float
    s1: float
    s2: float
    phi_switch: float
    push1: float
    push2: float
    pull: float
    push: float
    phi_push1: float
    phi_push2: float
    phi_pull: float


def quasi_static_load(phi: ArrayLike, beam: BeamParameters) -> FloatArray:
    """``F(phi) = G l_g cos(phi + theta) / (dL/dphi)`` [N], positive compressing (Eq. 31 with phi'' = 0)."""
    g = geometry(beam)
    return np.asarray(gravity_moment(phi, beam.G, g.l_g, g.theta) / moment_arm(phi, g.l1, g.l2, g.alpha), dtype=float)


def load_case(beam: BeamParameters, x1max: float, samples: int = 4001) -> LoadCase:
    """The load seen by each stage while the beam goes from 0 to ``phi_max`` (stage 1 moves first).

    The angle range is sampled at ``samples`` points in each stage's range, endpoints included
    (F is smooth, so the extremes are resolved to far better than 0.1 %).
    """
    g = geometry(beam)
    L0 = float(cylinder_length(0.0, g.l1, g.l2, g.alpha))
    L_top = float(cylinder_length(beam.phi_max, g.l1, g.l2, g.alpha))
    stroke = L_top - L0
    s1 = min(x1max, stroke)
    s2 = stroke - s1
    phi_sw = float(angle_from_length(L0 + s1, g.l1, g.l2, g.alpha)) if s2 > 0 else beam.phi_max

    def extreme(lo: float, hi: float, sign: float) -> tuple[float, float]:
        return load_extreme(beam, lo, hi, sign, samples)

    push1, a1 = extreme(0.0, phi_sw, 1.0)
    push2, a2 = extreme(phi_sw, beam.phi_max, 1.0)
    pull, a3 = extreme(0.0, beam.phi_max, -1.0)
    return LoadCase(L0, L_top, stroke, s1, s2, phi_sw, push1, push2, pull, max(push1, push2), a1, a2, a3)


def load_extreme(beam: BeamParameters, lo: float, hi: float, sign: float, samples: int) -> tuple[float, float]:
    """``max(sign F)`` over the angles ``[lo, hi]`` [N] (at least 0) and where [rad]; ``(0, lo)`` for an
    empty range (F the quasi-static load, :func:`quasi_static_load`)."""
    if hi <= lo:
        return 0.0, lo
    ph = np.linspace(lo, hi, samples)
    f = sign * quasi_static_load(ph, beam)
    i = int(np.argmax(f))
    return max(float(f[i]), 0.0), float(ph[i])


def erecting_time(s1: float, s2: float, d1: ArrayLike, d3: ArrayLike, Q: float) -> FloatArray:
    """Erecting time at pump flow ``Q`` [m^3/s]: ``(s1 pi d1^2/4 + s2 pi d3^2/4) / Q`` [s].

    Stage 1 moves with stage 2 on the full bore ``pi d1^2/4`` (= S1 + S3, Eq. 21), then stage 2 on
    ``S3 = pi d3^2/4``; all the pump flow goes to the cylinder (no relief flow).
    """
    q = np.pi / 4.0
    return np.asarray((s1 * q * np.asarray(d1, float) ** 2 + s2 * q * np.asarray(d3, float) ** 2) / Q, dtype=float)


def lowering_time(s1: float, s2: float, S2: ArrayLike, S4: ArrayLike, q: float) -> FloatArray:
    """Lowering time at the commanded rod-side flow ``q`` [m^3/s]: ``(s2 S4 + s1 S2) / q`` [s].

    Retraction is the reverse sequence (stage 2 first on S4, then stage 1 on S2, Eq. 23); the
    counterbalance valve makes the cylinder follow the supplied flow.
    """
    return np.asarray((s2 * np.asarray(S4, float) + s1 * np.asarray(S2, float)) / q, dtype=float)


def steel_mass(
    L0: float, D: ArrayLike, d1: ArrayLike, d2: ArrayLike, d3: ArrayLike, d4: ArrayLike, rho: float
) -> FloatArray:
    """Estimated steel mass [kg]: barrel, stage-1 tube and rod 2, each as long as the retracted cylinder.

    ``m = rho L0 pi/4 [(D^2 - d1^2) + (d2^2 - d3^2) + d4^2]``; heads, pistons and glands are left out,
    so the estimate is for ranking, not for a bill of materials.
    """
    D_, a, b, c, e = (np.asarray(v, dtype=float) for v in (D, d1, d2, d3, d4))
    return np.asarray(rho * L0 * np.pi / 4.0 * ((D_**2 - a**2) + (b**2 - c**2) + e**2), dtype=float)
