"""The design screen: candidate space, the paper's Table 3, ranking, infeasible requirements, why."""

from __future__ import annotations

import math
import tomllib
from typing import Any

import numpy as np
import pytest

from dathc.design import (
    CHECKS,
    candidates,
    example_requirements_text,
    requirements_from_dict,
    screen,
    why,
    write_example_requirements,
)
from dathc.errors import DesignError
from dathc.model import constraint, standards
from dathc.model.tables import cases


def _req(**changes: dict[str, Any]) -> Any:
    data = tomllib.loads(example_requirements_text())
    for section, values in changes.items():
        data.setdefault(section, {}).update(values)
    return requirements_from_dict(data)


@pytest.fixture(scope="module")
def full() -> Any:
    return screen(_req())


def test_candidate_space_is_every_standard_nesting() -> None:
    d1, d2, d3, d4 = candidates(tube_min=5e-3)
    B, R = standards.bores(), standards.rods()
    assert np.all(np.isin(d1, B)) and np.all(np.isin(d3, B)) and np.all(np.isin(d2, R)) and np.all(np.isin(d4, R))
    assert np.all((d1 > d2) & (d2 > d3) & (d3 > d4)) and np.all((d2 - d3) / 2 >= 5e-3 - 1e-12)
    # count by brute force
    n = sum(1 for a in B for b in R for c in B for d in R if a > b > c > d and (b - c) / 2 >= 5e-3 - 1e-12)
    assert d1.size == n == 38644
    assert len({(a, b, c, d) for a, b, c, d in zip(d1, d2, d3, d4, strict=True)}) == n


def test_lambda_matches_constraint_module(full: Any) -> None:
    c = full.columns
    idx = np.arange(0, len(full), 997)
    for i in idx:
        lam = constraint.structural_parameter(c["d1"][i], c["d2"][i], c["d3"][i], c["d4"][i])
        assert c["lambda"][i] == pytest.approx(lam, rel=1e-9, abs=1e-12)
        a = constraint.areas(c["d1"][i], c["d2"][i], c["d3"][i], c["d4"][i])
        assert c["annulus"][i] == pytest.approx(a.S4 - a.S2, rel=1e-12)


def test_table3_constraint_in_the_screen() -> None:
    table = cases()
    d = np.array([[c.d1, c.d2, c.d3, c.d4] for c in table.values()])
    s = screen(_req(), *d.T)
    lam_ok = s.passes("lambda")
    ann_ok = s.passes("annulus")
    assert list(lam_ok) == [n >= 7 for n in table]  # cases 7-12 pass, 1-6 fail
    assert list(ann_ok) == list(lam_ok)  # lambda < -1 exactly when S4 > S2
    np.testing.assert_allclose(s.columns["lambda"], [c.lambda_printed for c in table.values()], atol=0.006)


def test_user_lambda_margin() -> None:
    # Eq. 9, case 7: (48400*6400 - 40000*15625)/((48400 - 15625)(15625 - 6400)) = -315.24e6/302.349e6 = -1.04263
    #        case 8: (48400*6400 - 40000*19600)/((48400 - 19600)(19600 - 6400)) = -474.24e6/380.16e6 = -1.24748
    # lambda_max = -1.1: case 7 now fails by 0.0574, case 8 still passes by 0.1475
    v7 = why(_req(constraint={"lambda_max": -1.1}), 0.22, 0.2, 0.125, 0.08)
    v8 = why(_req(constraint={"lambda_max": -1.1}), 0.22, 0.2, 0.14, 0.08)
    lam7 = next(c for c in v7.checks if c.name == "lambda")
    lam8 = next(c for c in v8.checks if c.name == "lambda")
    assert not lam7.passed and lam7.margin == pytest.approx(-1.1 + 1.04263, abs=1e-5)
    assert lam8.passed and lam8.margin == pytest.approx(-1.1 + 1.24748, abs=1e-5)


