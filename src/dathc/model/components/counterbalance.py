"""Counterbalance valve: piloted main stage and free-flow check stage (Eqs. 15-20).

The left valve sits between PDCV port A and cylinder port 1, is held shut by the load
pressure ``p1`` and piloted open by ``p_B``; the right valve is its mirror (between B and
port 2, piloted by ``p_A``). Flow ``q_cv`` is positive from the valve port to the cylinder.

Main stage (Eqs. 16, 18): ``q_m = K_m chi_m sign(p_v - p_c) sqrt(|p_v - p_c|)`` with the static
opening ``chi_static = clip((p_c + kappa p_pilot - p_mk) / dp_open, 0, 1)``.

Real counterbalance valves damp the pilot with an orifice and their spools have mass and
friction; a purely static pilot against a heavy inertial load is a known source of
oscillation (Bak & Hansen 2013; Ritelli & Vacca 2013). The opening therefore lags the
static value: ``d chi_m/dt = (chi_static - chi_m) / tau_m``.

Check stage: Table 1 gives a linear flow-pressure gradient, used instead of the orifice form
of Eq. 17: ``q_c = k_c (p_v - p_c - p_ck)`` when positive (Eq. 19 with a linear law).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.model.components._param import Derivation, documented, param
from dathc.model.components._ranges import GRADIENT, RATED_FLOW, RATING_DP, SETTING, TRANSITION, VOLUME, MPa
from dathc.model.components._validate import require_positive
from dathc.model.components._valve_block import slots
from dathc.model.components.orifice import coefficient_from_rating, flow

_LPM = 1e-3 / 60.0


def opening_range(values: Mapping[str, float]) -> float:
    """The derived ``counterbalance.dp_open`` [Pa] of a system file: ``kappa x 0.7 MPa`` (Table 1)."""
    return values["counterbalance.kappa"] * 0.7e6


@documented
@dataclass(frozen=True)
class CounterbalanceParameters:
    """One counterbalance valve (both valves of the rig are alike); every field declared once (:func:`param`)."""

    p_mk: float = param(
        21e6, unit="Pa", display="MPa", low=SETTING[0], high=SETTING[1], packed=True,
        meaning="main-stage setting p_mk", source="Table 1",
        doc="Main-stage setting p_mk [Pa]. Table 1: 21 MPa.",
    )  # fmt: skip
    dp_open: float = param(
        3.0 * 0.7e6, unit="Pa", display="MPa", low=0.0, high=100 * MPa, bounds="(]", packed=True,
        meaning="p_mmax - p_mk of Eq. 18: kappa x 0.7 MPa", source="Table 1",
        doc="``p_mmax - p_mk`` of Eq. 18 [Pa]. From Table 1: the pilot pressure must rise 0.7 MPa above cracking "
        "for maximum opening; it enters Eq. 18 multiplied by the pilot ratio, so ``p_mmax - p_mk = kappa * 0.7 MPa "
        "= 2.1 MPa``; in a system file this default follows ``kappa`` unless given.",
        derived=Derivation(("counterbalance.kappa",), "= counterbalance.kappa x 0.7 MPa", opening_range),
    )  # fmt: skip
    kappa: float = param(
        3.0, unit="", display="", low=0.0, high=100.0, bounds="(]", packed=True,
        meaning="pilot ratio [-]", source="Table 1",
        doc="Pilot ratio [-]. Table 1: 3.",
    )  # fmt: skip
    q_main: float = param(
        60.0 * _LPM, unit="m^3/s", display="L/min", low=RATED_FLOW[0], high=RATED_FLOW[1],
        meaning="main-stage flow at maximum opening", source="Table 1",
        doc="Main-stage flow at maximum opening [m^3/s]. Table 1: 60 L/min.",
    )  # fmt: skip
    dp_main: float = param(
        1.0e6, unit="Pa", display="MPa", low=RATING_DP[0], high=RATING_DP[1],
        meaning="pressure drop at which q_main holds", source="assumed",
        doc="Pressure drop at which ``q_main`` holds [Pa]. Assumed: 1 MPa; the paper gives no rating.",
    )  # fmt: skip
    p_ck: float = param(
        0.17e6, unit="Pa", display="MPa", low=0.0, high=10 * MPa, bounds="(]", packed=True,
        meaning="check-stage cracking pressure", source="Table 1",
        doc="Check-stage cracking pressure [Pa]. Table 1: 0.17 MPa.",
    )  # fmt: skip
    k_c: float = param(
        450.0 * _LPM / 1e6, unit="m^3/s/Pa", display="L/min/MPa", low=GRADIENT[0], high=GRADIENT[1], bounds="(]",
        packed=True, stiff=1,
        meaning="check-stage flow-pressure gradient", source="Table 1",
        doc="Check-stage flow-pressure gradient [m^3/(s Pa)]. Table 1: 450 L/(min MPa).",
    )  # fmt: skip
    tau_m: float = param(
        1.0, unit="s", display="s", low=1e-4, high=100.0, packed=True, stiff=-1,
        meaning="time constant of the main-stage opening", source="assumed",
        doc="Time constant of the main-stage opening [s]. Assumed: 1.0, a damped pilot (damping orifice in the "
        "pilot line) as fitted to counterbalance valves for heavy inertial loads. With 0.1 s the paper's rig "
        "(case 8, load F1) extended with its speed oscillating +-18 mm/s about 29 mm/s; with 0.5 s a 3.8 Hz "
        "oscillation still grew near the end of stage 1's stroke; 1.0 s is the smallest value tried that keeps "
        "the rig steady and the solution converged. One value for every case.",
    )  # fmt: skip
    V_line: float = param(
        1.0e-3, unit="m^3", display="L", low=VOLUME[0], high=VOLUME[1], packed=True, stiff=-1,
        meaning="volume between PDCV port and valve V_cv", source="assumed",
        doc="Volume between PDCV port and valve, V_cv (Eq. 20) [m^3]. Assumed: 1.0e-3 (a few metres of 20 mm hose).",
    )  # fmt: skip
    p_tr: float = param(
        0.05e6, unit="Pa", display="MPa", low=TRANSITION[0], high=TRANSITION[1], bounds="(]", packed=True, stiff=-1,
        meaning="transition pressure of the regularised orifice", source="assumed",
        doc="Transition pressure of the regularised main-stage orifice [Pa]. Assumed: 0.05e6.",
    )  # fmt: skip

    def __post_init__(self) -> None:
        require_positive(self, "counterbalance")

    @property
    def K_m(self) -> float:
        """Main-stage coefficient at full opening ``C_m A_mmax sqrt(2/rho)`` [m^3/(s Pa^0.5)]."""
        return coefficient_from_rating(self.q_main, self.dp_main)


@njit(cache=True, error_model="numpy")
def static_opening(p_c: float, p_pilot: float, p_mk: float, dp_open: float, kappa: float) -> float:
    """Eq. 18: ``chi = clip((p_c + kappa p_pilot - p_mk) / dp_open, 0, 1)`` [-]."""
    chi = (p_c + kappa * p_pilot - p_mk) / dp_open
    return min(1.0, max(0.0, chi))


@njit(cache=True, error_model="numpy")
def opening_rate(
    chi: float, p_c: float, p_pilot: float, p_mk: float, dp_open: float, kappa: float, tau_m: float
) -> float:
    """``d chi/dt = (chi_static - chi) / tau_m`` [1/s] (pilot damping and spool lag)."""
    return (static_opening(p_c, p_pilot, p_mk, dp_open, kappa) - chi) / tau_m


@njit(cache=True, error_model="numpy")
def valve_flow(chi: float, p_v: float, p_c: float, K_m: float, p_tr: float, p_ck: float, k_c: float) -> float:
    """Eq. 15: ``q_cv = q_m + q_c`` from valve port (``p_v``) to cylinder port (``p_c``) [m^3/s].

    ``q_m`` (Eq. 16) through the main stage at opening ``chi`` (clipped to [0, 1]); ``q_c`` the
    check stage, linear above cracking and closed against reverse flow.
    """
    c = min(1.0, max(0.0, chi))
    q_m = flow(c * K_m, p_v - p_c, p_tr)
    dp = p_v - p_c - p_ck
    q_c = k_c * dp if dp > 0.0 else 0.0
    return q_m + q_c


# This kind's slots in its load-holding block (dathc.model.components._valve_block), by name.
_SLOT = slots(CounterbalanceParameters)
B_PMK, B_DPOPEN, B_KAPPA, B_TAUM = (_SLOT[n] for n in ("p_mk", "dp_open", "kappa", "tau_m"))


@njit(cache=True, error_model="numpy")
def block_static_opening(p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """:func:`static_opening` of a valve packed into its block ``blk`` (``p_v`` unused: the load-holding
    interface's arguments)."""
    return static_opening(p_c, p_pilot, blk[B_PMK], blk[B_DPOPEN], blk[B_KAPPA])


@njit(cache=True, error_model="numpy")
def block_opening_rate(chi: float, p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """:func:`opening_rate` of a valve packed into its block ``blk`` [1/s]."""
    return opening_rate(chi, p_c, p_pilot, blk[B_PMK], blk[B_DPOPEN], blk[B_KAPPA], blk[B_TAUM])
