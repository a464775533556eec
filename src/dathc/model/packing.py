"""The packed parameter vector of the compiled model, declared once.

Every number the right-hand side reads is declared with its name, unit and how it is taken from a
:class:`~dathc.model.system.SystemParameters`: a component field declared ``packed`` (its
:func:`~dathc.model.components._param.param`) is packed as ``"<table>.<field>"`` (``"fluid.beta"``),
generated; the numbers derived from several fields (geometry, areas, rated coefficients) are the
declared derivations of :data:`DERIVED`. The slots ``K_*`` and the per-stage block offsets are
generated from the declarations. The vector is the scalars of :data:`SCALARS`, then the
load-holding valve's named block (:data:`~dathc.model.components.load_holding.BLOCK` numbers), then
one block of N numbers per entry of :data:`STAGE_BLOCKS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from dathc.model.components import load_holding
from dathc.model.components._param import declared
from dathc.model.components.beam import cylinder_length, geometry
from dathc.model.components.registry import COMPONENTS

if TYPE_CHECKING:
    from dathc.model.system import SystemParameters


class Scalar(NamedTuple):
    """One packed scalar: name, SI unit, and its value in a system."""

    name: str
    unit: str
    get: Callable[[SystemParameters], float]


def _l0(sp: SystemParameters) -> float:
    g = geometry(sp.beam)
    return float(cylinder_length(0.0, g.l1, g.l2, g.alpha))


DERIVED: tuple[Scalar, ...] = (
    Scalar("n_stages", "-", lambda sp: float(sp.cylinder.n_stages)),
    Scalar("q_g", "m^3/s", lambda sp: sp.pump.geometric_flow),
    Scalar("c_p", "m^3/(s Pa)", lambda sp: sp.pump.c_p),
    Scalar("K_v", "m^3/(s Pa^0.5)", lambda sp: sp.pdcv.K_v),
    Scalar("holding_kind", "-", lambda sp: float(load_holding.pack(sp.load_holding_valve)[0])),
    Scalar("holding_opening", "-", lambda sp: float(load_holding.OPENINGS.index(sp.opening))),
    Scalar("V10", "m^3", lambda sp: sp.cylinder.V10),
    Scalar("V20", "m^3", lambda sp: sp.cylinder.V20),
    Scalar("l1", "m", lambda sp: geometry(sp.beam).l1),
    Scalar("l2", "m", lambda sp: geometry(sp.beam).l2),
    Scalar("alpha", "rad", lambda sp: geometry(sp.beam).alpha),
    Scalar("l_g", "m", lambda sp: geometry(sp.beam).l_g),
    Scalar("theta", "rad", lambda sp: geometry(sp.beam).theta),
    Scalar("J", "kg m^2", lambda sp: sp.beam.inertia),
    Scalar("L0", "m", _l0),
    Scalar("beta2", "rad", lambda sp: math.atan2(sp.beam.y_o2, sp.beam.x_o2)),
)
"""The derived scalars: each from several fields (or a property) of a system."""


def _field(section: str, name: str) -> Callable[[SystemParameters], float]:
    return lambda sp: float(getattr(getattr(sp, section), name))


def _declared_scalars() -> tuple[Scalar, ...]:
    """A scalar for every field declared ``packed``, but the load-holding valves' (packed in their block)."""
    return tuple(
        Scalar(f"{section}.{name}", d.unit, _field(section, name))
        for section, cls in COMPONENTS.items()
        if section not in load_holding.KINDS
        for name, d in declared(cls).items()
        if d.packed
    )


SCALARS: tuple[Scalar, ...] = DERIVED + _declared_scalars()
"""The scalars, in slot order: the derived ones, then the declared fields."""

STAGE_BLOCKS: tuple[tuple[str, str], ...] = (
    ("bore", "m^2"),
    ("piston", "m^2"),
    ("annulus", "m^2"),
    ("strokes", "m"),
    ("masses", "kg"),
    ("coulomb_friction", "N"),
    ("viscous_friction", "N s/m"),
    ("stop_stiffness", "N/m"),
    ("stop_damping", "N s/m"),
)
"""The per-stage blocks (name in :meth:`CylinderParameters.stage_arrays`, SI unit), in order."""

SLOT = {s.name: i for i, s in enumerate(SCALARS)}
"""Slot of every scalar by name."""
HOLDING = len(SCALARS)
"""First slot of the load-holding valve's block."""
STAGES = HOLDING + load_holding.BLOCK
"""First slot of the per-stage blocks."""
BLOCK = {name: j for j, (name, _) in enumerate(STAGE_BLOCKS)}
"""Index of every per-stage block: block ``j`` of an N-stage system starts at ``STAGES + j N``."""


def size(n_stages: int) -> int:
    """Length of the packed vector of an N-stage system."""
    return STAGES + len(STAGE_BLOCKS) * n_stages


def pack(sp: SystemParameters) -> NDArray[np.float64]:
    """Pack a system into the SI parameter vector of the compiled model."""
    n = sp.cylinder.n_stages
    p = np.zeros(size(n))
    for i, s in enumerate(SCALARS):
        p[i] = s.get(sp)
    p[HOLDING : HOLDING + load_holding.BLOCK] = load_holding.pack(sp.load_holding_valve)[1]
    arrays = sp.cylinder.stage_arrays()
    for j, (name, _) in enumerate(STAGE_BLOCKS):
        p[STAGES + j * n : STAGES + (j + 1) * n] = arrays[name]
    return p


def names(n_stages: int, holding: str = "counterbalance") -> tuple[str, ...]:
    """The name of every slot (``"strokes[2]"`` for a per-stage one, ``"holding.K_m"`` for the
    load-holding block of the ``holding`` kind), for messages and docs."""
    out = [s.name for s in SCALARS]
    out += [f"holding.{name}" for name in load_holding.names(holding)]
    out += [f"{name}[{k}]" for name, _ in STAGE_BLOCKS for k in range(n_stages)]
    return tuple(out)
