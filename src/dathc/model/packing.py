"""The packed parameter vector of the compiled model, declared once.

Every number the right-hand side reads is declared here with its name, unit and how it is taken
from a :class:`~dathc.model.system.SystemParameters`; the slots ``K_*`` and the per-stage block
offsets are generated from the declarations. The vector is the scalars of :data:`SCALARS`, then
the load-holding valve's block (:data:`~dathc.model.components.load_holding.BLOCK` numbers), then
one block of N numbers per entry of :data:`STAGE_BLOCKS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
from numpy.typing import NDArray

from dathc.model.components import load_holding
from dathc.model.components.beam import cylinder_length, geometry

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


SCALARS: tuple[Scalar, ...] = (
    Scalar("n_stages", "-", lambda sp: float(sp.cylinder.n_stages)),
    Scalar("beta", "Pa", lambda sp: sp.fluid.beta),
    Scalar("p_tank", "Pa", lambda sp: sp.fluid.p_tank),
    Scalar("p_low", "Pa", lambda sp: sp.fluid.p_low),
    Scalar("dp_low", "Pa", lambda sp: sp.fluid.dp_low),
    Scalar("eps", "-", lambda sp: sp.fluid.eps),
    Scalar("q_g", "m^3/s", lambda sp: sp.pump.geometric_flow),
    Scalar("c_p", "m^3/(s Pa)", lambda sp: sp.pump.c_p),
    Scalar("V_p", "m^3", lambda sp: sp.pump.V_p),
    Scalar("p_k4", "Pa", lambda sp: sp.supply.p_k4),
    Scalar("k_c4", "m^3/(s Pa)", lambda sp: sp.supply.k_c4),
    Scalar("p_k3", "Pa", lambda sp: sp.supply.p_k3),
    Scalar("k_r3", "m^3/(s Pa)", lambda sp: sp.supply.k_r3),
    Scalar("V_r", "m^3", lambda sp: sp.supply.V_r),
    Scalar("K_v", "m^3/(s Pa^0.5)", lambda sp: sp.pdcv.K_v),
    Scalar("tau_v", "s", lambda sp: sp.pdcv.tau),
    Scalar("p_tr_v", "Pa", lambda sp: sp.pdcv.p_tr),
    Scalar("V_line", "m^3", lambda sp: sp.load_holding_valve.V_line),
    Scalar("holding_kind", "-", lambda sp: float(load_holding.pack(sp.load_holding_valve)[0])),
    Scalar("V10", "m^3", lambda sp: sp.cylinder.V10),
    Scalar("V20", "m^3", lambda sp: sp.cylinder.V20),
    Scalar("v_s", "m/s", lambda sp: sp.cylinder.v_s),
    Scalar("delta_c", "m", lambda sp: sp.cylinder.delta_c),
    Scalar("l1", "m", lambda sp: geometry(sp.beam).l1),
    Scalar("l2", "m", lambda sp: geometry(sp.beam).l2),
    Scalar("alpha", "rad", lambda sp: geometry(sp.beam).alpha),
    Scalar("l_g", "m", lambda sp: geometry(sp.beam).l_g),
    Scalar("theta", "rad", lambda sp: geometry(sp.beam).theta),
    Scalar("G", "N", lambda sp: sp.beam.G),
    Scalar("J", "kg m^2", lambda sp: sp.beam.inertia),
    Scalar("L0", "m", _l0),
    Scalar("phi_max", "rad", lambda sp: sp.beam.phi_max),
    Scalar("K_stop", "N m/rad", lambda sp: sp.beam.K_stop),
    Scalar("c_stop", "N m s/rad", lambda sp: sp.beam.c_stop),
    Scalar("delta_c_beam", "rad", lambda sp: sp.beam.delta_c),
    Scalar("beta2", "rad", lambda sp: math.atan2(sp.beam.y_o2, sp.beam.x_o2)),
    Scalar("y_o1", "m", lambda sp: sp.beam.y_o1),
)
"""The scalars, in slot order."""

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


def names(n_stages: int) -> tuple[str, ...]:
    """The name of every slot (``"strokes[2]"`` for a per-stage one), for messages and docs."""
    out = [s.name for s in SCALARS]
    out += [f"holding[{i}]" for i in range(load_holding.BLOCK)]
    out += [f"{name}[{k}]" for name, _ in STAGE_BLOCKS for k in range(n_stages)]
    return tuple(out)
