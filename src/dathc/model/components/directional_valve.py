"""Proportional directional control valve, 4/3 closed centre (Eqs. 13-14).

The spool position ``x_s`` is the fraction of full opening, ``-1 <= x_s <= 1``; positive
connects P->A and B->T (extend), negative P->B and A->T (retract). Each metering edge is a
turbulent orifice of coefficient ``|x_s| K_v`` with ``K_v`` from the rated flow at the rated
pressure drop per edge. The spool follows the command ``u`` with a first-order lag.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from dathc.model.components.orifice import coefficient_from_rating, flow

_LPM = 1e-3 / 60.0


@dataclass(frozen=True)
class DirectionalValveParameters:
    """PDCV.

    Attributes
    ----------
    q_rated : float
        Flow at full opening [m^3/s]. Table 1: 100 L/min.
    dp_rated : float
        Pressure drop per metering edge at which ``q_rated`` holds [Pa]. Assumed: 1 MPa; the paper
        gives no rating (catalogue ratings of proportional valves are 0.5 or 1 MPa per edge).
    tau : float
        Spool time constant [s]. Assumed: 0.05, a direct-operated proportional valve's
        90 % step response of ~0.1 s.
    p_tr : float
        Transition pressure of the regularised orifice [Pa]. Assumed: 0.05e6.
    """

    q_rated: float = 100.0 * _LPM
    dp_rated: float = 1.0e6
    tau: float = 0.05
    p_tr: float = 0.05e6

    def __post_init__(self) -> None:
        from dathc.model.components._validate import require_positive

        require_positive(self, "pdcv")

    @property
    def K_v(self) -> float:
        """Edge coefficient at full opening ``C_d W_v x_max sqrt(2/rho)`` [m^3/(s Pa^0.5)], from the rating.

        The rating fixes the product, so the oil density needs no value of its own."""
        return coefficient_from_rating(self.q_rated, self.dp_rated)


@njit(cache=True, error_model="numpy")
def spool_rate(u: float, x_s: float, tau: float) -> float:
    """``dx_s/dt = (clip(u, -1, 1) - x_s) / tau`` [1/s]."""
    uc = min(1.0, max(-1.0, u))
    return (uc - x_s) / tau


@njit(cache=True, error_model="numpy")
def port_flows(x_s: float, p_s: float, p_A: float, p_B: float, p_tank: float, K_v: float, p_tr: float):  # type: ignore[no-untyped-def]
    """Flows out of ports A and B toward the cylinder, and the flow drawn from P (Eqs. 13-14).

    Returns
    -------
    q_A, q_B, q_P : float
        ``q_A`` [m^3/s] out of port A (P->A when ``x_s > 0``, minus A->T when ``x_s < 0``),
        ``q_B`` likewise for port B, ``q_P`` drawn from the supply node.
    """
    K = abs(x_s) * K_v
    if x_s >= 0.0:
        q_A = flow(K, p_s - p_A, p_tr)
        q_B = -flow(K, p_B - p_tank, p_tr)
        return q_A, q_B, q_A
    q_B = flow(K, p_s - p_B, p_tr)
    q_A = -flow(K, p_A - p_tank, p_tr)
    return q_A, q_B, q_B
