"""The overspeed-descent design constraint of a two-stage DATHC (paper §2.2).

Pure functions of SI values. Symbols follow the paper (see ``docs/nomenclature.md``):

* ``d1`` bore of the barrel, ``d2`` outer diameter of rod 1 (the stage-1 tube),
  ``d3`` bore of the stage-1 tube (piston 2), ``d4`` diameter of rod 2 [m];
* ``S1 = pi (d1^2 - d3^2)/4`` piston-1 ring exposed to p1, ``S2 = pi (d1^2 - d2^2)/4``
  stage-1 annulus exposed to p2, ``S3 = pi d3^2/4`` piston 2, ``S4 = pi (d3^2 - d4^2)/4``
  stage-2 annulus [m^2].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dathc.errors import DesignError

Value = float | NDArray[np.float64]
"""A scalar or an array of samples (the margins are evaluated along simulated runs)."""

_NAMES = ("d1", "d2", "d3", "d4")

DIAMETER_MIN = 1e-3
"""Smallest diameter accepted [m]: 1 mm (a pilot-sized rod; below it the model has no meaning)."""
DIAMETER_MAX = 5.0
"""Largest diameter accepted [m]: 5 m (beyond the largest press and dam-gate cylinders built).

The range also keeps ``d**2`` and the areas' products finite and nonzero in floating point."""


def validate_diameters(d1: float, d2: float, d3: float, d4: float) -> None:
    """Check that four diameters [m] are finite, positive, in range and nested d1 > d2 > d3 > d4.

    The range is [:data:`DIAMETER_MIN`, :data:`DIAMETER_MAX`] = [1 mm, 5 m].

    Raises
    ------
    DesignError
        Naming the first diameter that breaks a rule, e.g.
        ``d4 = 150 mm must be smaller than d3 = 140 mm`` or
        ``d1 = 6.78e+21 mm must lie in [1, 5000] mm``.
    """
    validate_nested((d1, d2, d3, d4), _NAMES)


