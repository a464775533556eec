"""Erecting beam and load: hinge geometry and the cylinder load (Eqs. 31-35).

Coordinates (paper Fig. 6): origin ``o`` at the beam's hinge on the bracket, x horizontal.
``o1`` is the barrel-end hinge (fixed), ``o2`` the rod-end hinge on the beam, ``og`` the
centre of gravity of beam plus load; all given with the beam horizontal (phi = 0).

As the beam turns by ``phi`` the rod-end hinge turns with it, so the cylinder length is

    L(phi) = sqrt(l1^2 + l2^2 - 2 l1 l2 cos(phi + alpha))

and its moment arm about ``o`` is ``dL/dphi = l1 l2 sin(phi + alpha) / L``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import ArrayLike, NDArray

from dathc.errors import DesignError
from dathc.model.components._param import Derivation, documented, param
from dathc.model.components._ranges import COORD

STANDARD_GRAVITY = 9.80665
"""g [m/s^2] (CGPM 1901), used to turn the weight G into a mass."""


@documented
@dataclass(frozen=True)
class BeamParameters:
    """Erecting beam and load; every field declared once (:func:`param`)."""

    x_o1: float = param(
        unit="m", display="mm", low=COORD[0], high=COORD[1],
        meaning="barrel-end hinge o1, x", source="Table 2 / Table 4",
        doc="Barrel-end hinge o1, x [m]. Table 2 / Table 4.",
    )  # fmt: skip
    y_o1: float = param(
        unit="m", display="mm", low=COORD[0], high=COORD[1], packed=True,
        meaning="barrel-end hinge o1, y", source="Table 2 / Table 4",
        doc="Barrel-end hinge o1, y [m]. Table 2 / Table 4.",
    )  # fmt: skip
    x_o2: float = param(
        unit="m", display="mm", low=COORD[0], high=COORD[1],
        meaning="rod-end hinge o2 with the beam horizontal, x", source="Table 2 / Table 4",
        doc="Rod-end hinge o2 with the beam horizontal, x [m]. Table 2 / Table 4.",
    )  # fmt: skip
    y_o2: float = param(
        unit="m", display="mm", low=COORD[0], high=COORD[1],
        meaning="rod-end hinge o2 with the beam horizontal, y", source="Table 2 / Table 4",
        doc="Rod-end hinge o2 with the beam horizontal, y [m]. Table 2 / Table 4.",
    )  # fmt: skip
    x_g: float = param(
        unit="m", display="mm", low=COORD[0], high=COORD[1],
        meaning="centre of gravity of beam plus load, x", source="Table 2 / Table 4",
        doc="Centre of gravity og of beam plus load, beam horizontal, x [m]. Table 2 / Table 4.",
    )  # fmt: skip
    y_g: float = param(
        unit="m", display="mm", low=COORD[0], high=COORD[1],
        meaning="centre of gravity of beam plus load, y", source="Table 2 / Table 4",
        doc="Centre of gravity og of beam plus load, beam horizontal, y [m]. Table 2 / Table 4.",
    )  # fmt: skip
    G: float = param(
        unit="N", display="kN", low=0.0, high=1e9, bounds="(]", packed=True,
        meaning="weight of beam plus load", source="Table 2 / Table 4",
        doc="Weight of beam plus load [N]. Table 2 / Table 4.",
    )  # fmt: skip
    J: float | None = param(
        None, unit="kg*m^2", display="kg*m^2", low=0.0, high=1e11, bounds="(]",
        meaning="moment of inertia about o", source="leave out for the assumed slender beam (4/3) (G/g) l_g^2",
        doc="Moment of inertia about o [kg m^2]. Assumed (None): beam plus load taken as a uniform slender beam "
        "hinged at o with its centre of gravity at mid-length, ``J = (4/3) (G/g) l_g^2`` (see "
        ":func:`moment_of_inertia`).",
        derived=Derivation(("beam.G", "beam.x_g", "beam.y_g"), "(4/3) (G/g) l_g^2, a slender beam"),
    )  # fmt: skip
    phi_max: float = param(
        math.pi / 2, unit="rad", display="deg", low=0.0, high=math.pi, bounds="()", packed=True,
        meaning="upright stop", source="assumed: vertical",
        doc="Upright stop [rad]. Assumed: pi/2, the erecting beam is stopped vertical.",
    )  # fmt: skip
    K_stop: float = param(
        1e9, unit="N*m/rad", display="N*m/rad", low=0.0, high=1e14, bounds="(]", packed=True, stiff=1,
        meaning="stop stiffness", source="assumed",
        doc="Stiffness of the support at 0 and the upright stop [N m/rad]. Assumed: 1e9, a steel stop that "
        "deflects ~0.1 mrad under the beam's moment.",
    )  # fmt: skip
    c_stop: float = param(
        2e7, unit="N*m*s/rad", display="N*m*s/rad", low=0.0, high=1e12, bounds="(]", packed=True, stiff=1,
        meaning="stop damping", source="assumed",
        doc="Damping of the stops [N m s/rad]. Assumed: 2e7, near-critical for J ~ 1e5 kg m^2.",
    )  # fmt: skip
    delta_c: float = param(
        1e-4, unit="rad", display="rad", low=0.0, high=0.1, bounds="(]", packed=True, stiff=-1,
        meaning="penetration over which the stop damping builds up", source="assumed",
        doc="Penetration over which the stop damping builds up [rad]. Assumed: 1e-4, so the stop moment is "
        "continuous (as the cylinder's end stops).",
    )  # fmt: skip

    def __post_init__(self) -> None:
        for name in ("x_o1", "y_o1", "x_o2", "y_o2", "x_g", "y_g", "G", "phi_max", "K_stop", "c_stop", "delta_c"):
            v = getattr(self, name)
            if not math.isfinite(v):
                raise DesignError(f"beam.{name} = {v} must be finite")
        for name in ("G", "K_stop", "c_stop", "delta_c"):
            if getattr(self, name) <= 0:
                raise DesignError(f"beam.{name} = {getattr(self, name)} must be greater than zero")
        if self.J is not None and not (math.isfinite(self.J) and self.J > 0):
            raise DesignError(f"beam.J = {self.J} must be finite and greater than zero")
        if not 0 < self.phi_max < math.pi:
            raise DesignError(f"beam.phi_max = {math.degrees(self.phi_max):g} deg must lie between 0 and 180 deg")
        if math.hypot(self.x_o1, self.y_o1) == 0 or math.hypot(self.x_o2, self.y_o2) == 0:
            raise DesignError("beam: the hinges o1 and o2 must not coincide with the beam hinge o")
        g = geometry(self)
        if not 0 < g.alpha < math.pi or not 0 < g.alpha + self.phi_max < math.pi:
            raise DesignError(
                f"beam: angle o1-o-o2 = {math.degrees(g.alpha):.1f} deg must stay between 0 and 180 deg up to "
                f"phi_max = {math.degrees(self.phi_max):g} deg, or the cylinder passes through the hinge"
            )

    @property
    def inertia(self) -> float:
        """J [kg m^2]: the given value, or the assumed slender-beam value."""
        return self.J if self.J is not None else moment_of_inertia(self.G, geometry(self).l_g)


@dataclass(frozen=True)
class Geometry:
    """Derived hinge geometry (Eqs. 32-35) [m, rad]."""

    l1: float
    l2: float
    l_g: float
    alpha: float
    theta: float
    l12: float


def geometry(b: BeamParameters) -> Geometry:
    """Hinge geometry (Eqs. 32-35).

    ``l_g = sqrt(x_g^2 + y_g^2)`` (32), ``l12 = |o1 o2|`` with the beam horizontal (33),
    ``l1 = |o o1|`` (34), ``l2 = |o o2|`` (35); ``alpha`` is the angle o1-o-o2 and ``theta``
    the elevation of o-og, both with the beam horizontal.
    """
    l1 = math.hypot(b.x_o1, b.y_o1)
    l2 = math.hypot(b.x_o2, b.y_o2)
    alpha = math.atan2(b.y_o2, b.x_o2) - math.atan2(b.y_o1, b.x_o1)
    return Geometry(
        l1=l1,
        l2=l2,
        l_g=math.hypot(b.x_g, b.y_g),
        alpha=alpha,
        theta=math.atan2(b.y_g, b.x_g),
        l12=math.hypot(b.x_o1 - b.x_o2, b.y_o1 - b.y_o2),
    )


def moment_of_inertia(G: float, l_g: float) -> float:
    """Assumed moment of inertia of beam plus load about the hinge [kg m^2].

    ``J = (4/3) (G/g) l_g^2``: a uniform slender beam of length ``2 l_g`` hinged at one end
    (its centre of gravity at mid-length). A point mass at og would give ``(G/g) l_g^2``.
    """
    return 4.0 / 3.0 * G / STANDARD_GRAVITY * l_g**2


def cylinder_length(phi: ArrayLike, l1: float, l2: float, alpha: float) -> NDArray[np.float64]:
    """Hinge-to-hinge cylinder length ``L = sqrt(l1^2 + l2^2 - 2 l1 l2 cos(phi + alpha))`` [m]."""
    p = np.asarray(phi, dtype=float)
    return np.sqrt(l1**2 + l2**2 - 2.0 * l1 * l2 * np.cos(p + alpha))


def moment_arm(phi: ArrayLike, l1: float, l2: float, alpha: float) -> NDArray[np.float64]:
    """``dL/dphi = l1 l2 sin(phi + alpha) / L`` [m]: the cylinder force's lever about o."""
    p = np.asarray(phi, dtype=float)
    return l1 * l2 * np.sin(p + alpha) / cylinder_length(p, l1, l2, alpha)


