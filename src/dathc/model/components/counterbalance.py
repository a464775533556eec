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

from dataclasses import dataclass

from numba import njit

from dathc.model.components._validate import require_positive
from dathc.model.components.orifice import coefficient_from_rating, flow

_LPM = 1e-3 / 60.0


@dataclass(frozen=True)
class CounterbalanceParameters:
    """One counterbalance valve (both valves of the rig are alike).

    Attributes
    ----------
    p_mk : float
        Main-stage setting p_mk [Pa]. Table 1: 21 MPa.
    dp_open : float
        ``p_mmax - p_mk`` of Eq. 18 [Pa]. From Table 1: the pilot pressure must rise 0.7 MPa above
        cracking for maximum opening; it enters Eq. 18 multiplied by the pilot ratio, so
        ``p_mmax - p_mk = kappa * 0.7 MPa = 2.1 MPa``; in a system file this default follows
        ``kappa`` unless given.
    kappa : float
        Pilot ratio [-]. Table 1: 3.
    q_main : float
        Main-stage flow at maximum opening [m^3/s]. Table 1: 60 L/min.
    dp_main : float
        Pressure drop at which ``q_main`` holds [Pa]. Assumed: 1 MPa; the paper gives no rating.
    p_ck : float
        Check-stage cracking pressure [Pa]. Table 1: 0.17 MPa.
    k_c : float
        Check-stage flow-pressure gradient [m^3/(s Pa)]. Table 1: 450 L/(min MPa).
    tau_m : float
        Time constant of the main-stage opening [s]. Assumed: 1.0, a damped pilot (damping orifice
        in the pilot line) as fitted to counterbalance valves for heavy inertial loads. With 0.1 s
        the paper's rig (case 8, load F1) extended with its speed oscillating +-18 mm/s about
        29 mm/s; with 0.5 s a 3.8 Hz oscillation still grew near the end of stage 1's stroke; 1.0 s
        is the smallest value tried that keeps the rig steady and the solution converged. One value
        for every case.
    V_line : float
        Volume between PDCV port and valve, V_cv (Eq. 20) [m^3]. Assumed: 1.0e-3 (a few metres
        of 20 mm hose).
    p_tr : float
        Transition pressure of the regularised main-stage orifice [Pa]. Assumed: 0.05e6.
    """

    p_mk: float = 21e6
    dp_open: float = 3.0 * 0.7e6
    kappa: float = 3.0
    q_main: float = 60.0 * _LPM
    dp_main: float = 1.0e6
    p_ck: float = 0.17e6
    k_c: float = 450.0 * _LPM / 1e6
    tau_m: float = 1.0
    V_line: float = 1.0e-3
    p_tr: float = 0.05e6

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
