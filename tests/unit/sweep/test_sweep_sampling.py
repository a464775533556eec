"""Sampling designs and plans: stratification, seeds, grid sizes, the factors' mappings, run ids."""

from __future__ import annotations

import numpy as np
import pytest

from dathc.sweep.plan import batch_size, batches, design_values, make_plan
from dathc.sweep.sampling import grid_points, grid_size, unit_points
from dathc.sweep.spec import sweep_from_dict

FACTORS = {
    "cylinder.d2": {"values": ["180 mm", "190 mm", "200 mm"]},
    "beam.G": {"low": "40 kN", "high": "80 kN"},
    "cylinder.coulomb_friction": {"distribution": "normal", "mean": "3 kN", "sd": "0.4 kN"},
    "counterbalance.p_mk": {"distribution": "uniform", "low": "18 MPa", "high": "23 MPa"},
}


def test_lhs_puts_one_point_in_every_stratum() -> None:
    n, d = 50, 4
    u = unit_points("lhs", n, d, seed=3)
    assert u.shape == (n, d) and np.all((u >= 0) & (u < 1))
    for j in range(d):
        strata = np.floor(u[:, j] * n).astype(int)
        assert sorted(strata) == list(range(n)), f"column {j} misses a stratum"


def test_random_is_not_stratified() -> None:
    """The stratification check can fail: independent uniform points leave strata empty."""
    u = unit_points("random", 50, 1, seed=3)
    assert len(set(np.floor(u[:, 0] * 50).astype(int))) < 50


@pytest.mark.parametrize("m", [3, 5])
def test_sobol_balances_every_dyadic_interval(m: int) -> None:
    n = 2**m
    u = unit_points("sobol", n, 3, seed=11)
    for j in range(3):
        assert sorted(np.floor(u[:, j] * n).astype(int)) == list(range(n))
    cells = {(int(a * 4), int(b * n // 4)) for a, b in u[:, :2]}  # 2-d: each 1/4 x 4/n box holds one point
    assert len(cells) == n


def test_sobol_takes_any_count_without_a_warning(recwarn: pytest.WarningsRecorder) -> None:
    assert unit_points("sobol", 10, 2, seed=0).shape == (10, 2)
    assert not [w for w in recwarn if "Sobol" in str(w.message)]


@pytest.mark.parametrize("method", ["random", "lhs", "sobol"])
def test_seeds_reproduce_and_differ(method: str) -> None:
    a, b, c = (unit_points(method, 16, 3, seed=s) for s in (7, 7, 8))
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_grid_size_and_order() -> None:
    levels = [(1.0, 2.0), (10.0, 20.0, 30.0)]
    assert grid_size(levels) == 6
    assert grid_points(levels)[:3] == [(1.0, 10.0), (1.0, 20.0), (1.0, 30.0)]


def test_a_grid_plan_has_every_combination() -> None:
    sweep = sweep_from_dict(
        {
            "factors": {
                "cylinder.d2": {"values": ["180 mm", "190 mm"]},
                "beam.G": {"low": "40 kN", "high": "80 kN", "levels": 5},
                "cylinder.d4": {"series": "GB/T 2348", "low": "100 mm", "high": "125 mm"},
            }
        }
    )
    plan = make_plan(sweep)
    assert sweep.method == "grid" and sweep.samples == len(plan) == 2 * 5 * 3  # rods 100, 110, 125 mm
    assert {r.values for r in plan} == {
        (a, b, c) for a in (0.18, 0.19) for b in np.linspace(4e4, 8e4, 5) for c in (0.1, 0.11, 0.125)
    }
    assert [r.sample for r in plan] == list(range(len(plan)))


def test_factor_mappings_follow_their_distributions() -> None:
    sweep = sweep_from_dict({"method": "lhs", "samples": 3000, "seed": 1, "factors": FACTORS})
    v = design_values(sweep)
    d2, G, fc, pmk = v.T
    assert {round(x, 6) for x in d2} == {0.18, 0.19, 0.2}
    assert np.bincount(np.round((d2 - 0.18) / 0.01).astype(int)).tolist() == [1000, 1000, 1000]
    assert G.min() >= 4e4 and G.max() <= 8e4
    assert sorted(np.floor((G - 4e4) / 4e4 * 3000).astype(int)) == list(range(3000))  # stratified in SI too
    assert abs(fc.mean() - 3000) < 10 and abs(fc.std() - 400) < 10
    assert pmk.min() >= 18e6 and pmk.max() <= 23e6


def test_run_ids_name_the_parameters() -> None:
    a = make_plan(sweep_from_dict({"method": "random", "samples": 5, "seed": 2, "factors": FACTORS}))
    b = make_plan(sweep_from_dict({"method": "random", "samples": 5, "seed": 2, "factors": FACTORS}))
    c = make_plan(
        sweep_from_dict(
            {"method": "random", "samples": 5, "seed": 2, "factors": FACTORS, "scenario": {"t_end": "20 s"}}
        )
    )
    assert [r.run_id for r in a] == [r.run_id for r in b]
    assert len({r.run_id for r in a}) == 5
    assert not {r.run_id for r in a} & {r.run_id for r in c}  # another base (t_end) is another run


def test_batches_cover_the_runs_once() -> None:
    plan = make_plan(sweep_from_dict({"method": "random", "samples": 23, "factors": FACTORS}))
    got = [r.sample for b in batches(plan, batch_size(len(plan), 2)) for r in b]
    assert got == list(range(23))
    assert batch_size(10_000, 2) == 200 and batch_size(8, 2) == 1 and batch_size(100, 2) == 7