def test_why_case8_margins() -> None:
    v = why(_req(), 0.22, 0.2, 0.14, 0.08)
    m = {c.name: c.margin for c in v.checks}
    # push1: 21 MPa * pi 0.22^2/4 = 21e6 * 0.0380133 = 798.28 kN against 156.30 kN -> 798.28/156.30 - 1 = 4.107
    assert m["push1"] == pytest.approx(798.28 / 156.301 - 1, rel=1e-4)
    # pull: p S4 = 21e6 * 0.0103673 = 217.71 kN against 54.879 kN -> 2.967
    assert m["pull"] == pytest.approx(217.71 / 54.879 - 1, rel=1e-4)
    # stroke: (911 + 848)/1495.20 - 1 = 0.1764
    assert m["stroke"] == pytest.approx(1759 / 1495.199 - 1, rel=1e-5)
    # barrel: 236.667/230.98 - 1 = 0.0246 (wall 10.5 mm, see test_design_checks)
    assert m["barrel"] == pytest.approx((355 / 1.5) / (21 * 106481 / 9681) - 1, rel=1e-9)
    # times: 60/38.78 - 1 and 40/24.13 - 1
    assert m["erect_time"] == pytest.approx(60 / 38.78 - 1, abs=1e-3)
    assert m["lower_time"] == pytest.approx(40 / 24.13 - 1, abs=1e-3)
    assert math.isinf(m["envelope"])  # no envelope given
    assert v.feasible


def test_why_rejects_bad_nesting() -> None:
    with pytest.raises(DesignError, match="d3"):
        why(_req(), 0.22, 0.2, 0.2, 0.08)


def test_why_agrees_with_the_full_screen(full: Any) -> None:
    i = int(full.ranked()[0])
    c = full.columns
    v = why(_req(), c["d1"][i], c["d2"][i], c["d3"][i], c["d4"][i])
    assert v.feasible
    for chk in v.checks:
        assert chk.margin == pytest.approx(c[f"margin_{chk.name}"][i])


def test_ranking_is_feasible_and_ordered(full: Any) -> None:
    for objective, col in (("mass", "mass"), ("outer_diameter", "barrel_outer"), ("erect_time", "t_erect")):
        idx = full.ranked(objective)
        assert idx.size == int(full.feasible.sum()) > 0
        assert np.all(np.diff(full.columns[col][idx]) >= 0)
        for name in (c.name for c in CHECKS):
            assert np.all(full.passes(name)[idx])
    # every feasible design meets the paper's constraint; most of the space does not
    assert np.all(full.columns["lambda"][full.feasible] < -1.0)
    assert full.feasible.sum() < len(full) / 10


def test_frame_has_every_margin(full: Any) -> None:
    df = full.to_frame()
    assert len(df) == len(full)
    for c in CHECKS:
        assert f"margin_{c.name}" in df.columns
    assert (df["rank"] >= 0).sum() == full.feasible.sum()
    assert df.loc[df["rank"] == 0, "mass"].iloc[0] == pytest.approx(df.loc[df["feasible"], "mass"].min())


def test_impossible_requirement_gives_closest_designs() -> None:
    # erecting 1495 mm in 2 s needs a swept volume below 2 s * 1.125e-3 = 2.25 L: even d1 = 63 mm, d3 = 40 mm
    # sweeps 0.911 * 3.117e-3 + 0.584 * 1.257e-3 = 3.57 L, and such a bore cannot push 156 kN at 21 MPa
    s = screen(_req(times={"erect_max": "2 s"}))
    assert not s.feasible.any()
    closest = [s.verdict(int(i)) for i in s.closest(5)]
    assert len(closest) == 5
    assert all(not v.feasible and v.failed for v in closest)
    assert all("erect_time" in {c.name for c in v.failed} for v in closest)
    nf = [len(v.failed) for v in closest]
    assert nf == sorted(nf)


def test_envelope_and_buckling_thrust_tighten_the_screen(full: Any) -> None:
    tight = screen(_req(walls={"barrel_outer_max": "180 mm"}))
    assert 0 < tight.feasible.sum() < full.feasible.sum()
    assert np.all(tight.columns["barrel_outer"][tight.feasible] <= 0.18)
    thrust = screen(_req(buckling={"load": "thrust"}))
    assert thrust.feasible.sum() < full.feasible.sum()


def test_write_example_requirements(tmp_path: Any) -> None:
    p = write_example_requirements(tmp_path / "req.toml")
    assert p.read_text() == example_requirements_text()
    assert "# " in p.read_text()  # commented
    with pytest.raises(FileExistsError):
        write_example_requirements(p)
    assert list(tmp_path.iterdir()) == [p]  # no temporary file left behind
