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
``d chi/dt = (chi_static - chi) / tau_m``. The flow law is the counterbalance valve's Eq. 15
(:func:`dathc.model.components.counterbalance.valve_flow`): piloted opening plus free-flow check.

References: manufacturers' catalogues of cartridge POCVs (pilot ratios 3:1 to 10:1, cracking
pressures 0.2-0.35 MPa); Ritelli & Vacca (2013) for their use on overrunning loads.
"""

from __future__ import annotations

from dataclasses import dataclass

from numba import njit

from dathc.model.components._validate import require_positive
from dathc.model.components.orifice import coefficient_from_rating

_LPM = 1e-3 / 60.0


@dataclass(frozen=True)
class PilotCheckParameters:
    """One pilot-operated check valve (both valves of the rig are alike).

    Attributes
    ----------
    pilot_ratio : float
        Pilot piston area over seat area R [-]. Assumed: 4, mid-range of cartridge POCVs (3:1-10:1).
    p_spring : float
        Spring force over seat area [Pa]. Assumed: 0.2 MPa, a typical cracking pressure.
    dp_open : float
        Pilot-pressure rise from first opening to full opening [Pa]. Assumed: 0.5 MPa; the poppet
        opens fully over a small pilot range.
    q_main : float
        Reverse flow at full opening [m^3/s]. Assumed: 60 L/min, as the paper's counterbalance valve.
    dp_main : float
        Pressure drop at which ``q_main`` holds [Pa]. Assumed: 1 MPa.
    p_ck : float
        Free-flow (check) cracking pressure [Pa]. Assumed: 0.17 MPa, the paper's check stage.
    k_c : float
        Free-flow gradient [m^3/(s Pa)]. Assumed: 450 L/(min MPa), the paper's check stage.
    tau_m : float
        Poppet time constant [s]. Assumed: 0.02, a poppet of a few grams against its spring.
    V_line : float
        Volume between PDCV port and valve [m^3]. Assumed: 1.0e-3, as for the counterbalance valve.
    p_tr : float
        Transition pressure of the regularised orifice [Pa]. Assumed: 0.05e6.
    """

    pilot_ratio: float = 4.0
    p_spring: float = 0.2e6
    dp_open: float = 0.5e6
    q_main: float = 60.0 * _LPM
    dp_main: float = 1.0e6
    p_ck: float = 0.17e6
    k_c: float = 450.0 * _LPM / 1e6
    tau_m: float = 0.02
    V_line: float = 1.0e-3
    p_tr: float = 0.05e6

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
