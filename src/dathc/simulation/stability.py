"""Stability as an answer: the compiled model linearised along the raising and the lowering.

At a beam angle of a phase (raising: the PDCV commands extension, ``u > 0``; lowering: ``u < 0``)
the operating point is **quasi-static**: the stages that move do so at constant speed and every
other state is steady. It is found from the run's own trajectory, generically over the model's
states (the layout's names, nothing else):

1. start from the run's states averaged over :data:`AVERAGE_WINDOW` about the sample where the beam
   passes that angle (on a limit cycle a single sample sits anywhere on the cycle, a valve perhaps
   shut for an instant);
2. hold the position of every stage that moves in the part outside it; ask of every other state
   that its derivative vanish (the stages' accelerations, the pressures, the valves' internal
   states, whatever the model has), and of every stage seated in the part outside it (relative
   speed below :data:`SEATED_SPEED` in the average) that it stay seated (relative speed zero, its
   position free: the stop's compression settles);
3. solve these equations by Powell's hybrid method (``scipy.optimize.root``) with the compiled
   Jacobian the solvers use (:attr:`dathc.model.compiled.CompiledSystem.jacobian`).

The Jacobian there is the linearisation; its eigenvalues ``lambda = sigma +- i omega`` give each
oscillatory mode's frequency ``f = omega / 2 pi`` [Hz] and damping ratio ``zeta = -sigma / |lambda|``.
Modes outside :data:`BAND` (0.3-50 Hz) are left out: slower ones are the slow drift of the operating
point, faster ones the oil columns of a few millilitres and the spool, well damped or numerical.
A negative ``zeta`` is a self-excited mode growing as ``exp(sigma t)``.

A point whose equations do not solve from the average is tried again from the previous point's
solution with this point's positions (continuation; the average goes first, as the start nearest the
run's own branch where the stops and the check stages allow more than one). A point that still does
not solve (the valve at a kink of its characteristic, a stage at a stop) is left out of the curve.
All values SI.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from dathc.model.compiled import CompiledSystem

BAND = (0.3, 50.0)
"""Frequencies of the modes considered [Hz]."""
AVERAGE_WINDOW = 1.0
"""Span of the trajectory averaged into the starting state of a point [s]."""
SEATED_SPEED = 1e-3
"""A stage moving slower than this in the part outside it counts as seated [m/s]."""
MOVING_SPEED = 1e-3
"""The beam counts as moving when the innermost stage is faster than this [m/s]."""
ANGLE_STEP = math.radians(3.0)
"""Spacing of the operating points along a phase [rad]: about 30 points over a quarter turn."""
PHASES = ("raising", "lowering")
_POSITION = re.compile(r"x(\d+)$")


@dataclass(frozen=True)
class Mode:
    """One oscillatory mode of a linearisation.

    Attributes
    ----------
    frequency : float
        Damped frequency ``omega / 2 pi`` [Hz].
    damping : float
        Damping ratio ``-sigma / |lambda|`` [-]; negative: the mode grows.
    growth : float
        Real part ``sigma`` of the eigenvalue [1/s]: the amplitude grows as ``exp(sigma t)``.
    eigenvalue : complex
        The eigenvalue with positive imaginary part [1/s].
    """

    frequency: float
    damping: float
    growth: float
    eigenvalue: complex


@dataclass(frozen=True)
class StabilityPoint:
    """The least-damped mode at one operating point of a phase.

    Attributes
    ----------
    phase : str
        ``"raising"`` or ``"lowering"``.
    t : float
        Time of the run's sample the point was taken at [s].
    phi : float
        Beam angle [rad].
    frequency, damping, growth : float
        The least-damped mode in :data:`BAND` (:class:`Mode`): [Hz], [-], [1/s].
    """

    phase: str
    t: float
    phi: float
    frequency: float
    damping: float
    growth: float

    def to_dict(self) -> dict[str, float | str]:
        """The summary's form: ``{"phase", "t", "phi", "frequency", "damping", "growth"}``."""
        return {
            "phase": self.phase,
            "t": self.t,
            "phi": self.phi,
            "frequency": self.frequency,
            "damping": self.damping,
            "growth": self.growth,
        }


