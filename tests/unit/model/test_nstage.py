"""The N-stage overspeed constraint (dathc.model.nstage, docs/constraint.md): the N = 2 reduction to the paper's
lambda < -1 (symbolic and over random designs), the closed form against the stage balances solved state by
state, and properties for N = 3..6 (merging, designs built to meet every term, breaking one term)."""

from __future__ import annotations

import math
from itertools import combinations

import pytest
import sympy
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from dathc import DesignError
from dathc.model import constraint as two
from dathc.model import nstage as ns

Design = tuple[float, ...]


# ---------------------------------------------------------------------------------------------- designs


@st.composite
def designs(draw: st.DrawFn, n_min: int = 2, n_max: int = 6) -> Design:
    """Random valid designs d1 > ... > d2N [m], drawn from the rod outward (at most 4.1 m)."""
    n = draw(st.integers(n_min, n_max))
    d = [draw(st.floats(0.005, 0.1))]
    for _ in range(2 * n - 1):
        d.append(d[-1] * draw(st.floats(1.01, 1.4)))
    return tuple(reversed(d))


@st.composite
def meeting_designs(draw: st.DrawFn, n_min: int = 3, n_max: int = 6) -> Design:
    """Designs built term by term to meet every one: each annulus a fraction t < 1 of the next inner one."""
    n = draw(st.integers(n_min, n_max))
    rod = draw(st.floats(0.005, 0.08))
    inner = [rod, rod * draw(st.floats(1.05, 1.4))]  # stage N: rod d2N, bore d(2N-1), innermost first
    c_next = math.pi / 4 * (inner[1] ** 2 - inner[0] ** 2)
    for _ in range(n - 1):
        od = inner[-1] * draw(st.floats(1.02, 1.3))
        t = draw(st.floats(0.05, 0.95))
        bore = math.sqrt(od**2 + t * 4.0 * c_next / math.pi)
        inner += [od, bore]
        c_next = t * c_next
    return tuple(reversed(inner))


def _eq9(d1: float, d2: float, d3: float, d4: float) -> float:
    """The paper's lambda written out in the diameters (Eq. 9): a reference independent of the engine,
    of which ``constraint.structural_parameter`` is now the N = 2 view."""
    return (d1**2 * d4**2 - d2**2 * d3**2) / ((d1**2 - d3**2) * (d3**2 - d4**2))


def _paper_areas(d1: float, d2: float, d3: float, d4: float) -> two.Areas:
    """S1-S4 written out in the diameters (paper §2.2, under Eqs. 1 and 2)."""
    q = math.pi / 4
    return two.Areas(S1=q * (d1**2 - d3**2), S2=q * (d1**2 - d2**2), S3=q * d3**2, S4=q * (d3**2 - d4**2))


def _clear(r: ns.NStageResult) -> bool:
    """No pair within rounding of a boundary (margin 0 or lambda 0), where float signs cannot be trusted."""
    scale = max(r.areas.annulus)
    return all(abs(p.margin) > 1e-9 * scale and abs(p.lam) > 1e-9 for p in r.pairs)


def _all_floating(a: ns.StageAreas) -> list[ns.FloatingState]:
    """Every feasible floating state: every set of two or more free interfaces, solved from (D1)."""
    n = a.n_stages
    out = []
    for size in range(2, n + 1):
        for free in combinations(range(1, n + 1), size):
            s = ns.floating_equilibrium(a, free)
            if s is not None:
                out.append(s)
    return out


# ---------------------------------------------------------------------------------------------- N = 2


