"""The load-holding valves between the PDCV and the cylinder: one interface, two implementations.

Both valves of the rig are of one kind, chosen in the system file: the paper's counterbalance
valve (:mod:`~dathc.model.components.counterbalance`, Eqs. 15-19) or a pilot-operated check valve
(:mod:`~dathc.model.components.pilot_check`). Same ports: the cap-side valve between PDCV port A
and cylinder port 1, piloted by ``p_B``; the rod-side valve mirrored. Same states: per valve the
pressure ``p_x`` of its pilot chamber (behind the pilot line's restrictor) and its opening ``chi``. Same flow law:
:func:`valve_flow`. What differs is the opening law, selected in the compiled model by the kind's number.

A valve is packed into a named block (:mod:`~dathc.model.components._valve_block`): the flow law's
numbers and the line volume (``K_m, p_tr, p_ck, k_c, V_line``, alike for every kind), then the
kind's opening-law fields, all generated from the kind's declarations; no slot is numbered by hand.
Adding a kind is one module (its parameter class and ``block_opening_rate``/``block_pilot_rate``/
``block_static_opening``) plus its entry in :data:`KINDS` and its branch in :func:`opening_rate`,
:func:`pilot_rate` and :func:`static_opening`.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from dathc.model.components import _valve_block
from dathc.model.components import counterbalance as cbv
from dathc.model.components import pilot_check as poc
from dathc.model.components.counterbalance import CounterbalanceParameters
from dathc.model.components.pilot_check import PilotCheckParameters

LoadHoldingParameters = CounterbalanceParameters | PilotCheckParameters

KINDS: dict[str, type] = {"counterbalance": CounterbalanceParameters, "pilot_check": PilotCheckParameters}
"""The registered kinds by their system-file name; the number of a kind is its position."""

NUMBER = {name: i for i, name in enumerate(KINDS)}
"""The number of every kind by name (the compiled model's ``kind``)."""
COUNTERBALANCE = NUMBER["counterbalance"]

BLOCK = max(len(_valve_block.layout(cls)) for cls in KINDS.values())
"""Packed numbers per valve: the longest kind's block (a shorter one is padded with zeros)."""

SLOT = {name: i for i, name in enumerate(_valve_block.FLOW)}
"""Slot in the block of the numbers every kind shares, by name."""
F_KM, F_PTR, F_PCK, F_KC, F_VLINE = (SLOT[n] for n in ("K_m", "p_tr", "p_ck", "k_c", "V_line"))


def kind_of(valve: LoadHoldingParameters) -> str:
    """The system-file name of a valve's kind."""
    for name, cls in KINDS.items():
        if isinstance(valve, cls):
            return name
    raise TypeError(f"not a load-holding valve: {type(valve).__name__}")


def names(kind: str) -> tuple[str, ...]:
    """The name of every slot of a kind's block, padding included (``"-"``)."""
    own = _valve_block.layout(KINDS[kind])
    return own + ("-",) * (BLOCK - len(own))


def pack(valve: LoadHoldingParameters) -> tuple[int, tuple[float, ...]]:
    """``(kind number, BLOCK numbers)`` for the compiled model."""
    own = _valve_block.values(valve)
    return NUMBER[kind_of(valve)], own + (0.0,) * (BLOCK - len(own))


OPENINGS = cbv.OPENINGS
"""The counterbalance valve's opening laws by system-file name (``[load_holding] opening``), default first."""


@njit(cache=True, error_model="numpy")
def opening_rate(
    kind: int, opening: int, chi: float, p_c: float, p_v: float, p_pilot: float, p_x: float, blk: NDArray[np.float64]
) -> float:
    """``d chi/dt`` [1/s] of a valve of ``kind`` with load pressure ``p_c``, port pressure ``p_v``, pilot
    line ``p_pilot`` and pilot chamber ``p_x`` [Pa]: the counterbalance valve's poppet on Eq. 18 (or its
    lagged opening, ``opening``), the pilot-check law otherwise."""
    if kind == COUNTERBALANCE:
        return cbv.block_opening_rate(chi, p_c, p_v, p_pilot, p_x, opening, blk)
    return poc.block_opening_rate(chi, p_c, p_v, p_pilot, p_x, opening, blk)


@njit(cache=True, error_model="numpy")
def pilot_rate(kind: int, p_x: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """``d p_x/dt`` [Pa/s] of the pilot chamber of a valve of ``kind`` fed from the pilot line ``p_pilot``."""
    if kind == COUNTERBALANCE:
        return cbv.block_pilot_rate(p_x, p_pilot, blk)
    return poc.block_pilot_rate(p_x, p_pilot, blk)


@njit(cache=True, error_model="numpy")
def static_opening(kind: int, p_c: float, p_v: float, p_pilot: float, blk: NDArray[np.float64]) -> float:
    """The opening [-] the valve settles to at steady pressures: Eq. 18 for the counterbalance valve,
    the pilot-check law otherwise (arguments as :func:`opening_rate`)."""
    if kind == COUNTERBALANCE:
        return cbv.block_static_opening(p_c, p_v, p_pilot, blk)
    return poc.block_static_opening(p_c, p_v, p_pilot, blk)


@njit(cache=True, error_model="numpy")
def valve_flow(chi: float, p_v: float, p_c: float, blk: NDArray[np.float64]) -> float:
    """Eq. 15 from valve port (``p_v``) to cylinder port (``p_c``) [m^3/s], for every kind."""
    return cbv.valve_flow(chi, p_v, p_c, blk[F_KM], blk[F_PTR], blk[F_PCK], blk[F_KC])