def angle_from_length(L: ArrayLike, l1: float, l2: float, alpha: float) -> NDArray[np.float64]:
    """Beam angle [rad] from cylinder length L [m], the inverse of :func:`cylinder_length`."""
    c = (l1**2 + l2**2 - np.asarray(L, dtype=float) ** 2) / (2.0 * l1 * l2)
    return np.arccos(np.clip(c, -1.0, 1.0)) - alpha


def gravity_moment(phi: ArrayLike, G: float, l_g: float, theta: float) -> NDArray[np.float64]:
    """Moment of the weight about o that tends to lower the beam, ``G l_g cos(phi + theta)`` [N m]."""
    return G * l_g * np.cos(np.asarray(phi, dtype=float) + theta)


def load_force(phi: ArrayLike, phi_dd: ArrayLike, b: BeamParameters) -> NDArray[np.float64]:
    """Cylinder load F [N], positive compressing the cylinder (Eq. 31, corrected).

    ``F = (J phi'' + G l_g cos(phi + theta)) L(phi) / (l1 l2 sin(phi + alpha))``.

    Eq. 31 as printed puts ``l12`` on the gravity term only, which is dimensionally
    inconsistent; the moment balance ``F dL/dphi = J phi'' + G l_g cos(phi + theta)`` gives
    the form above with the current hinge distance L(phi) (equal to Eq. 33's ``l12`` at
    phi = 0).
    """
    g = geometry(b)
    return (b.inertia * np.asarray(phi_dd, dtype=float) + gravity_moment(phi, b.G, g.l_g, g.theta)) / moment_arm(
        phi, g.l1, g.l2, g.alpha
    )