def modes(J: NDArray[np.float64], band: tuple[float, float] = BAND) -> list[Mode]:
    """The oscillatory modes of the Jacobian ``J`` with a frequency in ``band`` [Hz], least damped first
    (none when an entry of ``J`` is not finite)."""
    if not np.all(np.isfinite(J)):
        return []
    ev = np.linalg.eigvals(J)
    out = []
    for lam in ev[ev.imag > 0.0]:
        f = float(lam.imag) / (2.0 * math.pi)
        if band[0] <= f <= band[1]:
            out.append(Mode(f, float(-lam.real / abs(lam)), float(lam.real), complex(lam)))
    return sorted(out, key=lambda m: m.damping)


def least_damped(J: NDArray[np.float64], band: tuple[float, float] = BAND) -> Mode | None:
    """The least-damped oscillatory mode of ``J`` in ``band`` (:func:`modes`), None when there is none."""
    found = modes(J, band)
    return found[0] if found else None


def stage_slots(state_names: Sequence[str]) -> tuple[list[int], list[int]]:
    """Slots of the stages' positions ``x1..xN`` and velocities ``v1..vN`` (the layout's names)."""
    n = sum(1 for name in state_names if _POSITION.match(name))
    names = list(state_names)
    return [names.index(f"x{k}") for k in range(1, n + 1)], [names.index(f"v{k}") for k in range(1, n + 1)]


def quasi_static(model: CompiledSystem, t: float, y: NDArray[np.float64]) -> NDArray[np.float64] | None:
    """The quasi-static operating point near the state ``y`` at time ``t`` [s] (module docstring).

    Returns the state, or None when the equations do not solve to :data:`_RESIDUAL`.
    """
    from scipy import optimize

    xs, vs = stage_slots(model.state_names)
    n = len(y)
    scale = np.asarray(model.scale)
    rel = np.diff(np.concatenate([[0.0], y[vs]]))
    seated = [k for k in range(len(xs)) if abs(rel[k]) < SEATED_SPEED]
    unknown = np.array([i for i in range(n) if i not in xs] + [xs[k] for k in seated], dtype=np.intp)
    steady = np.array([i for i in range(n) if i not in xs], dtype=np.intp)
    # the seated stages' constraint rows: v_k - v_(k-1) = 0
    C = np.zeros((len(seated), n))
    for row, k in enumerate(seated):
        C[row, vs[k]] = 1.0
        if k > 0:
            C[row, vs[k - 1]] = -1.0
    base = y.copy()
    s_u, s_r = scale[unknown], np.concatenate([scale[steady], np.full(len(seated), SEATED_SPEED)])

    def state(z: NDArray[np.float64]) -> NDArray[np.float64]:
        out = base.copy()
        out[unknown] = z * s_u
        return out

    def residual(z: NDArray[np.float64]) -> NDArray[np.float64]:
        x = state(z)
        f = model.rhs(t, x, model.p, model.tc, model.uc)
        return np.concatenate([f[steady], C @ x]) / s_r

    def jac(z: NDArray[np.float64]) -> NDArray[np.float64]:
        J = model.jacobian(t, state(z), model.p, model.tc, model.uc, scale)
        return np.vstack([J[steady][:, unknown], C[:, unknown]]) * s_u[None, :] / s_r[:, None]

    sol = optimize.root(residual, base[unknown] / s_u, jac=jac, method="hybr")
    if not np.all(np.isfinite(sol.x)) or float(np.max(np.abs(residual(sol.x)))) > _RESIDUAL:
        return None
    return state(sol.x)


_RESIDUAL = 1e-3
"""Largest scaled residual of a solved operating point (derivatives over the states' scales [1/s])."""