def test_two_stage_areas_are_the_papers() -> None:
    d = (0.220, 0.180, 0.140, 0.125)
    a, s = _paper_areas(*d), ns.stage_areas(d)
    assert s.bore == pytest.approx((a.S1 + a.S3, a.S3), rel=1e-14)
    assert s.annulus == pytest.approx((a.S2, a.S4), rel=1e-14)
    assert s.piston == pytest.approx((a.S1, a.S3), rel=1e-14)
    view = ns.check_stages(d).paper  # the paper's names are a view of the N-stage result
    assert (view.areas.S1, view.areas.S2, view.areas.S3, view.areas.S4) == pytest.approx(
        (a.S1, a.S2, a.S3, a.S4), rel=1e-14
    )
    assert view.lam == pytest.approx(_eq9(*d), rel=1e-12) and view.annulus_margin == pytest.approx(a.S4 - a.S2)
    assert two.check(*d) == view and two.areas(*d) == view.areas and two.structural_parameter(*d) == view.lam
    with pytest.raises(ValueError, match="two stages"):
        _ = ns.check_stages((0.25, 0.24, 0.2, 0.185, 0.15, 0.12)).paper


def test_symbolic_two_stage_terms_are_eq9() -> None:
    """sympy: the N = 2 term is Eq. 9's lambda, the bracket of Eqs. 3-7 and the annulus margin, identically."""
    d1, d2, d3, d4 = sympy.symbols("d1:5", positive=True)
    pi = sympy.pi
    S1, S2, S3, S4 = pi * (d1**2 - d3**2) / 4, pi * (d1**2 - d2**2) / 4, pi * d3**2 / 4, pi * (d3**2 - d4**2) / 4
    lam9 = (d1**2 * d4**2 - d2**2 * d3**2) / ((d1**2 - d3**2) * (d3**2 - d4**2))
    (B1, B2), (C1, C2) = ns.chamber_areas([d1, d2, d3, d4], pi=pi)
    assert sympy.simplify(ns.pair_lambda(B1, B2, C1, C2) - lam9) == 0
    assert sympy.expand(ns.pair_coupling(B1, B2, C1, C2) - (S2 * S3 - (S1 + S3) * S4)) == 0
    assert sympy.expand(ns.pair_margin(C1, C2) - (S4 - S2)) == 0
    # so lambda < -1 is the annulus comparison: lambda + 1 = S3 (S2 - S4) / (S1 S4)
    assert sympy.simplify(lam9 + 1 - S3 * (S2 - S4) / (S1 * S4)) == 0


def test_symbolic_stage_balances_are_eqs_1_and_2() -> None:
    """sympy: the stage balances (D1) are Eqs. 1-2 without friction, weights and inertia; both stages
    floating (F12 = F01 = 0) carry F = p2 S4 lambda."""
    d1, d2, d3, d4, p1, p2, F = sympy.symbols("d1 d2 d3 d4 p1 p2 F", positive=True)
    pi = sympy.pi
    S1, S2, S3, S4 = pi * (d1**2 - d3**2) / 4, pi * (d1**2 - d2**2) / 4, pi * d3**2 / 4, pi * (d3**2 - d4**2) / 4
    B, C = ns.chamber_areas([d1, d2, d3, d4], pi=pi)
    h1, h2 = ns.stage_forces(B, C, p1, p2, F)
    assert sympy.expand(h2 - (p1 * S3 - p2 * S4 - F)) == 0  # Eq. 1
    assert sympy.expand(h1 - (p1 * S1 + p2 * S4 - p2 * S2)) == 0  # Eq. 2
    Fs = sympy.Symbol("Fs")
    sol = sympy.solve([h1, h2.subs(F, Fs)], [p1, Fs], dict=True)[0]
    lam9 = (d1**2 * d4**2 - d2**2 * d3**2) / ((d1**2 - d3**2) * (d3**2 - d4**2))
    assert sympy.simplify(sol[Fs] - p2 * S4 * lam9) == 0
    assert sympy.simplify(sol[p1] - p2 * (S2 - S4) / S1) == 0


