"""Pilot-operated check valve (POCV): a load-holding valve without a relief function.

The valve sits where the paper's counterbalance valve sits (between PDCV port A and cylinder port 1,
piloted by ``p_B``; the other valve mirrored). Flow from the valve port to the cylinder lifts the
poppet off its seat like a check valve. Reverse flow, out of the cylinder, needs the pilot: a
pilot piston of ``pilot_ratio`` times the seat area pushes the poppet open against the load
pressure on the seat and the spring,

``chi_static = clip((R p_pilot - (p_c - p_v) - p_spring) / (R dp_open), 0, 1)``,

where ``R`` is the pilot ratio, ``p_c`` the cylinder-side (load) pressure, ``p_v`` the valve-port
pressure and ``p_spring`` the spring's pressure on the seat. Unlike the counterbalance valve's
Eq. 18, the load pressure *closes* this valve: it holds the load but does not meter an
overrunning one, and it has no relief function. The poppet follows with a short lag,
``d chi/dt = (chi_static - chi) / tau_m``, on the pilot line's pressure as it is: this kind keeps its
law. Its pilot-chamber state ``p_x`` (every load-holding valve has one, :mod:`~dathc.model.layout`)
follows the pilot with the poppet's ``tau_m`` and is not read by the law: a POCV's pilot piston opens
it fully once the pilot is well past its ratio, so a damped pilot changes when it opens, not how it
meters. The flow law is the counterbalance valve's Eq. 15
(:func:`dathc.model.components.counterbalance.valve_flow`): piloted opening plus free-flow check.

References: manufacturers' catalogues of cartridge POCVs (pilot ratios 3:1 to 10:1, cracking
pressures 0.2-0.35 MPa); Ritelli & Vacca (2013) for their use on overrunning loads.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.model.components._param import documented, param
from dathc.model.components._ranges import GRADIENT, RATED_FLOW, RATING_DP, TRANSITION, VOLUME, MPa
from dathc.model.components._validate import require_positive
from dathc.model.components._valve_block import slots
from dathc.model.components.orifice import coefficient_from_rating

_LPM = 1e-3 / 60.0


@documented
@dataclass(frozen=True)
class PilotCheckParameters:
    """One pilot-operated check valve (both valves of the rig are alike); every field declared once (:func:`param`)."""

    pilot_ratio: float = param(
        4.0, unit="", display="", low=0.0, high=100.0, bounds="(]", packed=True,
        meaning="pilot piston area over seat area R [-]",
        source="assumed: 4, mid-range of cartridge POCVs (3:1-10:1)",
        doc="Pilot piston area over seat area R [-]. Assumed: 4, mid-range of cartridge POCVs (3:1-10:1).",
    )  # fmt: skip
    p_spring: float = param(
        0.2e6, unit="Pa", display="MPa", low=0.0, high=10 * MPa, bounds="(]", packed=True,
        meaning="spring force over seat area", source="assumed: 0.2 MPa, a typical POCV cracking pressure",
        doc="Spring force over seat area [Pa]. Assumed: 0.2 MPa, a typical cracking pressure.",
    )  # fmt: skip
    dp_open: float = param(
        0.5e6, unit="Pa", display="MPa", low=0.0, high=100 * MPa, bounds="(]", packed=True,
        meaning="pilot-pressure rise from first to full opening",
        source="assumed: 0.5 MPa, a poppet opens over a small pilot range",
        doc="Pilot-pressure rise from first opening to full opening [Pa]. Assumed: 0.5 MPa; the poppet opens "
        "fully over a small pilot range.",
    )  # fmt: skip
    q_main: float = param(
        60.0 * _LPM, unit="m^3/s", display="L/min", low=RATED_FLOW[0], high=RATED_FLOW[1],
        meaning="reverse (piloted) flow at full opening",
        source="assumed: 60 L/min, as the counterbalance valve (Table 1)",
        doc="Reverse flow at full opening [m^3/s]. Assumed: 60 L/min, as the paper's counterbalance valve.",
    )  # fmt: skip
    dp_main: float = param(
        1.0e6, unit="Pa", display="MPa", low=RATING_DP[0], high=RATING_DP[1],
        meaning="pressure drop at which q_main holds", source="assumed: 1 MPa, as the counterbalance valve",
        doc="Pressure drop at which ``q_main`` holds [Pa]. Assumed: 1 MPa.",
    )  # fmt: skip
    p_ck: float = param(
        0.17e6, unit="Pa", display="MPa", low=0.0, high=10 * MPa, bounds="(]", packed=True,
        meaning="free-flow (check) cracking pressure", source="assumed: 0.17 MPa, as the paper's check stage",
        doc="Free-flow (check) cracking pressure [Pa]. Assumed: 0.17 MPa, the paper's check stage.",
    )  # fmt: skip
    k_c: float = param(
        450.0 * _LPM / 1e6, unit="m^3/s/Pa", display="L/min/MPa", low=GRADIENT[0], high=GRADIENT[1], bounds="(]",
        packed=True, stiff=1,
        meaning="free-flow gradient", source="assumed: 450 L/min/MPa, as the paper's check stage",
        doc="Free-flow gradient [m^3/(s Pa)]. Assumed: 450 L/(min MPa), the paper's check stage.",
    )  # fmt: skip
    tau_m: float = param(
        0.02, unit="s", display="s", low=1e-4, high=100.0, packed=True, stiff=-1,
        meaning="poppet time constant", source="assumed: 0.02 s, a poppet of a few grams against its spring",
        doc="Poppet time constant [s]. Assumed: 0.02, a poppet of a few grams against its spring.",
    )  # fmt: skip
    V_line: float = param(
        1.0e-3, unit="m^3", display="L", low=VOLUME[0], high=VOLUME[1], packed=True, stiff=-1,
        meaning="volume between PDCV port and valve", source="assumed: 1 L, as for the counterbalance valve",
        doc="Volume between PDCV port and valve [m^3]. Assumed: 1.0e-3, as for the counterbalance valve.",
    )  # fmt: skip
    p_tr: float = param(
        0.05e6, unit="Pa", display="MPa", low=TRANSITION[0], high=TRANSITION[1], bounds="(]", packed=True, stiff=-1,
        meaning="transition pressure of the regularised orifice",
        source="assumed: 0.05 MPa, as the counterbalance valve",
        doc="Transition pressure of the regularised orifice [Pa]. Assumed: 0.05e6.",
    )  # fmt: skip

    def __post_init__(self) -> None:
        require_positive(self, "pilot_check")

    @property
    def K_m(self) -> float:
        """Coefficient at full opening [m^3/(s Pa^0.5)]."""
        return coefficient_from_rating(self.q_main, self.dp_main)


@njit(cache=True, error_model="numpy")
def static_opening(p_c: float, p_v: float, p_pilot: float, ratio: float, p_spring: float, dp_open: float) -> float:
    """``clip((R p_pilot - (p_c - p_v) - p_spring) / (R dp_open), 0, 1)`` [-] (module docstring)."""
    chi = (ratio * p_pilot - (p_c - p_v) - p_spring) / (ratio * dp_open)
    return min(1.0, max(0.0, chi))


@njit(cache=True, error_model="numpy")
def opening_rate(
    chi: float, p_c: float, p_v: float, p_pilot: float, ratio: float, p_spring: float, dp_open: float, tau_m: float
) -> float:
    """``d chi/dt = (chi_static - chi) / tau_m`` [1/s]."""
    return (static_opening(p_c, p_v, p_pilot, ratio, p_spring, dp_open) - chi) / tau_m


# This kind's slots in its load-holding block (dathc.model.components._valve_block), by name.
_SLOT = slots(PilotCheckParameters)
B_RATIO, B_PSPRING, B_DPOPEN, B_TAUM = (_SLOT[n] for n in ("pilot_ratio", "p_spring", "dp_open", "tau_m"))


@njit(cache=True, error_model="numpy")
def block_static_opening(p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """:func:`static_opening` of a valve packed into its block ``blk`` [-]."""
    return static_opening(p_c, p_v, p_pilot, blk[B_RATIO], blk[B_PSPRING], blk[B_DPOPEN])


@njit(cache=True, error_model="numpy")
def block_opening_rate(
    chi: float, p_c: float, p_v: float, p_pilot: float, p_x: float, opening: int, blk: NDArray[np.float64]
) -> float:
    """:func:`opening_rate` of a valve packed into its block ``blk`` [1/s] (``p_x`` and ``opening`` unused:
    this kind's law reads the pilot line as it is)."""
    return opening_rate(chi, p_c, p_v, p_pilot, blk[B_RATIO], blk[B_PSPRING], blk[B_DPOPEN], blk[B_TAUM])


@njit(cache=True, error_model="numpy")
def block_pilot_rate(p_x: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """``d p_x/dt = (p_pilot - p_x) / tau_m`` [Pa/s]: the pilot chamber's pressure, followed with the poppet's
    time constant (not read by this kind's law, module docstring)."""
    return (p_pilot - p_x) / blk[B_TAUM]
