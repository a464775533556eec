"""The envelope criterion: can a group of stages float on this rig, at any angle of its cycle?

The paper's inequality (4) asks that, while stage 1 moves, stage 2 stays seated on its retracted
stop in stage 1: the contact force ``F12`` stays positive (Eq. 3). The paper then drops what it
cannot know at design time ((a)-(c): weights, inertia, friction, the pressure ``p2``) and arrives
at ``lambda < -1``, a condition on the diameters alone. The envelope keeps them. For every group
that can move as one body (stage ``j`` with the stages inside it seated, N stages) and every
contact inside it, in both phases of the cycle and at every angle the group can be at, it
evaluates the contact force with

- the load ``F(phi)`` of the rig's beam (Eq. 31) with the angular acceleration a constant stroke
  speed implies, compression and tension as they come;
- the weight of each stage along the cylinder's current inclination;
- the Coulomb and viscous friction of the moving group against the stage outside it, in the
  direction of the motion (the seated contacts do not slide, so they carry no friction);
- the pressures of the circuit's steady operating point (:mod:`dathc.model.quasistatic`): the
  pump and relief valve, the PDCV at the commanded opening, the load-holding valves' settings and
  pilot ratios.

The criterion says **cannot float** when every contact force of the retraction stays positive:
no stage can then leave its seat while the load descends, which is what an overspeed descent
needs. The extension's margins are reported too (a negative one means the stages extend out of
sequence, not a descent). Derivation: ``docs/constraint.md`` §11. All values SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dathc.model.components import beam as bm
from dathc.model.components import load_holding
from dathc.model.quasistatic import EDGE, POINT, SUPPLY, operating_points, supply_pressure
from dathc.model.system import STANDARD_GRAVITY, SystemParameters

PHASES = ("extend", "retract")
_V, _P1, _P2 = (POINT.index(name) for name in ("v", "p1", "p2"))
N_ANGLES = 61
"""Angles evaluated over each group's range (every 1.5 degrees over a quarter turn)."""


@dataclass(frozen=True)
class Margin:
    """The contact force of one seated stage at one angle.

    Attributes
    ----------
    phase : str
        ``"extend"`` or ``"retract"``.
    group : int
        The outermost moving stage (1-based): it slides in the stage outside it.
    seated : int
        The seated stage (1-based, > ``group``): it sits on a stop in stage ``seated - 1``.
    phi : float
        Beam angle [rad].
    margin : float
        Contact force on the seated stage [N]; positive holds it seated.
    load : float
        The cylinder load F at this angle [N], compression positive.
    p1, p2 : float
        Cap-side and rod-side pressures of the operating point [Pa].
    speed : float
        The group's steady speed [m/s] (0 when the valve holds it).
    seat : str
        ``"retracted"`` (its bottom stop, the intended sequence) or ``"extended"`` (its outer stop: the
        outer stage started first, :func:`seat_senses`); the margin is the force holding it there.
    """

    phase: str
    group: int
    seated: int
    phi: float
    margin: float
    load: float
    p1: float
    p2: float
    speed: float
    seat: str = "retracted"


@dataclass(frozen=True)
class Envelope:
    """The envelope of a rig: the smallest contact margin of each phase and the margin curves.

    Attributes
    ----------
    worst : dict of str to Margin or None
        Per phase, the smallest margin over every group, seated stage and angle (None when the
        rig has no seated contact, N < 2, or no angle to evaluate).
    curves : dict of str to tuple of ndarray
        Per phase ``(phi [rad], smallest margin at that angle [N])``.
    """

    worst: dict[str, Margin | None]
    curves: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]]

    @property
    def margin(self) -> float:
        """The retraction's smallest contact force [N] (NaN when there is none): the criterion's margin."""
        w = self.worst.get("retract")
        return math.nan if w is None else w.margin

    @property
    def cannot_float(self) -> bool:
        """Every seated stage stays seated through the retraction at every angle."""
        return bool(self.margin > 0.0)


def circuit_arrays(sp: SystemParameters) -> tuple[NDArray[np.float64], NDArray[np.float64], int, NDArray[np.float64]]:
    """The circuit numbers of :func:`dathc.model.quasistatic.operating_point`: ``sup, edge, kind, blk``."""
    where = {"q_g": sp.pump.geometric_flow, "c_p": sp.pump.c_p, "p_tank": sp.fluid.p_tank}
    where.update({name: getattr(sp.supply, name) for name in SUPPLY if name not in where})
    sup = np.array([where[name] for name in SUPPLY], dtype=np.float64)
    edge = np.array([getattr(sp.pdcv, name) for name in EDGE], dtype=np.float64)
    kind, blk = load_holding.pack(sp.load_holding_valve)
    return sup, edge, kind, np.array(blk)