def linearise(model: CompiledSystem, t: float, y: NDArray[np.float64]) -> NDArray[np.float64]:
    """The compiled Jacobian ``d(dy/dt)/dy`` at ``(t, y)`` [n x n], the one the solvers use."""
    return np.asarray(
        model.jacobian(t, np.ascontiguousarray(y, dtype=np.float64), model.p, model.tc, model.uc, model.scale)
    )


def phase_samples(
    t: NDArray[np.float64], phi: NDArray[np.float64], u: NDArray[np.float64], v_ext: NDArray[np.float64],
    step: float = ANGLE_STEP,
) -> list[tuple[str, int]]:  # fmt: skip
    """The samples a stability curve is taken at: in each phase (raising ``u > 0`` and extending,
    lowering ``u < 0`` and retracting, faster than :data:`MOVING_SPEED`), the first sample where the
    beam comes within half a ``step`` of each multiple of ``step`` [rad]."""
    out: list[tuple[str, int]] = []
    for phase, sign in (("raising", 1.0), ("lowering", -1.0)):
        idx = np.flatnonzero((np.sign(u) == sign) & (sign * v_ext > MOVING_SPEED))
        if idx.size == 0:
            continue
        levels = np.round(phi[idx] / step)
        _, first = np.unique(levels, return_index=True)
        out += [(phase, int(i)) for i in idx[np.sort(first)]]
    return out


def stability_curve(
    model: CompiledSystem, t: NDArray[np.float64], Y: NDArray[np.float64], phi: NDArray[np.float64],
    u: NDArray[np.float64], band: tuple[float, float] = BAND, step: float = ANGLE_STEP,
) -> list[StabilityPoint]:  # fmt: skip
    """The least-damped mode against the beam angle along a run's raising and lowering.

    Parameters
    ----------
    model : CompiledSystem
        The run's compiled model.
    t, Y : ndarray
        The run's sample times [s] and states [n_t x n_states].
    phi, u : ndarray
        Beam angle [rad] and PDCV command [-] at the samples.
    band : tuple of float
        Frequencies of the modes considered [Hz] (:data:`BAND`).
    step : float
        Spacing of the points [rad] (:data:`ANGLE_STEP`).

    Returns
    -------
    list of StabilityPoint
        One per solved operating point that has a mode in ``band``, raising then lowering.
    """
    _, vs = stage_slots(model.state_names)
    v_ext = Y[:, vs[-1]]
    dt = float(t[1] - t[0]) if t.size > 1 else 1.0
    half = max(1, int(round(AVERAGE_WINDOW / dt / 2)))
    xs, _ = stage_slots(model.state_names)
    out: list[StabilityPoint] = []
    last: dict[str, NDArray[np.float64]] = {}
    for phase, i in phase_samples(t, phi, u, v_ext, step):
        lo, hi = max(0, i - half), min(t.size, i + half + 1)
        same = np.sign(u[lo:hi]) == np.sign(u[i])  # never average across a command step
        start = Y[lo:hi][same, : len(model.state_names)].mean(axis=0)
        starts = [start]
        if phase in last:  # continuation, tried second: the previous point's circuit, these positions
            seed = last[phase].copy()
            seed[xs] = start[xs]
            starts.append(seed)
        y = next((q for q in (quasi_static(model, float(t[i]), s0) for s0 in starts) if q is not None), None)
        if y is None:
            continue
        last[phase] = y
        mode = least_damped(linearise(model, float(t[i]), y), band)
        if mode is not None:
            out.append(StabilityPoint(phase, float(t[i]), float(phi[i]), mode.frequency, mode.damping, mode.growth))
    return out


def least_damping(points: Sequence[StabilityPoint], phase: str) -> StabilityPoint | None:
    """The point of ``phase`` with the smallest damping ratio, None when the phase has none."""
    found = [p for p in points if p.phase == phase]
    return min(found, key=lambda p: p.damping) if found else None