@pytest.mark.parametrize(("outer", "inner"), [(1, 2), (1, 3), (2, 3)])
def test_symbolic_three_stage_floating_pairs(outer: int, inner: int) -> None:
    """sympy, N = 3: two free interfaces, the rest locked (contacts unknown): the stage balances give
    p1 = p2 (C_a - C_c)/(B_a - B_c) and F = p2 C_c lambda_ac, the closed form (D7)."""
    d = sympy.symbols("d1:7", positive=True)
    p1, p2, F = sympy.symbols("p1 p2 F")
    B, C = ns.chamber_areas(list(d), pi=sympy.pi)
    h = ns.stage_forces(B, C, p1, p2, F)
    T = {k: sympy.Symbol(f"T{k}") for k in range(outer + 1, 4) if k != inner}  # locked, moving interfaces
    eqs = [h[k - 1] + T.get(k, 0) - T.get(k + 1, 0) for k in range(outer, 4)]
    sol = sympy.solve(eqs, [p1, F, *T.values()], dict=True)[0]
    Ba, Bc, Ca, Cc = B[outer - 1], B[inner - 1], C[outer - 1], C[inner - 1]
    assert sympy.simplify(sol[F] - p2 * Cc * ns.pair_lambda(Ba, Bc, Ca, Cc)) == 0
    assert sympy.simplify(sol[p1] - p2 * (Ca - Cc) / (Ba - Bc)) == 0


@pytest.mark.parametrize(
    "d",
    [
        (0.220, 0.180, 0.140, 0.125),  # Table 3 case 1, lambda = 1.06
        (0.220, 0.200, 0.140, 0.080),  # case 8, lambda = -2.37
        (0.220, 0.200, 0.140, 0.120),  # case 5
        (0.250, 0.240, 0.150, 0.120),
    ],
)
def test_two_stage_numbers(d: Design) -> None:
    r = ns.check_stages(d)
    a = _paper_areas(*d)
    (t,) = r.terms
    assert t.lam == pytest.approx(_eq9(*d), rel=1e-12)
    assert t.coupling == pytest.approx(two.coupling_coefficient(a), rel=1e-12)
    assert t.margin == pytest.approx(two.annulus_margin(a), rel=1e-12)
    assert r.meets_constraint == two.check(*d).meets_constraint
    assert r.warnings == two.check(*d).warnings


@given(designs(2, 2))
@settings(max_examples=400, deadline=None)
def test_two_stage_verdict_is_lambda_below_minus_one(d: Design) -> None:
    a = _paper_areas(*d)
    assume(abs(a.S4 - a.S2) > 1e-9 * a.S2)  # off the boundary lambda = -1, where rounding decides
    r = ns.check_stages(d)
    assert r.meets_constraint == two.meets_constraint(_eq9(*d))
    assert r.terms[0].lam == pytest.approx(_eq9(*d), rel=1e-9, abs=1e-9)
    # the paper's two load cases: compression where lambda > 0, tension where -1 <= lambda < 0
    lam = _eq9(*d)
    assume(abs(lam) > 1e-9)
    assert r.carries_compression == (lam > 0)
    assert r.carries_tension == (-1 < lam < 0)


@given(designs(2, 2), st.floats(-5e5, 5e5), st.floats(0.0, 3e7))
@settings(max_examples=200, deadline=None)
def test_group_contact_is_eq3(d: Design, F: float, p2: float) -> None:
    """The generalised Eq. 3 (D9) for N = 2 is the paper's: F12 = m4 S1 / (S1 + S3)."""
    a = _paper_areas(*d)
    expected = two.margin_inequality4(a, F, p2) * a.S1 / (a.S1 + a.S3)
    got = ns.group_contact(ns.stage_areas(d), 1, 2, F, p2)
    assert got == pytest.approx(expected, rel=1e-9, abs=1e-9 * (abs(F) + p2 * a.S1))


# ---------------------------------------------------------------------------------------------- derivation


