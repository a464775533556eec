"""The design constraint (paper §2.2) against Table 3 and over random valid designs."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dathc import DesignError, areas, structural_parameter
from dathc.model.constraint import (
    annulus_margin,
    check,
    coupling_coefficient,
    lambda_plus_one_from_areas,
    margin_inequality4,
    margin_inequality5,
    p2_lower_bound,
)
from dathc.model.tables import cases


def _d(row: dict[str, float]) -> tuple[float, float, float, float]:
    return (row["d1_mm"] * 1e-3, row["d2_mm"] * 1e-3, row["d3_mm"] * 1e-3, row["d4_mm"] * 1e-3)


def test_table3_lambda_to_printed_decimals(table3: list[dict[str, float]]) -> None:
    assert len(table3) == 12
    for row in table3:
        lam = structural_parameter(*_d(row))
        assert round(lam, 2) == pytest.approx(row["lambda"], abs=1e-9), row


def test_table3_verdicts(table3: list[dict[str, float]]) -> None:
    for row in table3:
        result = check(*_d(row))
        assert result.meets_constraint == (row["case"] >= 7), row


def test_package_table_matches_printed_table(table3: list[dict[str, float]]) -> None:
    pkg = cases()
    for row in table3:
        c = pkg[int(row["case"])]
        assert (c.d1, c.d2, c.d3, c.d4) == pytest.approx(_d(row))
        assert c.lambda_printed == row["lambda"]


def test_case5_warns_about_nonstandard_rod() -> None:
    r = check(0.220, 0.200, 0.140, 0.120)
    assert any(w.startswith("d4 = 120 mm") for w in r.warnings)
    assert check(0.220, 0.200, 0.140, 0.080).warnings == ()


def test_areas_by_hand() -> None:
    a = areas(0.220, 0.180, 0.140, 0.125)
    assert a.S1 == pytest.approx(math.pi / 4 * (0.220**2 - 0.140**2))
    assert a.S2 == pytest.approx(math.pi / 4 * (0.220**2 - 0.180**2))
    assert a.S3 == pytest.approx(math.pi / 4 * 0.140**2)
    assert a.S4 == pytest.approx(math.pi / 4 * (0.140**2 - 0.125**2))


@st.composite
def designs(draw: st.DrawFn) -> tuple[float, float, float, float]:
    d4 = draw(st.floats(0.005, 0.3))
    d3 = d4 * draw(st.floats(1.01, 3.0))
    d2 = d3 * draw(st.floats(1.01, 2.0))
    d1 = d2 * draw(st.floats(1.01, 2.0))
    return d1, d2, d3, d4


@given(designs())
@settings(max_examples=300, deadline=None)
def test_constraint_is_annulus_comparison(d: tuple[float, float, float, float]) -> None:
    a = areas(*d)
    lam = structural_parameter(*d)
    rel = abs(lam + 1.0 - lambda_plus_one_from_areas(a)) / max(1.0, abs(lam + 1.0))
    assert rel < 1e-12
    if abs(a.S2 - a.S4) > 1e-9 * a.S2:
        assert (lam < -1.0) == (a.S2 < a.S4) == (annulus_margin(a) > 0)
    K = coupling_coefficient(a)
    assert K == pytest.approx(a.S1 * a.S4 * lam, rel=1e-9, abs=1e-12 * a.S1 * a.S4)


@given(designs(), st.floats(-5e5, 5e5), st.floats(0.0, 2.1e7))
@settings(max_examples=200, deadline=None)
def test_inequality5_is_inequality4_simplified(d: tuple[float, float, float, float], F: float, p2: float) -> None:
    a = areas(*d)
    f = 1000.0
    # assumption (c): f01 = f12 = f, no gravity, no inertia
    m4 = margin_inequality4(a, F, p2, f01=f, f12=f)
    m5 = margin_inequality5(a, F, p2, f=f)
    assert m4 == pytest.approx(m5, rel=1e-9, abs=1e-6 * (abs(F) + p2 * a.S1 + f))


def test_p2_bound_makes_stage2_force_balance_nonnegative() -> None:
    a = areas(0.220, 0.200, 0.140, 0.080)
    F = -20e3  # pulling load
    p2 = p2_lower_bound(a, F)
    assert p2 == pytest.approx(20e3 / a.S4)
    assert p2 > 0


@pytest.mark.parametrize(
    ("d", "fragment"),
    [
        ((0.200, 0.220, 0.140, 0.125), "d2 = 220 mm must be smaller than d1 = 200 mm"),
        ((0.220, 0.180, 0.190, 0.125), "d3 = 190 mm must be smaller than d2 = 180 mm"),
        ((0.220, 0.180, 0.140, 0.150), "d4 = 150 mm must be smaller than d3 = 140 mm"),
        ((0.220, 0.180, 0.140, 0.0), "d4 = 0 mm must be greater than zero"),
        ((-0.22, 0.180, 0.140, 0.1), "d1 = -220 mm must be greater than zero"),
        ((math.nan, 0.180, 0.140, 0.1), "d1 = nan must be finite"),
        ((0.22, math.inf, 0.140, 0.1), "d2 = inf must be finite"),
    ],
)
def test_invalid_designs_raise(d: tuple[float, float, float, float], fragment: str) -> None:
    with pytest.raises(DesignError, match=fragment):
        check(*d)


@given(designs(), st.permutations(range(4)))
def test_any_unnested_order_raises(d: tuple[float, float, float, float], perm: list[int]) -> None:
    shuffled = tuple(d[i] for i in perm)
    if list(perm) == [0, 1, 2, 3]:
        check(*shuffled)
    else:
        with pytest.raises(DesignError, match="must be smaller than"):
            check(*shuffled)


def test_the_two_stage_check_is_the_n_stage_result_in_the_papers_names() -> None:
    """One engine: the paper's S1-S4, lambda and verdict are the N = 2 view of the N-stage check."""
    from dathc.model import nstage
    from dathc.model.constraint import paper_areas, paper_view

    for c in cases().values():
        d = (c.d1, c.d2, c.d3, c.d4)
        r, n = check(*d), nstage.check_stages(d)
        (term,) = n.terms
        assert r == paper_view(n) == n.paper
        assert r.meets_constraint == n.meets_constraint == term.meets == (r.lam < -1.0)
        assert r.annulus_margin == term.margin and r.lam == pytest.approx(term.lam, rel=1e-12)
        assert r.areas == paper_areas(n.areas) and r.warnings == n.warnings
    with pytest.raises(ValueError, match="two stages"):
        paper_areas(nstage.stage_areas((0.25, 0.24, 0.2, 0.185, 0.15, 0.12)))


@pytest.mark.parametrize(
    ("d", "message"),
    [
        ((0.22, 0.18, 0.14, 0.15), "d4 = 150 mm must be smaller than d3 = 140 mm"),
        ((0.22, 0.14, 0.18, 0.1), "d3 = 180 mm must be smaller than d2 = 140 mm (rod 1 is a tube"),
        ((6.78e18, 0.18, 0.14, 0.1), "d1 = 6.78e+21 mm must lie in [1, 5000] mm"),
        ((0.22, 0.18, math.nan, 0.1), "d3 = nan must be finite"),
    ],
)
def test_one_diameter_validation_for_two_and_n_stages(d: tuple[float, ...], message: str) -> None:
    from dathc.model import nstage
    from dathc.model.constraint import validate_diameters

    for validate in (lambda: validate_diameters(*d), lambda: nstage.validate_diameters(d), lambda: check(*d)):
        with pytest.raises(DesignError) as err:
            validate()
        assert str(err.value).startswith(message)
