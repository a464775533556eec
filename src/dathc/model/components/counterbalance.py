"""Counterbalance valve: piloted main stage and free-flow check stage (Eqs. 15-20).

The left valve sits between PDCV port A and cylinder port 1, is held shut by the load
pressure ``p1`` and piloted open by ``p_B``; the right valve is its mirror (between B and
port 2, piloted by ``p_A``). Flow ``q_cv`` is positive from the valve port to the cylinder.

Main stage (Eqs. 16, 18): ``q_m = K_m chi_m sign(p_v - p_c) sqrt(|p_v - p_c|)`` with the static
opening ``chi_static = clip((p_c + kappa p_pilot - p_mk) / dp_open, 0, 1)``.

The valve as built (the default): the pilot port feeds the pilot-piston chamber through a damping
restrictor, so the pilot pressure the piston feels, ``p_x``, follows the pilot line with the time
constant ``tau_p`` of that restrictor and chamber, ``d p_x/dt = (p_pilot - p_x) / tau_p``
(:func:`pilot_rate`); the poppet follows the opening Eq. 18 gives on the *filtered* pilot ``p_x``
and the *unfiltered* load pressure ``p_c`` with its own short time constant,
``d chi_m/dt = (chi*(p_c, p_x) - chi_m) / tau_m`` (``tau_m`` about 0.02 s), so the relief path (the
load pressure on the poppet) acts within tens of milliseconds while the pilot path is damped.
``tau_p`` is derived from the restrictor's diameter ``d_x`` and the pilot volume ``V_x``
(:attr:`CounterbalanceParameters.tau_p`).

The lagged opening (``[load_holding] opening = "lagged"``, never the default) is a regularisation,
not a valve: the whole opening lags Eq. 18 on the unfiltered pressures by ``tau_lag`` (1 s), which
cancels the valve's effect on the load's motion and gives smooth, published-looking curves. It was
the model before the valve was modelled as built (docs/model.md).

Check stage: Table 1 gives a linear flow-pressure gradient, used instead of the orifice form
of Eq. 17: ``q_c = k_c (p_v - p_c - p_ck)`` when positive (Eq. 19 with a linear law).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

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
        0.02, unit="s", display="s", low=1e-4, high=100.0, packed=True, stiff=-1,
        meaning="time constant of the poppet (main stage) tau_m", source="assumed: 0.02 s, a cartridge poppet",
        doc="Time constant of the poppet (main stage) [s]: ``d chi/dt = (chi* - chi) / tau_m``. Assumed: 0.02 s, "
        "a cartridge poppet of a few grams on its spring with the flow forces on it; first-order valve models "
        "of system simulators use time constants of 5-50 ms for such poppets. Its opening follows the load "
        "pressure unfiltered, so the relief function acts within a few tau_m.",
    )  # fmt: skip
    d_x: float = param(
        0.5e-3, unit="m", display="mm", low=0.05e-3, high=20e-3, packed=False,
        meaning="diameter of the pilot line's damping restrictor d_x",
        source="assumed: 0.5 mm, the damping orifices of cartridge counterbalance valves are 0.3-1 mm",
        doc="Diameter of the damping restrictor between the pilot port and the pilot-piston chamber [m]. "
        "Assumed: 0.5 mm; the damping orifices fitted to counterbalance valves for heavy inertial loads are "
        "0.3-1 mm. With ``V_x`` it sets ``tau_p`` (the class's ``tau_p``).",
    )  # fmt: skip
    V_x: float = param(
        0.5e-6, unit="m^3", display="mL", low=1e-9, high=1e-3, packed=False,
        meaning="pilot volume V_x: oil the pilot chamber takes in from cracking to full opening",
        source="assumed: 0.5 mL, a pilot piston of about 10 mm over a few millimetres",
        doc="Pilot volume [m^3]: the oil the pilot-piston chamber takes in through the restrictor as the pilot "
        "rises over its span ``dp_open / kappa`` (cracking to full opening), the piston's swept volume; the "
        "oil's own compression in the chamber is negligible beside it. Assumed: 0.5 mL, a pilot piston of about "
        "10 mm diameter moving a few millimetres. With ``d_x`` it sets ``tau_p``.",
    )  # fmt: skip
    tau_lag: float = param(
        1.0, unit="s", display="s", low=1e-4, high=100.0, packed=True, stiff=-1,
        meaning="lag of the whole opening, used only with the lagged opening (a regularisation)",
        source="assumed: 1.0 s, the smallest lag that kept the paper's rig steady",
        doc="Lag of the whole opening [s], used only with ``[load_holding] opening = \"lagged\"``, a "
        "regularisation that filters the valve's effect away (not a valve): ``d chi/dt = (chi_static - chi) / "
        "tau_lag`` on the unfiltered pressures. Assumed: 1.0 s, the smallest value tried that kept the paper's "
        "rig (case 8, load F1) steady: 0.1 s oscillated +-18 mm/s about 29 mm/s, 0.5 s grew a 3.8 Hz "
        "oscillation near the end of stage 1's stroke.",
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

    BLOCK_DERIVED: ClassVar[tuple[str, ...]] = ("tau_p",)
    """Numbers of this kind's block derived from its fields (packed after them)."""

    @property
    def K_m(self) -> float:
        """Main-stage coefficient at full opening ``C_m A_mmax sqrt(2/rho)`` [m^3/(s Pa^0.5)]."""
        return coefficient_from_rating(self.q_main, self.dp_main)

    @property
    def tau_p(self) -> float:
        """Time constant of the pilot line [s]: :func:`pilot_time_constant` of ``d_x``, ``V_x`` and the pilot
        span ``dp_open / kappa`` (0.10 s with the defaults)."""
        return pilot_time_constant(self.d_x, self.V_x, self.dp_open / self.kappa)


