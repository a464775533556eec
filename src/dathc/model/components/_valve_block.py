"""The named block a load-holding valve kind is packed into, generated from the kind's declarations.

Every kind shares the flow law (Eq. 15, :func:`~dathc.model.components.counterbalance.valve_flow`) and
the line volume, so a block starts with :data:`FLOW` (one slot each, alike for every kind); the
kind's opening law follows: its other fields declared ``packed`` (:func:`~dathc.model.components._param.param`),
in declaration order, then the numbers it derives from its fields (its class's ``BLOCK_DERIVED``, properties:
the counterbalance valve's pilot time constant ``tau_p``).
No slot is numbered by hand: :func:`slots` gives each name its index.
"""

from __future__ import annotations

from dathc.model.components._param import declared

FLOW: tuple[str, ...] = ("K_m", "p_tr", "p_ck", "k_c", "V_line")
"""The numbers every kind packs first: the flow law's coefficient at full opening (derived from
``q_main`` and ``dp_main``), transition pressure, check-stage cracking pressure and gradient, and the
line volume between PDCV port and valve."""


def layout(cls: type) -> tuple[str, ...]:
    """The names of a kind's block, in slot order: :data:`FLOW`, then its opening law's fields, then its
    derived numbers (``BLOCK_DERIVED``)."""
    own = tuple(n for n, d in declared(cls).items() if d.packed and n not in FLOW)
    return FLOW + own + tuple(getattr(cls, "BLOCK_DERIVED", ()))


def slots(cls: type) -> dict[str, int]:
    """Slot in the block of every name of a kind's :func:`layout`."""
    return {name: i for i, name in enumerate(layout(cls))}


def values(valve: object) -> tuple[float, ...]:
    """A valve's block: the value of every name of its kind's :func:`layout` [SI]."""
    return tuple(float(getattr(valve, name)) for name in layout(type(valve)))
