"""The load-holding valves between the PDCV and the cylinder: one interface, two implementations.

Both valves of the rig are of one kind, chosen in the system file: the paper's counterbalance
valve (:mod:`~dathc.model.components.counterbalance`, Eqs. 15-19) or a pilot-operated check valve
(:mod:`~dathc.model.components.pilot_check`). Same ports: the cap-side valve between PDCV port A
and cylinder port 1, piloted by ``p_B``; the rod-side valve mirrored. Same states: one opening
``chi`` per valve. Same flow law: :func:`valve_flow`. What differs is the opening law, selected in
the compiled model by the kind's number.

A valve is packed into :data:`BLOCK` numbers: four of its opening law, then the flow law's
``K_m, p_tr, p_ck, k_c``. Adding a kind is one module plus an entry in :data:`KINDS` and a branch
in :func:`opening_rate`.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.model.components import counterbalance as cbv
from dathc.model.components import pilot_check as poc
from dathc.model.components.counterbalance import CounterbalanceParameters
from dathc.model.components.pilot_check import PilotCheckParameters

LoadHoldingParameters = CounterbalanceParameters | PilotCheckParameters

KINDS: dict[str, type] = {"counterbalance": CounterbalanceParameters, "pilot_check": PilotCheckParameters}
"""The registered kinds by their system-file name; the number of a kind is its position."""

BLOCK = 8
"""Packed numbers per valve kind."""


def kind_of(valve: LoadHoldingParameters) -> str:
    """The system-file name of a valve's kind."""
    for name, cls in KINDS.items():
        if isinstance(valve, cls):
            return name
    raise TypeError(f"not a load-holding valve: {type(valve).__name__}")


def pack(valve: LoadHoldingParameters) -> tuple[int, tuple[float, ...]]:
    """``(kind number, BLOCK numbers)`` for the compiled model."""
    if isinstance(valve, CounterbalanceParameters):
        law: tuple[float, ...] = (valve.p_mk, valve.dp_open, valve.kappa, valve.tau_m)
    else:
        law = (valve.pilot_ratio, valve.p_spring, valve.dp_open, valve.tau_m)
    return list(KINDS).index(kind_of(valve)), (*law, valve.K_m, valve.p_tr, valve.p_ck, valve.k_c)


@njit(cache=True, error_model="numpy")
def opening_rate(kind: int, chi: float, p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """``d chi/dt`` [1/s] of a valve of ``kind`` with load pressure ``p_c``, port pressure ``p_v`` and
    pilot ``p_pilot`` [Pa]: Eq. 18 with its lag for the counterbalance valve, the pilot-check law otherwise."""
    if kind == 0:
        return cbv.opening_rate(chi, p_c, p_pilot, blk[0], blk[1], blk[2], blk[3])
    return poc.opening_rate(chi, p_c, p_v, p_pilot, blk[0], blk[1], blk[2], blk[3])


@njit(cache=True, error_model="numpy")
def static_opening(kind: int, p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """The opening [-] the valve settles to at steady pressures: Eq. 18 for the counterbalance valve,
    the pilot-check law otherwise (arguments as :func:`opening_rate`)."""
    if kind == 0:
        return cbv.static_opening(p_c, p_pilot, blk[0], blk[1], blk[2])
    return poc.static_opening(p_c, p_v, p_pilot, blk[0], blk[1], blk[2])


@njit(cache=True, error_model="numpy")
def valve_flow(chi: float, p_v: float, p_c: float, blk: NDArray[np.float64]) -> float:
    """Eq. 15 from valve port (``p_v``) to cylinder port (``p_c``) [m^3/s], for every kind."""
    return cbv.valve_flow(chi, p_v, p_c, blk[4], blk[5], blk[6], blk[7])
