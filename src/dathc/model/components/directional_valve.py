"""Proportional directional control valve, 4/3 closed centre (Eqs. 13-14).

The spool position ``x_s`` is the fraction of full opening, ``-1 <= x_s <= 1``; positive
connects P->A and B->T (extend), negative P->B and A->T (retract). Each metering edge is a
turbulent orifice of coefficient ``|x_s| K_v`` with ``K_v`` from the rated flow at the rated
pressure drop per edge. The spool follows the command ``u`` with a first-order lag.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from dathc.model.components._param import documented, param
from dathc.model.components._ranges import RATED_FLOW, RATING_DP, TRANSITION
from dathc.model.components.orifice import coefficient_from_rating, flow

_LPM = 1e-3 / 60.0


@documented
@dataclass(frozen=True)
class DirectionalValveParameters:
    """PDCV; every field declared once (:func:`param`)."""

    q_rated: float = param(
        100.0 * _LPM, unit="m^3/s", display="L/min", low=RATED_FLOW[0], high=RATED_FLOW[1],
        meaning="flow at full opening", source="Table 1",
        doc="Flow at full opening [m^3/s]. Table 1: 100 L/min.",
    )  # fmt: skip
    dp_rated: float = param(
        1.0e6, unit="Pa", display="MPa", low=RATING_DP[0], high=RATING_DP[1],
        meaning="pressure drop per metering edge at q_rated", source="assumed",
        doc="Pressure drop per metering edge at which ``q_rated`` holds [Pa]. Assumed: 1 MPa; the paper gives no "
        "rating (catalogue ratings of proportional valves are 0.5 or 1 MPa per edge).",
    )  # fmt: skip
    tau: float = param(
        0.05, unit="s", display="s", low=1e-4, high=10.0, packed=True, stiff=-1,
        meaning="spool time constant", source="assumed",
        doc="Spool time constant [s]. Assumed: 0.05, a direct-operated proportional valve's 90 % step response "
        "of ~0.1 s.",
    )  # fmt: skip
    p_tr: float = param(
        0.05e6, unit="Pa", display="MPa", low=TRANSITION[0], high=TRANSITION[1], bounds="(]", packed=True, stiff=-1,
        meaning="transition pressure of the regularised orifice", source="assumed",
        doc="Transition pressure of the regularised orifice [Pa]. Assumed: 0.05e6.",
    )  # fmt: skip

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