@given(st.one_of(designs(), meeting_designs(2, 6)))
@settings(max_examples=200, deadline=None)
def test_closed_form_is_every_floating_state(d: Design) -> None:
    """Every set of free interfaces, solved from the stage balances (D1): a floating state with p1, p2 >= 0
    exists exactly when the closed form says the design violates, and carries exactly the load signs the
    pair terms name (D11, D12)."""
    r = ns.check_stages(d)
    assume(_clear(r))
    states = _all_floating(r.areas)
    assert bool(states) == (not r.meets_constraint)
    assert any(s.load_per_p2 > 0 for s in states) == r.carries_compression
    assert any(s.load_per_p2 < 0 for s in states) == r.carries_tension
    for p in r.pairs:  # the two-group states, one by one, against (D7)
        s = ns.floating_equilibrium(r.areas, (p.outer, p.inner))
        assert (s is None) == p.meets
        if s is not None:
            Ba, Bc = r.areas.bore[p.outer - 1], r.areas.bore[p.inner - 1]
            Ca, Cc = r.areas.annulus[p.outer - 1], r.areas.annulus[p.inner - 1]
            assert s.p1_per_p2 == pytest.approx((Ca - Cc) / (Ba - Bc), rel=1e-9, abs=1e-12)
            assert s.load_per_p2 == pytest.approx(Cc * p.lam, rel=1e-8, abs=1e-12 * Cc)


@given(st.one_of(designs(), meeting_designs(2, 6)))
@settings(max_examples=200, deadline=None)
def test_verdict_is_the_annulus_chain(d: Design) -> None:
    """(D11): meets exactly when C1 < C2 < ... < CN; pair margins add up from the adjacent ones; compression
    is carried exactly when some ratio C_k/B_k falls inward (the generalised Eq. 7)."""
    r = ns.check_stages(d)
    assume(_clear(r))
    c, b = r.areas.annulus, r.areas.bore
    assert r.meets_constraint == all(c[k] < c[k + 1] for k in range(r.n_stages - 1))
    assert r.meets_constraint == all(t.meets for t in r.terms) == all(t.lam < -1 for t in r.terms)
    adjacent = {t.outer: t.margin for t in r.terms}
    for p in r.pairs:
        assert p.margin == pytest.approx(sum(adjacent[k] for k in range(p.outer, p.inner)), rel=1e-9, abs=1e-15)
        assert p.meets == (p.lam < -1)
    ratios_fall = any(c[k] / b[k] > c[k + 1] / b[k + 1] for k in range(r.n_stages - 1))
    assume(all(abs(c[k] / b[k] - c[k + 1] / b[k + 1]) > 1e-9 for k in range(r.n_stages - 1)))
    assert r.carries_compression == ratios_fall


@given(st.one_of(designs(3, 6), meeting_designs(3, 6)))
@settings(max_examples=200, deadline=None)
def test_each_term_is_eq9_on_four_consecutive_diameters(d: Design) -> None:
    """lambda_(k,k+1) depends on d(2k-1)..d(2k+2) only: it is the paper's lambda of that window (D13)."""
    r = ns.check_stages(d)
    for t in r.terms:
        window = d[2 * t.outer - 2 : 2 * t.outer + 2]
        # lambda is a ratio of annuli, differences of squares: walls of nanometres (which hypothesis finds)
        # cost digits in proportion to d^2 over the thinnest annulus
        sq = [x * x for x in window]
        cond = max(sq) / min(abs(sq[i] - sq[i + 1]) for i in range(3))
        assert t.lam == pytest.approx(_eq9(*window), rel=1e-9 + 1e-15 * cond, abs=1e-9)
        rounding = 1e-14 * r.areas.bore[t.outer - 1]  # constraint.areas squares before it subtracts
        assert t.margin == pytest.approx(two.annulus_margin(_paper_areas(*window)), rel=1e-12, abs=rounding)


def test_group_contact_from_stage_balances() -> None:
    """(D9) for N = 4, against the stage balances summed over the inner group by hand."""
    d = (0.32, 0.30, 0.26, 0.24, 0.20, 0.18, 0.14, 0.10)
    a = ns.stage_areas(d)
    F, p2 = 4.0e4, 3.0e6
    for outer, inner in combinations(range(1, 5), 2):
        pist = a.piston
        h0 = ns.stage_forces(a.bore, a.annulus, 0.0, p2, F)
        p1 = -sum(h0[outer - 1 :]) / sum(pist[outer - 1 :])  # stages outer..N move as one body, no contact at outer
        T = -sum(ns.stage_forces(a.bore, a.annulus, p1, p2, F)[inner - 1 :])
        assert ns.group_contact(a, outer, inner, F, p2) == pytest.approx(T, rel=1e-12)


