"""The geometry of an N-stage DATHC: the diameter limits and the one diameter validation, the minimum
wall, the areas ``B_k``, ``C_k``, ``A_k`` and the stage balances (D1) (``docs/constraint.md`` §1).

Pure functions of SI values; part of :mod:`dathc.model.nstage` (which re-exports every name), kept
apart from the constraint's terms (:mod:`dathc.model.nstage_terms`) and its verdict.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from dathc.errors import DesignError

DIAMETER_MIN = 1e-3
"""Smallest diameter accepted [m]: 1 mm (a pilot-sized rod; below it the model has no meaning)."""
DIAMETER_MAX = 5.0
"""Largest diameter accepted [m]: 5 m (beyond the largest press and dam-gate cylinders built).

The range also keeps ``d**2`` and the areas' products finite and nonzero in floating point."""
STAGES_MIN = 2
"""Fewest stages accepted: 2 (the paper's cylinder)."""
STAGES_MAX = 6
"""Most stages accepted: 6 (12 diameters; telescopic cylinders built have at most about six)."""


def diameter_names(n_stages: int) -> tuple[str, ...]:
    """The names ``("d1", ..., "d2N")`` of an N-stage cylinder's diameters, outer to inner."""
    return tuple(f"d{i}" for i in range(1, 2 * n_stages + 1))