PILOT_CD = 0.61
"""Discharge coefficient of the pilot restrictor [-]: a sharp-edged orifice."""
PILOT_RHO = 870.0
"""Oil density in the pilot restrictor [kg/m^3]: a mineral oil (ISO VG 46) at 40-50 degC."""


def pilot_time_constant(d_x: float, V_x: float, dp_span: float) -> float:
    """Time constant of the pilot line ``tau_p = V_x / q_x(dp_span)`` [s].

    The pilot chamber takes in ``V_x`` [m^3] as its pressure rises over the pilot span ``dp_span``
    [Pa] (``dp_open / kappa``, 0.7 MPa in Table 1), so its capacitance is ``C_x = V_x / dp_span``;
    the restrictor of diameter ``d_x`` [m] is a sharp-edged orifice, ``q_x = C_d (pi d_x^2 / 4)
    sqrt(2 dp / rho)``, whose secant conductance over the same span is ``G_x = q_x(dp_span) /
    dp_span``. ``tau_p = C_x / G_x = V_x / q_x(dp_span)``: the time the restrictor takes to pass the
    pilot volume at the span's pressure drop. With the defaults (0.5 mm, 0.5 mL, 0.7 MPa, ``C_d``
    0.61, 870 kg/m^3) ``q_x = 4.8 mL/s`` and ``tau_p = 0.10 s``, inside the 0.06-0.2 s of damped
    pilots (docs/model.md).
    """
    q_x = PILOT_CD * math.pi * d_x * d_x / 4.0 * math.sqrt(2.0 * dp_span / PILOT_RHO)
    return V_x / q_x


@njit(cache=True, error_model="numpy")
def static_opening(p_c: float, p_pilot: float, p_mk: float, dp_open: float, kappa: float) -> float:
    """Eq. 18: ``chi = clip((p_c + kappa p_pilot - p_mk) / dp_open, 0, 1)`` [-]."""
    chi = (p_c + kappa * p_pilot - p_mk) / dp_open
    return min(1.0, max(0.0, chi))


@njit(cache=True, error_model="numpy")
def pilot_rate(p_x: float, p_pilot: float, tau_p: float) -> float:
    """``d p_x/dt = (p_pilot - p_x) / tau_p`` [Pa/s]: the pilot chamber behind its restrictor."""
    return (p_pilot - p_x) / tau_p


@njit(cache=True, error_model="numpy")
def opening_rate(
    chi: float, p_c: float, p_pilot: float, p_mk: float, dp_open: float, kappa: float, tau_m: float
) -> float:
    """``d chi/dt = (chi_static - chi) / tau_m`` [1/s]: Eq. 18 on the load pressure ``p_c`` and the pilot
    ``p_pilot`` the piston feels, followed with the time constant ``tau_m`` (as built: the poppet's
    ``tau_m`` on the filtered pilot ``p_x``; lagged: ``tau_lag`` on the unfiltered pilot)."""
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
B_PMK, B_DPOPEN, B_KAPPA, B_TAUM, B_TAULAG, B_TAUP = (
    _SLOT[n] for n in ("p_mk", "dp_open", "kappa", "tau_m", "tau_lag", "tau_p")
)
AS_BUILT, LAGGED = 0, 1
"""The opening laws by number (the compiled model's ``holding_opening``): :data:`OPENINGS`'s positions."""
OPENINGS: tuple[str, ...] = ("as_built", "lagged")
"""The opening laws by their system-file name (``[load_holding] opening``): the valve as built, the default,
and the lagged opening, a regularisation (module docstring)."""


@njit(cache=True, error_model="numpy")
def block_static_opening(p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """:func:`static_opening` of a valve packed into its block ``blk`` (``p_v`` unused: the load-holding
    interface's arguments)."""
    return static_opening(p_c, p_pilot, blk[B_PMK], blk[B_DPOPEN], blk[B_KAPPA])


@njit(cache=True, error_model="numpy")
def block_opening_rate(
    chi: float, p_c: float, p_v: float, p_pilot: float, p_x: float, opening: int, blk: NDArray[np.float64]
) -> float:
    """``d chi/dt`` [1/s] of a valve packed into its block ``blk``: as built (``opening`` :data:`AS_BUILT`),
    Eq. 18 on the filtered pilot ``p_x`` followed by the poppet's ``tau_m``; lagged, Eq. 18 on the
    unfiltered pilot followed by ``tau_lag`` (``p_v`` unused)."""
    if opening == LAGGED:
        return opening_rate(chi, p_c, p_pilot, blk[B_PMK], blk[B_DPOPEN], blk[B_KAPPA], blk[B_TAULAG])
    return opening_rate(chi, p_c, p_x, blk[B_PMK], blk[B_DPOPEN], blk[B_KAPPA], blk[B_TAUM])


@njit(cache=True, error_model="numpy")
def block_pilot_rate(p_x: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """:func:`pilot_rate` of a valve packed into its block ``blk`` [Pa/s]."""
    return pilot_rate(p_x, p_pilot, blk[B_TAUP])