# ---------------------------------------------------------------------------------------------- N = 3..6


def _merge(d: Design, k: int, m: int) -> Design:
    """Stages k..m (1-based) welded into one: drop stage k's bore .. stage m's outer diameter."""
    return d[: 2 * k] + d[2 * m :]


@given(st.one_of(designs(3, 6), meeting_designs(3, 6)), st.data())
@settings(max_examples=200, deadline=None)
def test_merged_group_keeps_its_terms(d: Design, data: st.DataObject) -> None:
    """Locking stages k..m together gives a cylinder with fewer stages whose terms are the original's
    terms for the groups that begin at the same stages, to the last bit, and whose floating states are
    the original's with those interfaces locked."""
    n = len(d) // 2
    k = data.draw(st.integers(1, n - 1))
    m = data.draw(st.integers(k + 1, min(n, k + n - 2)))  # at least two stages are left
    merged = ns.check_stages(_merge(d, k, m))
    orig = ns.check_stages(d)
    assume(_clear(orig))
    assert merged.n_stages == n - (m - k)
    to_orig = [j if j <= k else j + (m - k) for j in range(1, merged.n_stages + 1)]
    by_stages = {(p.outer, p.inner): p for p in orig.pairs}
    for p in merged.pairs:
        q = by_stages[(to_orig[p.outer - 1], to_orig[p.inner - 1])]
        assert (p.margin, p.lam, p.coupling) == (q.margin, q.lam, q.coupling)
    if orig.meets_constraint:
        assert merged.meets_constraint
    for free in combinations(range(1, merged.n_stages + 1), 2):
        s = ns.floating_equilibrium(merged.areas, free)
        t = ns.floating_equilibrium(orig.areas, tuple(to_orig[j - 1] for j in free))
        assert (s is None) == (t is None)
        if s is not None and t is not None:
            assert s.load_per_p2 == pytest.approx(t.load_per_p2, rel=1e-9, abs=1e-15)


@given(designs(3, 6), st.data())
@settings(max_examples=150, deadline=None)
def test_merged_to_two_stages_is_the_papers_lambda(d: Design, data: st.DataObject) -> None:
    """Any N-stage cylinder whose stages 1..c-1 and c..N are welded is a paper cylinder: its lambda (Eq. 9)
    is the term lambda_1c and its verdict is the term's."""
    n = len(d) // 2
    c = data.draw(st.integers(2, n))
    d2 = _merge(_merge(d, c, n), 1, c - 1)  # merging one stage (c = n, or c = 2) changes nothing
    assert len(d2) == 4
    term = ns.pair_term(ns.stage_areas(d), 1, c)
    assert term.lam == pytest.approx(_eq9(*d2), rel=1e-9, abs=1e-9)
    assume(abs(term.margin) > 1e-9 * ns.stage_areas(d).annulus[c - 1])
    assert term.meets == two.meets_constraint(_eq9(*d2))


@given(meeting_designs())
@settings(max_examples=200, deadline=None)
def test_design_built_to_meet_every_term_is_accepted(d: Design) -> None:
    r = ns.check_stages(d)
    assert r.meets_constraint
    assert all(t.meets and t.margin > 0 and t.lam < -1 and t.fails_under is None for t in r.terms)
    assert not r.carries_compression and not r.carries_tension
    assert _all_floating(r.areas) == []
    assert r.reason.startswith("meets every term")


