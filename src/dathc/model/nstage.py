"""The overspeed-descent constraint of an N-stage DATHC (issue 9; generalises paper §2.2).

Pure functions of SI values. The derivation, with the equations (D1)-(D14) cited below, is in
``docs/constraint.md``; for N = 2 every result reduces to the paper's (Eqs. 1-9), see (D13).

Geometry. Stages k = 1..N, outer to inner. A cylinder is given by 2N diameters, outer to inner,
named d1..d2N: d1 the barrel bore, d2 the stage-1 outer diameter, d3 the stage-1 bore, d4 the
stage-2 outer diameter, ..., d2N the stage-N rod (for N = 2 the paper's d1-d4). Stage k slides in
the bore d(2k-1) and its tube (or, for k = N, its rod) has the outer diameter d(2k). Areas [m^2]:

* ``B_k = pi d(2k-1)^2 / 4``: the bore stage k slides in, ``B_(N+1) = 0``;
* ``A_k = B_k - B_(k+1)``: the piston-k ring under the cap pressure p1 (paper: S1 = A_1, S3 = A_2);
* ``C_k = pi (d(2k-1)^2 - d(2k)^2) / 4``: the stage-k annulus under the rod-side pressure p2
  (paper: S2 = C_1, S4 = C_2), ``C_(N+1) = 0``.

All cap chambers are connected (pressure p1), all annulus chambers are connected (p2). The load F
acts on stage N, positive compressing the cylinder. The result (D11): no floating state, hence no
overspeed descent of the paper's kind, exactly when the annuli grow strictly inward,
``C_1 < C_2 < ... < C_N``; each adjacent comparison is one term with margin ``C_(k+1) - C_k``
and a generalised structural parameter ``lambda_(k,k+1) < -1``. A term depends on the four
diameters d(2k-1)..d(2k+2) only and is the paper's lambda (Eq. 9) of that window (D13).

Functions named ``chamber_areas``, ``stage_forces``, ``pair_coupling``, ``pair_lambda`` and
``pair_margin`` use plain arithmetic only, so they also take symbolic values (the sympy proof in
``tests/unit/model/test_nstage.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from itertools import combinations
from typing import TYPE_CHECKING, Any

import numpy as np

from dathc.errors import DesignError

if TYPE_CHECKING:
    from dathc.model.constraint import CheckResult

DIAMETER_MIN = 1e-3
"""Smallest diameter accepted [m]: 1 mm (a pilot-sized rod; below it the model has no meaning)."""
DIAMETER_MAX = 5.0
"""Largest diameter accepted [m]: 5 m (beyond the largest press and dam-gate cylinders built).

The range also keeps ``d**2`` and the areas' products finite and nonzero in floating point."""
STAGES_MIN = 2
"""Fewest stages accepted: 2 (the paper's cylinder)."""
STAGES_MAX = 6
"""Most stages accepted: 6 (12 diameters; telescopic cylinders built have at most about six)."""


def diameter_names(n_stages: int) -> tuple[str, ...]:
    """The names ``("d1", ..., "d2N")`` of an N-stage cylinder's diameters, outer to inner."""
    return tuple(f"d{i}" for i in range(1, 2 * n_stages + 1))


