"""The load and the geometry each stage of an N-stage cylinder sees while the beam erects, SI units.

Stage 1 moves first, then stage 2, ..., stage N last (the largest bore at the cap pressure moves
first, (D4) in ``docs/constraint.md``; paper §2.1 for N = 2). Stage k makes the part ``u_k`` of its
stroke ``s_k`` that the beam needs, and so covers the beam angles ``phi_(k-1) .. phi_k`` with
``L(phi_k) = L(0) + u_1 + ... + u_k`` (:func:`stage_loads`). For N = 2 the ranges, extremes and
sampling are those of :func:`dathc.design.checks.load_case`. ``docs/design.md`` gives the model.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from dathc.design.checks import load_extreme
from dathc.model.components.beam import BeamParameters, angle_from_length, cylinder_length, geometry

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class StageLoads:
    """Quasi-static load over the erecting motion, stage by stage (index 0 is stage 1).

    Attributes
    ----------
    L0, L_top : float
        Cylinder length with the beam horizontal (the closed length between the hinges) and upright [m].
    stroke : float
        ``L_top - L0`` [m], the stroke the cylinder must make.
    strokes : tuple of float
        ``s_k``, the stroke of each stage in the part outside it [m] (the requirements').
    used : tuple of float
        ``u_k`` [m]: ``min(s_k, what is left)`` for k < N, the rest for stage N, so ``sum u_k = stroke``
        (``u_N > s_N`` when the strokes are too short: the stroke check fails).
    angles : tuple of float
        ``phi_0 = 0 <= phi_1 <= ... <= phi_N = phi_max`` [rad]: stage k moves from ``phi_(k-1)`` to ``phi_k``.
    push, phi_push : tuple of float
        Largest compressive load F [N] while stage k moves (0 if it never pushes or does not move),
        and where [rad].
    pull, phi_pull : tuple of float
        Largest pulling load ``-min F`` [N] while stage k moves (0 if none), and where [rad].
    """

    L0: float
    L_top: float
    stroke: float
    strokes: tuple[float, ...]
    used: tuple[float, ...]
    angles: tuple[float, ...]
    push: tuple[float, ...]
    phi_push: tuple[float, ...]
    pull: tuple[float, ...]
    phi_pull: tuple[float, ...]

    @property
    def n_stages(self) -> int:
        """N."""
        return len(self.strokes)

    @property
    def push_max(self) -> float:
        """Largest compressive load over the whole motion [N]."""
        return max(self.push)

    @property
    def pull_max(self) -> float:
        """Largest pulling load over the whole motion [N]."""
        return max(self.pull)

    def moves(self, k: int) -> bool:
        """Whether stage ``k`` (1-based) moves while the beam erects (``u_k > 0``)."""
        return self.used[k - 1] > 0.0

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary, SI units (lengths m, angles rad, forces N)."""
        return {
            "L0": self.L0,
            "L_top": self.L_top,
            "stroke": self.stroke,
            "strokes": list(self.strokes),
            "used": list(self.used),
            "angles": list(self.angles),
            "push": list(self.push),
            "phi_push": list(self.phi_push),
            "pull": list(self.pull),
            "phi_pull": list(self.phi_pull),
        }


def used_strokes(strokes: Sequence[float], stroke: float) -> tuple[float, ...]:
    """``u_k`` [m]: the strokes used, stage 1 first, until ``stroke`` [m] is made (the rest on stage N)."""
    left = stroke
    out = []
    for s in strokes[:-1]:
        u = min(s, max(left, 0.0))
        out.append(u)
        left -= u
    out.append(max(left, 0.0))
    return tuple(out)


def stage_loads(beam: BeamParameters, strokes: Sequence[float], samples: int = 4001) -> StageLoads:
    """The angle range of every stage and the largest push and pull in it (Eq. 31 with phi'' = 0).

    Parameters
    ----------
    beam : BeamParameters
        The erecting beam; ``L(phi)`` from :func:`dathc.model.components.beam.cylinder_length`.
    strokes : sequence of float
        ``s_1 .. s_N`` [m], outer to inner.
    samples : int
        Angles sampled in each stage's range, endpoints included (as :func:`~dathc.design.checks.load_case`).
    """
    g = geometry(beam)
    L0 = float(cylinder_length(0.0, g.l1, g.l2, g.alpha))
    L_top = float(cylinder_length(beam.phi_max, g.l1, g.l2, g.alpha))
    stroke = L_top - L0
    used = used_strokes(strokes, stroke)
    angles = [0.0]
    made = 0.0
    for k, u in enumerate(used):
        made += u
        last = not any(used[k + 1 :])  # no stage inside this one moves: it ends at the upright stop
        angles.append(beam.phi_max if last else float(angle_from_length(L0 + made, g.l1, g.l2, g.alpha)))
    push, phi_push, pull, phi_pull = [], [], [], []
    for lo, hi in zip(angles[:-1], angles[1:], strict=True):
        f, a = load_extreme(beam, lo, hi, 1.0, samples)
        push.append(f)
        phi_push.append(a)
        f, a = load_extreme(beam, lo, hi, -1.0, samples)
        pull.append(f)
        phi_pull.append(a)
    return StageLoads(
        L0=L0,
        L_top=L_top,
        stroke=stroke,
        strokes=tuple(float(s) for s in strokes),
        used=used,
        angles=tuple(angles),
        push=tuple(push),
        phi_push=tuple(phi_push),
        pull=tuple(pull),
        phi_pull=tuple(phi_pull),
    )


def column_segments(strokes: Sequence[float], L0: float, rod_extra: float) -> tuple[float, ...]:
    """Segment lengths [m] of the fully extended N-stage column, outer (barrel end) to inner (rod end).

    Extended length ``L_ext = L0 + sum s_k``. Stage k >= 2 shows its stroke ``s_k`` outside stage k-1,
    the innermost rod also ``rod_extra``; segment 1 is the rest, ``L_ext - sum_(k>=2) s_k - rod_extra``,
    barrel and stage-1 tube together, taken at the tube's stiffness (the barrel is stiffer:
    conservative). For N = 2 the column of :mod:`dathc.design.screening`: ``b = x12max + rod_extra``.
    """
    n = len(strokes)
    L_ext = L0 + float(sum(strokes))
    inner = [float(s) for s in strokes[1:]]
    inner[-1] = min(inner[-1] + rod_extra, L_ext - sum(inner[:-1]))
    return (max(L_ext - sum(inner), 0.0), *inner) if n > 1 else (L_ext,)


def stage_masses(diameters: Sequence[ArrayLike], length: float, density: float) -> tuple[FloatArray, ...]:
    """Steel mass of each stage [kg]: its tube (stage N: its solid rod) as long as ``length`` [m].

    ``m_k = rho L pi/4 (d(2k)^2 - d(2k+1)^2)`` for k < N, ``m_N = rho L pi/4 d(2N)^2``, with the
    closed length ``L = L(0)`` as for the ranking mass (:func:`dathc.design.checks.steel_mass`);
    pistons, glands and heads are left out.
    """
    d = [np.asarray(x, dtype=float) for x in diameters]
    n = len(d) // 2
    q = density * length * np.pi / 4.0
    out = [np.asarray(q * (d[2 * k - 1] ** 2 - d[2 * k] ** 2), dtype=float) for k in range(1, n)]
    out.append(np.asarray(q * d[2 * n - 1] ** 2, dtype=float))
    return tuple(out)