@given(meeting_designs(), st.data())
@settings(max_examples=200, deadline=None)
def test_breaking_one_term_flips_exactly_that_term(d: Design, data: st.DataObject) -> None:
    """Thicken the wall of stage k+1 (a larger d(2k+2)) until C(k+1) = s C(k), s < 1: term k-(k+1) fails, the
    next term gains margin, every other term is unchanged to the last bit."""
    n = len(d) // 2
    k = data.draw(st.integers(1, n - 1))
    s = data.draw(st.floats(0.3, 0.99))
    before = ns.check_stages(d)
    ck = before.areas.annulus[k - 1]
    bore = d[2 * k]  # d(2k+1): the bore stage k+1 slides in
    od = math.sqrt(bore**2 - s * 4.0 * ck / math.pi)
    broken = d[: 2 * k + 1] + (od,) + d[2 * k + 2 :]
    after = ns.check_stages(broken)
    assert [t.outer for t in after.terms if not t.meets] == [k]
    assert not after.meets_constraint
    assert after.terms[k - 1].margin == pytest.approx((s - 1.0) * ck, rel=1e-9, abs=1e-13 * before.areas.bore[k])
    assert after.terms[k - 1].lam >= -1
    for t0, t1 in zip(before.terms, after.terms, strict=True):
        if t0.outer == k + 1:
            assert t1.margin > t0.margin
        elif t0.outer != k:
            assert (t1.margin, t1.lam) == (t0.margin, t0.lam)
    assert f"term {k}-{k + 1}:" in after.reason and after.reason.count("term ") == 1


# ---------------------------------------------------------------------------------------------- numbers


def test_three_stage_example() -> None:
    """docs/constraint.md's worked example: 250/240/200/185/150/120 mm meets both terms."""
    r = ns.check_stages((0.250, 0.240, 0.200, 0.185, 0.150, 0.120))
    c = [x * 1e4 for x in r.areas.annulus]
    assert c == pytest.approx([38.4845, 45.3567, 63.6173], abs=1e-4)  # cm^2
    assert [x * 1e4 for x in r.areas.bore] == pytest.approx([490.8739, 314.1593, 176.7146], abs=1e-4)
    t12, t23 = r.terms
    assert (t12.margin * 1e4, t23.margin * 1e4) == pytest.approx((6.8722, 18.2605), abs=1e-4)
    # lambda_12 = B2 (C1 - C2) / ((B1 - B2) C2) - 1, pi/4 cancelling: in d^2 [m^2] alone
    assert t12.lam == pytest.approx(0.04 * (0.0049 - 0.005775) / ((0.0625 - 0.04) * 0.005775) - 1, rel=1e-12)
    assert (round(t12.lam, 2), round(t23.lam, 2)) == (-1.27, -1.37)
    assert r.pairs[1].label == "1-3" and round(r.pairs[1].lam, 3) == -1.222
    assert r.meets_constraint


def test_three_stage_example_broken() -> None:
    """d4 = 190 mm: C2 = 30.6 cm^2 < C1 = 38.5 cm^2; stage 1 floats under tension (lambda_12 = -0.54)."""
    r = ns.check_stages((0.250, 0.240, 0.200, 0.190, 0.150, 0.120))
    t12, t23 = r.terms
    assert t12.margin * 1e4 == pytest.approx(-7.8540, abs=1e-4)
    assert round(t12.lam, 2) == -0.54 and t12.fails_under == "tension"
    assert t23.meets and round(t23.lam, 2) == -1.67
    assert r.carries_tension and not r.carries_compression
    s = ns.floating_equilibrium(r.areas, (1, 2))
    assert s is not None and s.load_per_p2 < 0 and s.p1_per_p2 > 0
    assert "under tension" in r.reason and "stages 2-3 carry the load" in r.reason


def test_neutral_pair_is_a_violation() -> None:
    """lambda_12 = 0 exactly (C1 B2 = C2 B1): a floating state that carries only F = 0 is still a violation."""
    # N = 2, d = (2, sqrt 2, 1, d4) in some unit: C1 = B1/2, so lambda = 0 needs C2 = B2/2, d4 = 1/sqrt 2
    u = 0.1
    d = (2 * u, math.sqrt(2) * u, u, u / math.sqrt(2))
    (t,) = ns.check_stages(d).terms
    assert abs(t.lam) < 1e-12 and not t.meets
    if t.coupling == 0.0:
        assert t.fails_under == "no load"
    else:
        assert t.fails_under in ("compression", "tension")


# ---------------------------------------------------------------------------------------------- input