def validate_diameters(diameters: Sequence[float]) -> None:
    """Check 2N diameters [m], outer to inner, for N = 2..6 stages: the one diameter validation.

    An even count from 4 to 12; each value a finite number in [:data:`DIAMETER_MIN`,
    :data:`DIAMETER_MAX`] = [1 mm, 5 m]; nested, strictly decreasing d1 > d2 > ... > d2N. The
    paper's two-stage check (:func:`dathc.model.constraint.validate_diameters`) is this with N = 2.

    Raises
    ------
    DesignError
        One line naming the count or the first diameter that breaks a rule, e.g.
        ``d4 = 150 mm must be smaller than d3 = 140 mm``, ``d1 = 6.78e+21 mm must lie in [1, 5000] mm``
        or ``d5 = 190 mm must be smaller than d4 = 185 mm (rod 2 is a tube: ...)``.
    """
    n = len(diameters)
    if n % 2 or not 2 * STAGES_MIN <= n <= 2 * STAGES_MAX:
        raise DesignError(
            f"diameters: expected an even number from {2 * STAGES_MIN} to {2 * STAGES_MAX} "
            f"(2N for N = {STAGES_MIN} to {STAGES_MAX} stages), got {n}"
        )
    names = diameter_names(n // 2)
    for name, value in zip(names, diameters, strict=True):
        if not isinstance(value, int | float) or isinstance(value, bool):
            raise DesignError(f"{name} must be a number, got {value!r}")
        if not math.isfinite(value):
            raise DesignError(f"{name} = {value} must be finite")
        if value <= 0.0:
            raise DesignError(f"{name} = {_mm(value)} must be greater than zero")
        if not DIAMETER_MIN <= value <= DIAMETER_MAX:
            raise DesignError(f"{name} = {_mm(value)} must lie in [{DIAMETER_MIN * 1e3:g}, {DIAMETER_MAX * 1e3:g}] mm")
    for i in range(1, n):
        if not diameters[i] < diameters[i - 1]:
            # index i (0-based) is d(i+1); an odd name d(2k+1) is the bore of stage k's tube
            tube = (
                f" (rod {i // 2} is a tube: its bore {names[i]} must be smaller than its outer diameter {names[i - 1]})"
                if i % 2 == 0
                else ""
            )
            raise DesignError(
                f"{names[i]} = {diameters[i] * 1e3:g} mm must be smaller than {names[i - 1]} = "
                f"{diameters[i - 1] * 1e3:g} mm" + tube
            )


def _mm(value: float) -> str:
    """``value`` [m] as ``"220 mm"`` for a message; in m where mm would overflow (``1e308 m``)."""
    return f"{value * 1e3:g} mm" if abs(value) < 1e300 else f"{value:g} m"


WALL_MIN = 5e-3
"""Least radial wall of a cylinder read from a system file [m]: the design screen's documented minimum
tube wall (``walls.tube_min`` = 5 mm, docs/parameters.md), applied to every radial step of the
nesting (:func:`thin_walls`)."""


def thin_walls(diameters: Sequence[float], wall_min: float = WALL_MIN) -> list[tuple[int, float]]:
    """The radial walls of a nesting thinner than ``wall_min``: ``(i, (d(i) - d(i+1))/2)`` [m], 0-based.

    Every step between adjacent diameters (outer to inner) is material: ``(d(2k-1) - d(2k))/2`` is
    the stage-k gland and piston head (between the bore stage k slides in and its tube), and
    ``(d(2k) - d(2k+1))/2`` the stage-k tube wall. A wall within 1 nm of ``wall_min`` passes (the
    three-stage rig's 250/240 mm gland is 5 mm to round-off).
    """
    d = [float(x) for x in diameters]
    return [(i, 0.5 * (d[i] - d[i + 1])) for i in range(len(d) - 1) if 0.5 * (d[i] - d[i + 1]) < wall_min - 1e-9]


def chamber_areas(diameters: Sequence[Any], pi: Any = math.pi) -> tuple[tuple[Any, ...], tuple[Any, ...]]:
    """Bores ``B_k`` and annuli ``C_k`` of an N-stage cylinder, k = 1..N (docs/constraint.md, §1).

    ``B_k = pi d(2k-1)^2/4`` [m^2], ``C_k = pi (d(2k-1)^2 - d(2k)^2)/4`` [m^2]. For N = 2:
    ``B_1 = S1 + S3``, ``B_2 = S3``, ``C_1 = S2``, ``C_2 = S4`` (paper, under Eqs. 1-2).

    No validation and plain arithmetic only: pass ``pi=sympy.pi`` and symbols for a symbolic
    result; :func:`stage_areas` is the checked entry point.

    Parameters
    ----------
    diameters : sequence
        d1..d2N [m], outer to inner.
    pi : number
        The number pi (``math.pi``, or ``sympy.pi`` for symbolic work).

    Returns
    -------
    tuple
        ``(bores, annuli)``, each of length N [m^2].
    """
    q = pi / 4
    n = len(diameters) // 2
    bores = tuple(q * diameters[2 * k] ** 2 for k in range(n))
    annuli = tuple(
        q * (diameters[2 * k] - diameters[2 * k + 1]) * (diameters[2 * k] + diameters[2 * k + 1]) for k in range(n)
    )
    return bores, annuli


@dataclass(frozen=True)
class StageAreas:
    """Working areas of an N-stage DATHC [m^2], stages outer to inner (index 0 is stage 1)."""

    bore: tuple[float, ...]
    """``B_k = pi d(2k-1)^2/4``: the bore stage k slides in [m^2]."""
    annulus: tuple[float, ...]
    """``C_k = pi (d(2k-1)^2 - d(2k)^2)/4``: the stage-k annulus under p2 [m^2]."""

    @property
    def n_stages(self) -> int:
        """N, the number of stages."""
        return len(self.bore)

    @property
    def piston(self) -> tuple[float, ...]:
        """``A_k = B_k - B_(k+1)``: the piston-k ring under p1 [m^2] (``A_N = B_N``)."""
        b = (*self.bore, 0.0)
        return tuple(b[k] - b[k + 1] for k in range(self.n_stages))


def stage_areas(diameters: Sequence[float]) -> StageAreas:
    """Validated working areas from 2N diameters [m] (docs/constraint.md, §1).

    Raises
    ------
    DesignError
        From :func:`validate_diameters`.
    """
    validate_diameters(diameters)
    bores, annuli = chamber_areas([float(d) for d in diameters])
    return StageAreas(bore=tuple(bores), annulus=tuple(annuli))


def stage_forces(bores: Sequence[Any], annuli: Sequence[Any], p1: Any, p2: Any, F: Any) -> tuple[Any, ...]:
    """Net outward force on every stage from the pressures and the load, contacts left out [N].

    The quasi-static force balance of stage k (D1, generalising paper Eqs. 1-2 under the
    assumptions (a)-(c) with f = 0) is ``h_k + T_k - T_(k+1) = 0`` with

    ``h_k = p1 A_k + p2 (C_(k+1) - C_k) - F [k = N]``,

    where ``T_k`` is the contact force of the outer neighbour (the barrel for k = 1) on stage k,
    outward positive, nonzero only while stage k rests on a stop (D2). For N = 2, ``h_2 = p1 S3 -
    p2 S4 - F`` (Eq. 1, ``T_2 = F12``) and ``h_1 = p1 S1 + p2 (S4 - S2)`` (Eq. 2, ``T_1 = -F01``).

    Parameters
    ----------
    bores, annuli : sequence
        ``B_k`` and ``C_k`` [m^2], k = 1..N.
    p1, p2 : number
        Cap-side and rod-side pressures [Pa].
    F : number
        Load on stage N [N], positive compressing the cylinder.

    Returns
    -------
    tuple
        ``h_1 .. h_N`` [N].
    """
    n = len(bores)
    b = (*bores, 0)
    c = (*annuli, 0)
    return tuple(p1 * (b[k] - b[k + 1]) + p2 * (c[k + 1] - c[k]) - (F if k == n - 1 else 0) for k in range(n))


@dataclass(frozen=True)
class FloatingState:
    """A floating equilibrium solved from the stage balances (D1), per pascal of p2."""

    free: tuple[int, ...]
    """The free interfaces (stage k slides in stage k-1 or the barrel), ascending, 1-based."""
    p1_per_p2: float
    """``p1/p2`` [-]: the cap pressure that holds the outer groups afloat (>= 0 when feasible)."""
    load_per_p2: float
    """``F/p2`` [m^2]: the load the state carries, positive compressing (D7: ``C_c lambda_ac``)."""
    contacts_per_p2: dict[int, float]
    """``T_k/p2`` [m^2] at every locked interface of the moving groups (either stop's sign)."""


def floating_equilibrium(a: StageAreas, free: Sequence[int]) -> FloatingState | None:
    """Solve the stage balances (D1) of a state with the given free interfaces (D3-D6).

    Interface k is between stage k and its outer neighbour (the barrel for k = 1). Stages outside
    the first free interface rest on their stops (held by the barrel); every stage inside it moves
    with the group that begins at the nearest free interface outside it. A locked interface may
    carry a contact force of either sign (the stage rests on its bottom or its top stop, D2). With
    ``p2 = 1 Pa`` (the balances are homogeneous in p1, p2, F; ``p2 = 0`` admits only ``p1 = 0``)
    the unknowns are p1, F and the locked contacts.

    Parameters
    ----------
    a : StageAreas
        Working areas [m^2].
    free : sequence of int
        At least two distinct interfaces in 1..N.

    Returns
    -------
    FloatingState or None
        The equilibrium, or None where the balances are inconsistent or need ``p1 < 0``.

    Raises
    ------
    ValueError
        If ``free`` has fewer than two interfaces or one outside 1..N.
    """
    n = a.n_stages
    phi = tuple(sorted(set(free)))
    if len(phi) < 2 or phi[0] < 1 or phi[-1] > n or len(phi) != len(free):
        raise ValueError(f"free: expected at least two distinct interfaces in 1..{n}, got {tuple(free)}")
    moving = range(phi[0], n + 1)  # 1-based stages that move
    locked = [k for k in moving if k not in phi]
    col = {k: 2 + j for j, k in enumerate(locked)}  # unknowns: p1, F, T_k (locked)
    h0 = stage_forces(a.bore, a.annulus, 0.0, 1.0, 0.0)
    h_p1 = a.piston
    m = np.zeros((len(moving), 2 + len(locked)))
    rhs = np.zeros(len(moving))
    for row, k in enumerate(moving):
        m[row, 0] = h_p1[k - 1]
        m[row, 1] = -1.0 if k == n else 0.0
        if k in col:
            m[row, col[k]] += 1.0
        if k + 1 in col:
            m[row, col[k + 1]] -= 1.0
        rhs[row] = -h0[k - 1]
    x, *_ = np.linalg.lstsq(m, rhs, rcond=None)
    scale = max(a.bore)
    if float(np.max(np.abs(m @ x - rhs))) > 1e-9 * scale or x[0] < 0.0:
        return None
    return FloatingState(
        free=phi,
        p1_per_p2=float(x[0]),
        load_per_p2=float(x[1]),
        contacts_per_p2={k: float(x[col[k]]) for k in locked},
    )


def pair_coupling(Ba: Any, Bc: Any, Ca: Any, Cc: Any) -> Any:
    """``K_ac = C_a B_c - C_c B_a`` [m^4] (D9), the bracket of paper Eqs. 3-7 for two groups.

    Groups float at once: the outer one begins at stage a, the inner one at stage c > a. For
    N = 2 this is ``S2 S3 - (S1 + S3) S4``. The generalised Eq. 3 reads
    ``F (B_a - B_c) = p2 K_ac + T_c B_a``.
    """
    return Ca * Bc - Cc * Ba


def pair_lambda(Ba: Any, Bc: Any, Ca: Any, Cc: Any) -> Any:
    """Generalised structural parameter ``lambda_ac = K_ac / ((B_a - B_c) C_c)`` [-] (D8).

    Equivalently ``lambda_ac + 1 = B_c (C_a - C_c) / ((B_a - B_c) C_c)``, so ``lambda_ac < -1``
    exactly when ``C_a < C_c``. A floating pair carries ``F = p2 C_c lambda_ac`` (D7). For
    N = 2, a = 1, c = 2 it is the paper's lambda (Eq. 9).
    """
    return Bc * (Ca - Cc) / ((Ba - Bc) * Cc) - 1


def pair_margin(Ca: Any, Cc: Any) -> Any:
    """``m_ac = C_c - C_a`` [m^2] (D10): positive exactly when the pair cannot float.

    For N = 2 the paper's annulus margin ``S4 - S2``.
    """
    return Cc - Ca


def group_contact(a: StageAreas, outer: int, inner: int, F: float, p2: float) -> float:
    """Contact force ``T_c`` [N] at interface ``inner`` = c while stages a..N move as one body (D9).

    The generalised paper Eq. 3 (assumptions (a)-(c), f = 0): the interface a is free, the load
    is carried, and ``T_c = (F (B_a - B_c) - p2 K_ac) / B_a``. Positive: stage c rests on its
    bottom stop in stage c-1 and is driven by it (the paper's normal sequence, ``F12 > 0``). At
    ``T_c = 0`` the two groups separate: the floating state of (D5)-(D6). For N = 2 it is
    ``F12 = m4 S1 / (S1 + S3)`` with the margin ``m4`` of inequality (4).

    Parameters
    ----------
    a : StageAreas
        Working areas [m^2].
    outer, inner : int
        Stages a < c (1-based).
    F : float
        Load [N], positive compressing the cylinder.
    p2 : float
        Rod-side pressure [Pa].
    """
    if not 1 <= outer < inner <= a.n_stages:
        raise ValueError(f"outer, inner: expected 1 <= outer < inner <= {a.n_stages}, got {outer}, {inner}")
    Ba, Bc = a.bore[outer - 1], a.bore[inner - 1]
    K = pair_coupling(Ba, Bc, a.annulus[outer - 1], a.annulus[inner - 1])
    return float((F * (Ba - Bc) - p2 * K) / Ba)


@dataclass(frozen=True)
class PairTerm:
    """One term of the N-stage constraint: an outer group from stage ``outer`` floating next to an
    inner group from stage ``inner`` (D5-D10)."""

    outer: int
    """Stage a (1-based) where the outer group begins."""
    inner: int
    """Stage c > a where the inner, load-carrying group begins."""
    margin: float
    """``C_c - C_a`` [m^2] (D10); the term holds when it is positive."""
    lam: float
    """Generalised lambda ``lambda_ac`` [-] (D8); the term holds when it is below -1."""
    coupling: float
    """``K_ac`` [m^4] (D9)."""

    @property
    def meets(self) -> bool:
        """True when no floating state of this pair exists (``C_a < C_c``, D11)."""
        return self.margin > 0.0

    @property
    def fails_under(self) -> str | None:
        """The load sign a floating state of this pair carries (D12), None when the term holds.

        ``"compression"`` where ``lambda_ac > 0``, ``"tension"`` where ``-1 <= lambda_ac < 0``,
        ``"no load"`` at ``lambda_ac = 0`` (a neutral floating state, counted as a violation).
        """
        if self.meets:
            return None
        if self.coupling > 0.0:
            return "compression"
        return "tension" if self.coupling < 0.0 else "no load"

    @property
    def label(self) -> str:
        """``"1-2"`` for the term of the groups beginning at stages 1 and 2."""
        return f"{self.outer}-{self.inner}"

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary, SI units (margin m^2, coupling m^4)."""
        return {
            "outer": self.outer,
            "inner": self.inner,
            "margin": self.margin,
            "lambda": self.lam,
            "coupling": self.coupling,
            "meets": self.meets,
            "fails_under": self.fails_under,
        }


def pair_term(a: StageAreas, outer: int, inner: int) -> PairTerm:
    """The term of the groups beginning at stages ``outer`` < ``inner`` (1-based; D7-D10).

    Raises
    ------
    ValueError
        If not ``1 <= outer < inner <= N``.
    """
    if not 1 <= outer < inner <= a.n_stages:
        raise ValueError(f"outer, inner: expected 1 <= outer < inner <= {a.n_stages}, got {outer}, {inner}")
    Ba, Bc = a.bore[outer - 1], a.bore[inner - 1]
    Ca, Cc = a.annulus[outer - 1], a.annulus[inner - 1]
    return PairTerm(
        outer=outer,
        inner=inner,
        margin=float(pair_margin(Ca, Cc)),
        lam=float(pair_lambda(Ba, Bc, Ca, Cc)),
        coupling=float(pair_coupling(Ba, Bc, Ca, Cc)),
    )


def series_warnings(diameters: Sequence[float]) -> list[str]:
    """Warnings for diameters [m] outside their GB/T 2348-2018 series.

    Odd-numbered diameters (d1, d3, ...) are bores, even-numbered ones (d2, d4, ...) rod or tube
    outer diameters; for N = 2 the same warnings as :func:`dathc.model.standards.series_warnings`.
    """
    from dathc.model.standards import _in_series, bores, rods, source

    out = []
    for i, value in enumerate(diameters):
        kind, series = ("bore", bores()) if i % 2 == 0 else ("rod", rods())
        if not _in_series(value, series):
            out.append(f"d{i + 1} = {value * 1e3:g} mm is not a standard {kind} diameter of {source()}")
    return out


def _stages(first: int, last: int, verb: str) -> str:
    """``"stage 3 carries"`` or ``"stages 2-3 carry"``."""
    return f"stage {first} {verb}s" if first == last else f"stages {first}-{last} {verb}"


@dataclass(frozen=True)
class NStageResult:
    """Outcome of :func:`check_stages` for one N-stage design."""

    diameters: tuple[float, ...]
    """d1..d2N [m]."""
    areas: StageAreas
    terms: tuple[PairTerm, ...]
    """The N-1 adjacent terms (k, k+1); they decide the verdict (D11)."""
    pairs: tuple[PairTerm, ...]
    """Every pair a < c (N(N-1)/2 terms); ``m_ac`` is a sum of adjacent margins."""
    warnings: tuple[str, ...]

    @property
    def n_stages(self) -> int:
        """N."""
        return self.areas.n_stages

    @property
    def meets_constraint(self) -> bool:
        """True when no floating state exists: ``C_1 < C_2 < ... < C_N`` (D11)."""
        return all(p.meets for p in self.pairs)

    @property
    def carries_compression(self) -> bool:
        """True when some floating state carries a compressive load, F > 0 (D12)."""
        return any(p.fails_under == "compression" for p in self.pairs)

    @property
    def carries_tension(self) -> bool:
        """True when some floating state carries a tensile load, F < 0 (D12)."""
        return any(p.fails_under == "tension" for p in self.pairs)

    @property
    def paper(self) -> CheckResult:
        """The paper's view of a two-stage result: S1-S4, lambda (Eq. 9), the annulus margin S4 - S2.

        The same terms, in the paper's names (:func:`dathc.model.constraint.paper_view`).

        Raises
        ------
        ValueError
            For N != 2 (the paper's lambda and S1-S4 exist only for two stages).
        """
        from dathc.model.constraint import paper_view

        return paper_view(self)

    @property
    def reason(self) -> str:
        """The plain-language reason for the verdict, one line."""
        n = self.n_stages
        c = [x * 1e4 for x in self.areas.annulus]
        if self.meets_constraint:
            chain = " < ".join(f"C{k + 1} = {c[k]:.1f}" for k in range(n))
            worst = min(self.terms, key=lambda t: t.margin)
            return (
                f"meets every term: the annuli grow inward, {chain} cm^2 (smallest margin "
                f"C{worst.inner} - C{worst.outer} = {worst.margin * 1e4:+.1f} cm^2), so rod-side pressure cannot "
                "hold an outer stage off its stop while an inner group moves: no stage can float against the "
                "command, no overspeed descent"
            )
        parts = []
        for t in self.terms:
            if t.meets:
                continue
            k, j = t.outer, t.inner
            sign = {"compression": "under compression", "tension": "under tension"}.get(str(t.fails_under))
            how = (
                f"{sign} rod-side pressure can move stage {k} against the command while {_stages(j, n, 'carry')} "
                "the load (overspeed descent)"
                if sign
                else f"stage {k} can float at zero load while {_stages(j, n, 'move')} (a neutral state)"
            )
            parts.append(
                f"term {t.label}: the stage-{k} annulus C{k} = {c[k - 1]:.1f} cm^2 is not smaller than the "
                f"stage-{j} annulus C{j} = {c[j - 1]:.1f} cm^2 (margin C{j} - C{k} = {t.margin * 1e4:+.1f} cm^2, "
                f"lambda_{k}{j} = {t.lam:.2f}); {how}. Enlarge C{j} (a thinner stage-{j} "
                f"{'rod' if j == n else 'tube'}: smaller d{2 * j}, or larger d{2 * j - 1}) or shrink C{k} "
                f"(a thicker stage-{k} tube: larger d{2 * k})"
            )
        return "violates " + "; ".join(parts)

    def to_dict(self) -> dict[str, object]:
        """JSON-ready dictionary, SI units (diameters m, areas m^2, coupling m^4)."""
        a = self.areas
        out: dict[str, object] = {"stages": self.n_stages}
        out.update(zip(diameter_names(self.n_stages), self.diameters, strict=True))
        out["areas"] = [
            {"stage": k + 1, "bore": a.bore[k], "piston": a.piston[k], "annulus": a.annulus[k]}
            for k in range(self.n_stages)
        ]
        out["terms"] = [t.to_dict() for t in self.terms]
        out["pairs"] = [p.to_dict() for p in self.pairs]
        out["min_margin"] = min(t.margin for t in self.terms)
        out["meets_constraint"] = self.meets_constraint
        out["carries_compression"] = self.carries_compression
        out["carries_tension"] = self.carries_tension
        out["reason"] = self.reason
        out["warnings"] = list(self.warnings)
        out["units"] = {"diameters": "m", "bore, piston, annulus, margin": "m^2", "coupling": "m^4", "lambda": "1"}
        return out


def check_stages(diameters: Sequence[float]) -> NStageResult:
    """Check an N-stage design (N = 2..6) against the constraint ``C_1 < ... < C_N`` (D11).

    Parameters
    ----------
    diameters : sequence of float
        d1..d2N [m], outer to inner.

    Raises
    ------
    DesignError
        From :func:`validate_diameters`.
    """
    a = stage_areas(diameters)
    n = a.n_stages
    pairs = tuple(pair_term(a, i, j) for i, j in combinations(range(1, n + 1), 2))
    terms = tuple(p for p in pairs if p.inner == p.outer + 1)
    d = tuple(float(x) for x in diameters)
    return NStageResult(diameters=d, areas=a, terms=terms, pairs=pairs, warnings=tuple(series_warnings(d)))
