"""Turbulent orifice with a regularised square root (used by every metering edge).

``q = K sign(dp) sqrt(|dp|)`` has an infinite slope at ``dp = 0``, which stalls a stiff
integrator. Below a transition pressure ``p_tr`` the root is replaced by the odd cubic

    r(dp) = sqrt(p_tr) x (5 - x^2) / 4,   x = dp / p_tr,   |x| < 1,

which matches ``sqrt(dp)`` in value and slope at ``|dp| = p_tr`` (C1) and is linear
(laminar-like) near zero. The transition is documented in ``docs/parameters.md``.
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True, error_model="numpy")
def signed_sqrt(dp: float, p_tr: float) -> float:
    """Regularised ``sign(dp) sqrt(|dp|)`` [Pa^0.5] with transition ``p_tr`` [Pa]."""
    a = abs(dp)
    if a >= p_tr:
        r = math.sqrt(a)
        return r if dp > 0.0 else -r
    x = dp / p_tr
    return math.sqrt(p_tr) * x * (5.0 - x * x) * 0.25


@njit(cache=True, error_model="numpy")
def flow(K: float, dp: float, p_tr: float) -> float:
    """Orifice flow ``q = K sign(dp) sqrt(|dp|)`` [m^3/s], regularised below ``p_tr``.

    ``K = C_d A sqrt(2/rho)`` [m^3/(s Pa^0.5)] (Eqs. 13, 14, 16).
    """
    return K * signed_sqrt(dp, p_tr)


@njit(cache=True, error_model="numpy")
def pressure_drop(K: float, q: float, p_tr: float) -> float:
    """The pressure drop [Pa] at which :func:`flow` passes ``q`` [m^3/s]: its inverse.

    ``(q/K)^2`` above the transition; below it the cubic ``x (5 - x^2)/4 = q / (K sqrt(p_tr))``,
    ``x = dp/p_tr``, solved by Newton's method from ``x = 4 r / 5`` (monotone on [-1, 1]).
    """
    r = q / (K * math.sqrt(p_tr))
    if abs(r) >= 1.0:
        return math.copysign((q / K) ** 2, q)
    x = 0.8 * r
    for _ in range(30):
        x -= (x * (5.0 - x * x) - 4.0 * r) / (5.0 - 3.0 * x * x)
    return x * p_tr


def coefficient_from_rating(q_rated: float, dp_rated: float) -> float:
    """Flow coefficient K [m^3/(s Pa^0.5)] of an edge that passes ``q_rated`` at ``dp_rated``."""
    return q_rated / math.sqrt(dp_rated)