@pytest.mark.parametrize("count", [0, 2, 3, 5, 7, 14])
def test_wrong_count_is_refused(count: int) -> None:
    d = [0.3 - 0.01 * i for i in range(count)]
    with pytest.raises(DesignError, match=rf"^diameters: expected an even number from 4 to 12 .*got {count}$"):
        ns.check_stages(d)


@pytest.mark.parametrize(
    "d",
    [
        (0.200, 0.220, 0.140, 0.125),
        (0.220, 0.180, 0.190, 0.125),
        (0.220, 0.180, 0.140, 0.150),
        (0.220, 0.180, 0.140, 0.0),
        (-0.22, 0.180, 0.140, 0.1),
        (math.nan, 0.180, 0.140, 0.1),
        (0.22, math.inf, 0.140, 0.1),
        (0.22, 0.18, 0.14, 1e-4),
        (6.0, 0.18, 0.14, 0.1),
        (0.22, True, 0.14, 0.1),
    ],
)
def test_two_stage_messages_are_the_two_stage_checks(d: Design) -> None:
    with pytest.raises(DesignError) as expected:
        two.validate_diameters(*d)
    with pytest.raises(DesignError) as got:
        ns.validate_diameters(d)
    assert str(got.value) == str(expected.value)


@given(designs(2, 2), st.permutations(range(4)))
def test_two_stage_unnested_orders_read_the_same(d: Design, perm: list[int]) -> None:
    shuffled = tuple(d[i] for i in perm)
    if list(perm) == [0, 1, 2, 3]:
        ns.validate_diameters(shuffled)
        return
    with pytest.raises(DesignError) as expected:
        two.validate_diameters(*shuffled)
    with pytest.raises(DesignError) as got:
        ns.validate_diameters(shuffled)
    assert str(got.value) == str(expected.value)


@pytest.mark.parametrize(
    ("d", "message"),
    [
        (
            (0.25, 0.24, 0.20, 0.185, 0.19, 0.12),
            "d5 = 190 mm must be smaller than d4 = 185 mm (rod 2 is a tube: its bore d5 must be smaller than its "
            "outer diameter d4)",
        ),
        ((0.25, 0.24, 0.20, 0.185, 0.15, 0.16), "d6 = 160 mm must be smaller than d5 = 150 mm"),
        ((0.25, 0.24, 0.20, 0.185, 0.15, math.nan), "d6 = nan must be finite"),
        ((0.25, 0.24, 0.20, 0.185, 0.15, 0.12, 0.10, 0.0), "d8 = 0 mm must be greater than zero"),
        ((0.25, 0.26, 0.20, 0.185, 0.15, 0.12), "d2 = 260 mm must be smaller than d1 = 250 mm"),
    ],
)
def test_n_stage_messages_name_the_diameter(d: Design, message: str) -> None:
    with pytest.raises(DesignError) as got:
        ns.check_stages(d)
    assert str(got.value) == message
    assert "\n" not in str(got.value)


def test_bad_indices_are_refused() -> None:
    a = ns.stage_areas((0.25, 0.24, 0.20, 0.185, 0.15, 0.12))
    for outer, inner in [(2, 2), (3, 1), (0, 2), (1, 4)]:
        with pytest.raises(ValueError, match="outer, inner: expected 1 <= outer < inner <= 3"):
            ns.pair_term(a, outer, inner)
    for free in [(1,), (1, 1), (0, 2), (2, 4)]:
        with pytest.raises(ValueError, match="free: expected at least two distinct interfaces in 1..3"):
            ns.floating_equilibrium(a, free)


def test_n_stage_warnings_name_bores_and_rods() -> None:
    r = ns.check_stages((0.250, 0.240, 0.200, 0.185, 0.150, 0.120))
    named = [w.split(" = ")[0] for w in r.warnings]
    assert named == ["d2", "d4", "d5", "d6"]
    assert "d5 = 150 mm is not a standard bore diameter" in r.warnings[2]
    assert "d6 = 120 mm is not a standard rod diameter" in r.warnings[3]