def phase_commands(sp: SystemParameters) -> dict[str, float]:
    """The PDCV command of each phase [-]: the largest positive and the most negative of the profile."""
    values = sp.command.values
    return {"extend": max(values), "retract": min(values)}


def group_angles(sp: SystemParameters, group: int, n: int = N_ANGLES) -> NDArray[np.float64]:
    """Beam angles [rad] at which group ``group`` (0-based) can move: the stages outside it at their
    outer stops, so the cylinder is at least ``closed + their strokes`` long, and the beam between its
    support and its upright stop."""
    g = bm.geometry(sp.beam)
    strokes = sp.cylinder.stage_arrays()["strokes"]
    L0 = float(bm.cylinder_length(0.0, g.l1, g.l2, g.alpha))
    lo = float(bm.angle_from_length(L0 + float(np.sum(strokes[:group])), g.l1, g.l2, g.alpha))
    hi = min(float(bm.angle_from_length(L0 + float(np.sum(strokes)), g.l1, g.l2, g.alpha)), sp.beam.phi_max)
    lo = max(lo, 0.0)
    if not hi > lo:
        return np.empty(0)
    return np.linspace(lo, hi, n)


def _inclination(sp: SystemParameters, phi: NDArray[np.float64]) -> NDArray[np.float64]:
    """Sine of the cylinder axis' elevation at each angle [-] (as the compiled model)."""
    g = bm.geometry(sp.beam)
    L = bm.cylinder_length(phi, g.l1, g.l2, g.alpha)
    beta2 = math.atan2(sp.beam.y_o2, sp.beam.x_o2)
    pairs = zip(phi, L, strict=True)
    return np.array([bm.cylinder_inclination(float(a), g.l2, beta2, sp.beam.y_o1, float(b)) for a, b in pairs])


def beam_load(sp: SystemParameters, phi: NDArray[np.float64], speed: NDArray[np.float64]) -> NDArray[np.float64]:
    """Cylinder load F [N] at constant stroke speed ``speed`` [m/s] (Eq. 31 with the angular
    acceleration ``phi'' = -L_phiphi v^2 / L_phi^3`` that a constant stroke speed implies)."""
    g = bm.geometry(sp.beam)
    L = bm.cylinder_length(phi, g.l1, g.l2, g.alpha)
    L_phi = bm.moment_arm(phi, g.l1, g.l2, g.alpha)
    L_phiphi = (g.l1 * g.l2 * np.cos(phi + g.alpha) - L_phi**2) / L
    phi_dd = -L_phiphi * speed**2 / L_phi**3
    return bm.load_force(phi, phi_dd, sp.beam)


def group_load(force: float, weight: float, friction: float, extend: bool) -> float:
    """The axial force ``p1 B - p2 C`` [N] the pressures balance on a moving group: the load ``force``,
    the group's ``weight`` along the axis (inward positive) and its ``friction`` against the stage
    outside it, which acts against the motion."""
    return force + weight + (friction if extend else -friction)


def contact_margin(force: float, weight_inside: float, p1: float, p2: float, bore: float, annulus: float) -> float:
    """Contact force [N] holding the stages inside a seated stop on it (generalised Eq. 3):
    ``F + W_inside + p2 C_(k+1) - p1 B_(k+1)``, with ``B_(k+1)`` the bore the seated stage slides
    in [m^2] and ``C_(k+1)`` its annulus [m^2]. Positive: the seat holds."""
    return force + weight_inside + p2 * annulus - p1 * bore


def start_thresholds(sp: SystemParameters) -> NDArray[np.float64]:
    """The cap pressure [Pa] below which each stage starts to retract at the top of the cycle.

    When the retraction begins, the rod side rises to the supply's highest pressure (the relief
    valve's at no flow) while the cap side is drained through its load-holding valve; as ``p1``
    falls, the first stage whose inward force beats its friction moves first. With the stages inside
    it held, stage k < N starts below ``(p2 (C_k - C_(k+1)) + W_k - f_k) / A_k``; the innermost,
    carrying the beam as it leaves the upright stop, below ``(p2 C_N + F(phi_top) + W_N - f_N) / A_N``
    (``A_N = B_N``). ``F`` and the weights at the top angle; docs/constraint.md section 11.
    """
    areas = sp.cylinder.stage_areas
    bore, piston, ann = (np.asarray(a, dtype=float) for a in (areas.bore, areas.piston, areas.annulus))
    arrays = sp.cylinder.stage_arrays()
    sup = circuit_arrays(sp)[0]
    p2 = supply_pressure(0.0, sup)
    phi = group_angles(sp, 0, 2)
    top = np.array([phi[-1] if phi.size else sp.beam.phi_max])
    w = STANDARD_GRAVITY * _inclination(sp, top)[0] * np.asarray(arrays["masses"], dtype=float)
    f = np.asarray(arrays["coulomb_friction"], dtype=float)
    n = sp.cylinder.n_stages
    inner = np.append(ann[1:], 0.0)
    thr = (p2 * (ann - inner) + w - f) / piston
    thr[n - 1] += float(beam_load(sp, top, np.zeros(1))[0]) / piston[n - 1]
    return np.asarray(thr, dtype=float)