@njit(cache=True, error_model="numpy")
def stroke_kinematics(x2: float, v2: float, l1: float, l2: float, alpha: float, L0: float):  # type: ignore[no-untyped-def]
    """Beam state from the cylinder stroke: the beam is pinned to stage 2, so phi follows x2.

    ``L = L0 + x2``; ``phi = arccos((l1^2 + l2^2 - L^2)/(2 l1 l2)) - alpha``;
    ``L_phi = dL/dphi = l1 l2 sin(phi + alpha)/L``; ``L_phiphi = (l1 l2 cos(phi + alpha) - L_phi^2)/L``;
    ``phi' = v2 / L_phi``.

    Returns
    -------
    phi, dphi, L_phi, L_phiphi, L : float
        [rad], [rad/s], [m], [m], [m].
    """
    L = L0 + x2
    c = (l1 * l1 + l2 * l2 - L * L) / (2.0 * l1 * l2)
    c = min(1.0, max(-1.0, c))
    psi = math.acos(c)
    L_phi = l1 * l2 * math.sin(psi) / L
    L_phiphi = (l1 * l2 * math.cos(psi) - L_phi * L_phi) / L
    return psi - alpha, v2 / L_phi, L_phi, L_phiphi, L


@njit(cache=True, error_model="numpy")
def cylinder_inclination(phi: float, l2: float, beta2: float, y_o1: float, L: float) -> float:
    """Sine of the cylinder axis' elevation, ``(y_o2(phi) - y_o1) / L`` [-].

    ``beta2`` is the angle of o-o2 with the beam horizontal; the stages' weights act along the
    axis with this sine.
    """
    return (l2 * math.sin(phi + beta2) - y_o1) / L