def validate_diameters(diameters: Sequence[float]) -> None:
    """Check 2N diameters [m], outer to inner, for N = 2..6 stages: the one diameter validation.

    An even count from 4 to 12; each value a finite number in [:data:`DIAMETER_MIN`,
    :data:`DIAMETER_MAX`] = [1 mm, 5 m]; nested, strictly decreasing d1 > d2 > ... > d2N. The
    paper's two-stage check (:func:`dathc.model.constraint.validate_diameters`) is this with N = 2.

    Raises
    ------
    DesignError
        One line naming the count or the first diameter that breaks a rule, e.g.
        ``d4 = 150 mm must be smaller than d3 = 140 mm``, ``d1 = 6.78e+21 mm must lie in [1, 5000] mm``
        or ``d5 = 190 mm must be smaller than d4 = 185 mm (rod 2 is a tube: ...)``.
    """
    n = len(diameters)
    if n % 2 or not 2 * STAGES_MIN <= n <= 2 * STAGES_MAX:
        raise DesignError(
            f"diameters: expected an even number from {2 * STAGES_MIN} to {2 * STAGES_MAX} "
            f"(2N for N = {STAGES_MIN} to {STAGES_MAX} stages), got {n}"
        )
    names = diameter_names(n // 2)
    for name, value in zip(names, diameters, strict=True):
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise DesignError(f"{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise DesignError(f"{name} = {value} must be finite")
        if value <= 0.0:
            raise DesignError(f"{name} = {_mm(value)} must be greater than zero")
        if not DIAMETER_MIN <= value <= DIAMETER_MAX:
            raise DesignError(f"{name} = {_mm(value)} must lie in [{DIAMETER_MIN * 1e3:g}, {DIAMETER_MAX * 1e3:g}] mm")
    for i in range(1, n):
        if not diameters[i] < diameters[i - 1]:
            # index i (0-based) is d(i+1); an odd name d(2k+1) is the bore of stage k's tube
            tube = (
                f" (rod {i // 2} is a tube: its bore {names[i]} must be smaller than its outer diameter {names[i - 1]})"
                if i % 2 == 0
                else ""
            )
            raise DesignError(
                f"{names[i]} = {diameters[i] * 1e3:g} mm must be smaller than {names[i - 1]} = "
                f"{diameters[i - 1] * 1e3:g} mm" + tube
            )


def _mm(value: float) -> str:
    """``value`` [m] as ``"220 mm"`` for a message; in m where mm would overflow (``1e308 m``)."""
    return f"{value * 1e3:g} mm" if abs(value) < 1e300 else f"{value:g} m"


WALL_MIN = 5e-3
"""Least radial wall of a cylinder read from a system file [m]: the design screen's documented minimum
tube wall (``walls.tube_min`` = 5 mm, docs/parameters.md), applied to every radial step of the
nesting (:func:`thin_walls`)."""


def thin_walls(diameters: Sequence[float], wall_min: float = WALL_MIN) -> list[tuple[int, float]]:
    """The radial walls of a nesting thinner than ``wall_min``: ``(i, (d(i) - d(i+1))/2)`` [m], 0-based.

    Every step between adjacent diameters (outer to inner) is material: ``(d(2k-1) - d(2k))/2`` is
    the stage-k gland and piston head (between the bore stage k slides in and its tube), and
    ``(d(2k) - d(2k+1))/2`` the stage-k tube wall. A wall within 1 nm of ``wall_min`` passes (the
    three-stage rig's 250/240 mm gland is 5 mm to round-off).
    """
    d = [float(x) for x in diameters]
    return [(i, 0.5 * (d[i] - d[i + 1])) for i in range(len(d) - 1) if 0.5 * (d[i] - d[i + 1]) < wall_min - 1e-9]


def chamber_areas(diameters: Sequence[Any], pi: Any = math.pi) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    """Bores ``B_k`` and annuli ``C_k`` of an N-stage cylinder, k = 1..N (docs/constraint.md, §1).

    ``B_k = pi d(2k-1)^2/4`` [m^2], ``C_k = pi (d(2k-1)^2 - d(2k)^2)/4`` [m^2]. For N = 2:
    ``B_1 = S1 + S3``, ``B_2 = S3``, ``C_1 = S2``, ``C_2 = S4`` (paper, under Eqs. 1-2).

    No validation and plain arithmetic only: pass ``pi=sympy.pi`` and symbols for a symbolic
    result; :func:`stage_areas` is the checked entry point.

    Parameters
    ----------
    diameters : sequence
        d1..d2N [m], outer to inner.
    pi : number
        The number pi (``math.pi``, or ``sympy.pi`` for symbolic work).

    Returns
    -------
    tuple
        ``(bores, annuli)``, each of length N [m^2].
    """
    q = pi / 4
    n = len(diameters) // 2
    bores = tuple(q * diameters[2 * k] ** 2 for k in range(n))
    annuli = tuple(
        q * (diameters[2 * k] - diameters[2 * k + 1]) * (diameters[2 * k] + diameters[2 * k + 1]) for k in range(n)
    )
    return bores, annuli


@dataclass(frozen=True)
class StageAreas:
    """Working areas of an N-stage DATHC [m^2], stages outer to inner (index 0 is stage 1)."""

    bore: tuple[float, ...]
    """``B_k = pi d(2k-1)^2/4``: the bore stage k slides in [m^2]."""
    annulus: tuple[float, ...]
    """``C_k = pi (d(2k-1)^2 - d(2k)^2)/4``: the stage-k annulus under p2 [m^2]."""

    @property
    def n_stages(self) -> int:
        """N, the number of stages."""
        return len(self.bore)

    @property
    def piston(self) -> tuple[float, ...]:
        """``A_k = B_k - B_(k+1)``: the piston-k ring under p1 [m^2] (``A_N = B_N``)."""
        b = (*self.bore, 0.0)
        return tuple(b[k] - b[k + 1] for k in range(self.n_stages))


def stage_areas(diameters: Sequence[float]) -> StageAreas:
    """Validated working areas from 2N diameters [m] (docs/constraint.md, §1).

    Raises
    ------
    DesignError
        From :func:`validate_diameters`.
    """
    validate_diameters(diameters)
    bores, annuli = chamber_areas([float(d) for d in diameters])
    return StageAreas(bore=tuple(bores), annulus=tuple(annuli))


def stage_forces(bores: Sequence[Any], annuli: Sequence[Any], p1: Any, p2: Any, F: Any) -> tuple[Any, ...]:
    """Net outward force on every stage from the pressures and the load, contacts left out [N].

    The quasi-static force balance of stage k (D1, generalising paper Eqs. 1-2 under the
    assumptions (a)-(c) with f = 0) is ``h_k + T_k - T_(k+1) = 0`` with

    ``h_k = p1 A_k + p2 (C_(k+1) - C_k) - F [k = N]``,

    where ``T_k`` is the contact force of the outer neighbour (the barrel for k = 1) on stage k,
    outward positive, nonzero only while stage k rests on a stop (D2). For N = 2, ``h_2 = p1 S3 -
    p2 S4 - F`` (Eq. 1, ``T_2 = F12``) and ``h_1 = p1 S1 + p2 (S4 - S2)`` (Eq. 2, ``T_1 = -F01``).

    Parameters
    ----------
    bores, annuli : sequence
        ``B_k`` and ``C_k`` [m^2], k = 1..N.
    p1, p2 : number
        Cap-side and rod-side pressures [Pa].
    F : number
        Load on stage N [N], positive compressing the cylinder.

    Returns
    -------
    tuple
        ``h_1 .. h_N`` [N].
    """
    n = len(bores)
    b = (*bores, 0)
    c = (*annuli, 0)
    return tuple(p1 * (b[k] - b[k + 1]) + p2 * (c[k + 1] - c[k]) - (F if k == n - 1 else 0) for k in range(n))