def seat_senses(sp: SystemParameters) -> NDArray[np.float64]:
    """Per contact k (stage k+1 in stage k, 0-based), +1 where the retraction carries stage k+1 on its
    retracted seat, -1 where stage k starts before every stage inside it (:func:`start_thresholds`),
    so the stages inside ride on their extended seats and the contact force must stay negative."""
    thr = start_thresholds(sp)
    n = thr.size
    return np.array([-1.0 if thr[k] > thr[k + 1 :].max() else 1.0 for k in range(n - 1)])


def envelope(sp: SystemParameters, n_angles: int = N_ANGLES) -> Envelope:
    """The envelope criterion of a rig (module docstring)."""
    areas = sp.cylinder.stage_areas
    bore, ann = np.asarray(areas.bore, dtype=float), np.asarray(areas.annulus, dtype=float)
    arrays = sp.cylinder.stage_arrays()
    mass, f_c, k_f = arrays["masses"], arrays["coulomb_friction"], arrays["viscous_friction"]
    n = sp.cylinder.n_stages
    circuit = circuit_arrays(sp)
    commands = phase_commands(sp)
    senses = seat_senses(sp)
    worst: dict[str, Margin | None] = {}
    curves: dict[str, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
    for phase in PHASES:
        extend = phase == "extend"
        u = commands[phase]
        found: list[Margin] = []
        if (u > 0.0) == extend and u != 0.0:
            for j in range(n - 1):
                sense = np.ones(n - 1) if extend else senses
                found += _group_margins(sp, j, u, extend, bore, ann, mass, f_c, k_f, circuit, n_angles, sense)
        worst[phase] = min(found, key=lambda m: m.margin) if found else None
        curves[phase] = _curve(found)
    return Envelope(worst=worst, curves=curves)


def _group_margins(
    sp: SystemParameters, j: int, u: float, extend: bool,
    bore: NDArray[np.float64], ann: NDArray[np.float64], mass: NDArray[np.float64],
    f_c: NDArray[np.float64], k_f: NDArray[np.float64],
    circuit: tuple[NDArray[np.float64], NDArray[np.float64], int, NDArray[np.float64]], n_angles: int,
    sense: NDArray[np.float64],
) -> list[Margin]:  # fmt: skip
    """The margins of every stage seated inside moving group ``j`` (0-based) at each of its angles,
    each contact's force times its seat's ``sense`` (:func:`seat_senses`)."""
    phi = group_angles(sp, j, n_angles)
    if phi.size == 0:
        return []
    sup, edge, kind, blk = circuit
    gsin = STANDARD_GRAVITY * _inclination(sp, phi)
    speed = np.zeros(phi.size)
    B, C = float(bore[j]), float(ann[j])
    for _ in range(2):  # the speed enters the load (beam inertia) and the friction (viscous part)
        force = beam_load(sp, phi, speed)
        friction = f_c[j] + k_f[j] * speed
        load = group_load(force, mass[j:].sum() * gsin, friction, extend)  # type: ignore[arg-type]
        ops = operating_points(np.ascontiguousarray(load, dtype=np.float64), B, C, u, extend, sup, edge, kind, blk)
        speed = ops[:, _V].copy()
    out = []
    phase = "extend" if extend else "retract"
    p1, p2 = ops[:, _P1], ops[:, _P2]
    for k in range(j + 1, len(bore)):
        m = sense[k - 1] * contact_margin(force, mass[k:].sum() * gsin, p1, p2, bore[k], ann[k])  # type: ignore[arg-type]
        seat = "retracted" if sense[k - 1] > 0 else "extended"
        rows = zip(phi.tolist(), m.tolist(), force.tolist(), p1.tolist(), p2.tolist(), speed.tolist(), strict=True)
        out += [Margin(phase, j + 1, k + 1, a, mk, f, q1, q2, v, seat) for a, mk, f, q1, q2, v in rows]
    return out


def _curve(found: list[Margin]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The smallest margin at each evaluated angle, in angle order."""
    best: dict[float, float] = {}
    for m in found:
        best[m.phi] = min(best.get(m.phi, math.inf), m.margin)
    phis = np.array(sorted(best))
    return phis, np.array([best[a] for a in phis])