def validate_nested(values: Sequence[float], names: Sequence[str]) -> None:
    """Check diameters [m] given outer to inner (barrel bore, stage-1 outer, stage-1 bore, ...):
    each a finite number in range, each smaller than the one before. Used for two stages and for N.

    Raises
    ------
    DesignError
        Naming the first diameter that breaks a rule; a tube's bore that is not smaller than its
        outer diameter says so.
    """
    for name, value in zip(names, values, strict=True):
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise DesignError(f"{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise DesignError(f"{name} = {value} must be finite")
        if value <= 0.0:
            raise DesignError(f"{name} = {_mm(value)} must be greater than zero")
        if not DIAMETER_MIN <= value <= DIAMETER_MAX:
            raise DesignError(f"{name} = {_mm(value)} must lie in [{DIAMETER_MIN * 1e3:g}, {DIAMETER_MAX * 1e3:g}] mm")
    for i in range(1, len(values)):
        if not values[i] < values[i - 1]:
            # index i (0-based) is d(i+1); an odd name d(2k+1) is the bore of stage k's tube
            tube = (
                f" (rod {i // 2} is a tube: its bore {names[i]} must be smaller than its outer diameter {names[i - 1]})"
                if i % 2 == 0
                else ""
            )
            raise DesignError(
                f"{names[i]} = {values[i] * 1e3:g} mm must be smaller than {names[i - 1]} = {values[i - 1] * 1e3:g} mm"
                + tube
            )


def _mm(value: float) -> str:
    """``value`` [m] as ``"220 mm"`` for a message; in m where mm would overflow (``1e308 m``)."""
    return f"{value * 1e3:g} mm" if abs(value) < 1e300 else f"{value:g} m"


@dataclass(frozen=True)
class Areas:
    """Working areas S1-S4 of a two-stage DATHC [m^2] (paper §2.2)."""

    S1: float
    S2: float
    S3: float
    S4: float


def areas(d1: float, d2: float, d3: float, d4: float) -> Areas:
    """Working areas from the four diameters (paper §2.2, under Eqs. 1 and 2).

    ``S1 = pi (d1^2 - d3^2)/4``, ``S2 = pi (d1^2 - d2^2)/4``, ``S3 = pi d3^2/4``,
    ``S4 = pi (d3^2 - d4^2)/4``.

    Parameters
    ----------
    d1, d2, d3, d4 : float
        Diameters [m], nested d1 > d2 > d3 > d4.

    Returns
    -------
    Areas
        S1-S4 [m^2].
    """
    validate_diameters(d1, d2, d3, d4)
    q = math.pi / 4.0
    return Areas(S1=q * (d1**2 - d3**2), S2=q * (d1**2 - d2**2), S3=q * d3**2, S4=q * (d3**2 - d4**2))


def structural_parameter(d1: float, d2: float, d3: float, d4: float) -> float:
    """Structural parameter lambda of the DATHC (Eq. 9).

    ``lambda = (d1^2 d4^2 - d2^2 d3^2) / ((d1^2 - d3^2)(d3^2 - d4^2))`` [-].
    """
    validate_diameters(d1, d2, d3, d4)
    return (d1**2 * d4**2 - d2**2 * d3**2) / ((d1**2 - d3**2) * (d3**2 - d4**2))


def meets_constraint(lam: float) -> bool:
    """The simplified design constraint ``lambda < -1`` (Eq. 8)."""
    return lam < -1.0


def coupling_coefficient(a: Areas) -> float:
    """``K = S2 S3 - (S1 + S3) S4`` [m^4], the bracket of Eqs. 3-5 and inequality (7).

    ``K = S1 S4 lambda``, so inequality (7), ``K < 0``, is ``lambda < 0``; Eq. 8 (``lambda < -1``)
    is the stronger condition obtained when the p2 bound (6) is substituted into (5).
    """
    return a.S2 * a.S3 - (a.S1 + a.S3) * a.S4


def lambda_plus_one_from_areas(a: Areas) -> float:
    """The identity ``lambda + 1 = S3 (S2 - S4) / (S1 S4)`` [-].

    So ``lambda < -1`` holds exactly when the stage-1 annulus S2 is smaller than the
    stage-2 annulus S4.
    """
    return a.S3 * (a.S2 - a.S4) / (a.S1 * a.S4)


def annulus_margin(a: Areas) -> float:
    """``S4 - S2`` [m^2]: positive exactly when the constraint holds."""
    return a.S4 - a.S2


def margin_inequality4(
    a: Areas,
    F: Value,
    p2: Value,
    f01: Value = 0.0,
    f12: Value = 0.0,
    Fg1: Value = 0.0,
    Fg2: Value = 0.0,
    Fa1: Value = 0.0,
    Fa2: Value = 0.0,
) -> Value:
    """Margin of inequality (4), divided by S1 so it reads in newtons [N].

    ``m4 = [F S1 - p2 K - f12 (S1 + S3) - (f01 + Fg1 - Fa1) S3 - (Fa2 - Fg2) S1] / S1``
    with ``K = S2 S3 - (S1 + S3) S4``. By Eq. 3 with ``F01 = 0`` it equals
    ``F12 (S1 + S3)/S1``: positive while stage 1 can drive stage 2 through their contact
    (normal sequence), negative when the stages would separate.

    Parameters
    ----------
    a : Areas
        Working areas [m^2].
    F : float
        External load on the cylinder [N], positive compressing it.
    p2 : float
        Rod-side pressure [Pa].
    f01, f12 : float
        Friction forces of barrel on stage 1 and stage 1 on stage 2 [N].
    Fg1, Fg2 : float
        Axial gravity components of stages 1 and 2 [N].
    Fa1, Fa2 : float
        Inertial forces of stages 1 and 2 [N] (paper's sign convention).
    """
    K = coupling_coefficient(a)
    rhs = p2 * K + f12 * (a.S1 + a.S3) + (f01 + Fg1 - Fa1) * a.S3 + (Fa2 - Fg2) * a.S1
    return (F * a.S1 - rhs) / a.S1


def margin_inequality5(a: Areas, F: Value, p2: Value, f: Value = 0.0) -> Value:
    """Margin of the simplified inequality (5) [N].

    ``m5 = F - f (1 + 2 S3/S1) - p2 K / S1``; the inequality holds when ``m5 > 0``.
    """
    return F - f * (1.0 + 2.0 * a.S3 / a.S1) - p2 * coupling_coefficient(a) / a.S1


def p2_lower_bound(a: Areas, F: Value, f: Value = 0.0) -> Value:
    """Lower bound of the rod-side pressure, inequality (6) [Pa].

    ``p2 >= (-F + f (1 + 2 S3/S1)) / S4``.
    """
    return (-F + f * (1.0 + 2.0 * a.S3 / a.S1)) / a.S4


@dataclass(frozen=True)
class CheckResult:
    """Outcome of :func:`check` for one design."""

    d1: float
    d2: float
    d3: float
    d4: float
    areas: Areas
    lam: float
    meets_constraint: bool
    annulus_margin: float
    warnings: tuple[str, ...]

    @property
    def reason(self) -> str:
        """The plain-language reason for the verdict."""
        s2, s4 = self.areas.S2 * 1e4, self.areas.S4 * 1e4
        if self.meets_constraint:
            return (
                f"meets lambda < -1: the stage-1 annulus S2 = {s2:.1f} cm^2 is smaller than the stage-2 "
                f"annulus S4 = {s4:.1f} cm^2 (margin S4 - S2 = {s4 - s2:+.1f} cm^2), so rod-side pressure "
                "cannot pull stage 1 off its stop while stage 2 moves: no overspeed descent"
            )
        return (
            f"violates lambda < -1: the stage-1 annulus S2 = {s2:.1f} cm^2 is not smaller than the stage-2 "
            f"annulus S4 = {s4:.1f} cm^2 (margin S4 - S2 = {s4 - s2:+.1f} cm^2); rod-side pressure can "
            "move stage 1 against the command and let the load run away (overspeed descent). "
            "Enlarge S4 (thinner rod 2 or larger d3) or shrink S2 (thicker rod 1)"
        )

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary, SI units."""
        return {
            "d1": self.d1,
            "d2": self.d2,
            "d3": self.d3,
            "d4": self.d4,
            "S1": self.areas.S1,
            "S2": self.areas.S2,
            "S3": self.areas.S3,
            "S4": self.areas.S4,
            "lambda": self.lam,
            "meets_constraint": self.meets_constraint,
            "annulus_margin": self.annulus_margin,
            "reason": self.reason,
            "warnings": list(self.warnings),
        }


def check(d1: float, d2: float, d3: float, d4: float) -> CheckResult:
    """Check one design against the constraint, with standard-series warnings.

    Parameters
    ----------
    d1, d2, d3, d4 : float
        Diameters [m].
    """
    from dathc.model.standards import series_warnings

    a = areas(d1, d2, d3, d4)
    lam = structural_parameter(d1, d2, d3, d4)
    return CheckResult(
        d1=d1,
        d2=d2,
        d3=d3,
        d4=d4,
        areas=a,
        lam=lam,
        meets_constraint=meets_constraint(lam),
        annulus_margin=annulus_margin(a),
        warnings=tuple(series_warnings(d1, d2, d3, d4)),
    )
