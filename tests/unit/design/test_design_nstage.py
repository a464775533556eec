"""The N-stage design screen (issue 9): requirements, the candidate tree, stage loads, checks, why.

Numbers in comments are worked by hand from the three-stage rig (``dathc.model.tables.THREE_STAGE``:
o1 = (1200, -600) mm, o2 = (2000, 94) mm, G x_g = 58379.8 N x 3.34652 m = 195369.2 N m).
"""

from __future__ import annotations

import math
import tomllib
from typing import Any

import numpy as np
import pytest

from dathc.design import (
    CHECKS,
    Requirements,
    example_requirements_text,
    nscreen,
    requirements_from_dict,
    screen,
    tree,
    why,
    write_example_requirements,
)
from dathc.design import checks as ck
from dathc.design.stages import column_segments, stage_loads, stage_masses, used_strokes
from dathc.errors import ConfigError, DesignError
from dathc.model import standards
from dathc.model.components.beam import BeamParameters, cylinder_length, geometry
from dathc.model.tables import THREE_STAGE, cases, load_geometry

Q = math.pi / 4


def _data(stages: int = 3) -> dict[str, Any]:
    return tomllib.loads(example_requirements_text("req.toml", stages))


def _req(stages: int = 3, **changes: dict[str, Any]) -> Any:
    data = _data(stages)
    for section, values in changes.items():
        data.setdefault(section, {}).update(values)
    return requirements_from_dict(data)


def _error(data: dict[str, Any]) -> str:
    with pytest.raises(ConfigError) as err:
        requirements_from_dict(data)
    msg = str(err.value)
    assert "\n" not in msg
    return msg


@pytest.fixture(scope="module")
def three() -> Any:
    return screen(_req(3))


# requirements ---------------------------------------------------------------------------------


def test_three_stage_requirements() -> None:
    req = _req(3)
    assert type(req) is Requirements and req.n_stages == 3  # one requirements type for every N
    assert req.strokes == pytest.approx((0.65, 0.65, 0.65))  # total 1950 mm split equally
    assert req.dead_length == pytest.approx(0.25)
    assert (req.beam.x_o1, req.beam.y_o1) == pytest.approx((THREE_STAGE.x_o1, THREE_STAGE.y_o1))
    per_stage = _data(3)
    del per_stage["stroke"]["total"]
    per_stage["stroke"]["strokes"] = ["700 mm", "650 mm", "0.6 m"]
    assert requirements_from_dict(per_stage).strokes == pytest.approx((0.7, 0.65, 0.6))
    two = requirements_from_dict(_data(2))
    assert type(two) is Requirements and two.n_stages == 2 and two.strokes == (0.911, 0.848)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda d: d.update(stages=7), "stages: expected a whole number from 2 to 6 (the cylinder's stages), got 7"),
        (
            lambda d: d.update(stages="3"),
            'stages: expected a whole number from 2 to 6 (the cylinder\'s stages), got "3"',
        ),
        (lambda d: d["stroke"].update(x1max="911 mm"), "stroke.x1max: for stages = 2; with stages = 3 give"),
        (lambda d: d["stroke"].pop("dead_length"), "stroke.dead_length: required key is missing"),
        (lambda d: d["stroke"].pop("total"), "stroke.strokes: required key is missing: give stroke.strokes"),
        (
            lambda d: d["stroke"].update(strokes=["1 m"] * 3),
            "stroke.total: give stroke.strokes or stroke.total, not both",
        ),
        (lambda d: d["stroke"].update(total="0 mm"), "stroke.total: 0 mm must be greater than zero"),
        (lambda d: d["stroke"].update(dead_length="250"), "stroke.dead_length: "),
        (lambda d: d["stroke"].update(stroks="1 m"), "stroke.stroks: unknown key; did you mean 'stroke.strokes'?"),
    ],
)
def test_three_stage_requirement_errors_name_the_key(edit: Any, message: str) -> None:
    data = _data(3)
    edit(data)
    assert _error(data).startswith(message)


def test_per_stage_strokes_are_checked_one_by_one() -> None:
    data = _data(3)
    del data["stroke"]["total"]
    data["stroke"]["strokes"] = ["650 mm", "650 mm"]
    assert _error(data) == "stroke.strokes: expected 3 lengths (one per stage, stages = 3), got 2"
    data["stroke"]["strokes"] = ["650 mm", "-1 mm", "650 mm"]
    assert _error(data).startswith("stroke.strokes[1]: -1 mm must be greater than zero")
    data["stroke"]["strokes"] = "650 mm"
    assert _error(data).startswith("stroke.strokes: expected a list of lengths, one per stage")


def test_two_stage_files_need_the_paper_strokes() -> None:
    data = _data(2)
    del data["stroke"]["x12max"]
    assert _error(data) == "stroke.x12max: required key is missing"
    del data["stroke"]["x1max"]
    assert _error(data) == "stroke.x1max: required key is missing (and 1 more error)"
    del data["stroke"]
    assert _error(data) == "stroke: required key is missing"


def test_two_stage_files_refuse_the_n_stage_keys() -> None:
    data = _data(2)
    data["stroke"]["total"] = "1950 mm"
    assert _error(data).startswith("stroke.total: for stages = 3 to 6; with stages = 2 (the default)")


def test_example_files_for_n_stages(tmp_path: Any) -> None:
    text = example_requirements_text("mine.toml", 4)
    assert text.startswith("# dathc design requirements: what the erecting system needs from its 4-stage DATHC.")
    assert "stages = 4 " in text and "# Run:  dathc design mine.toml " in text
    assert _req(4).strokes == pytest.approx((0.4875,) * 4)
    assert "--why 250 220 200 160 140 63" in example_requirements_text("r.toml", 3)
    with pytest.raises(ValueError, match="stages: expected a whole number from 2 to 6"):
        example_requirements_text(stages=7)
    p = write_example_requirements(tmp_path / "req3.toml", stages=3)
    assert p.read_text() == example_requirements_text("req3.toml", 3)


# the candidate tree ---------------------------------------------------------------------------


def _brute_force(n: int, tube_min: float) -> tuple[int, set[tuple[float, ...]], float]:
    """Every nesting by plain recursion: (count, those meeting C1 < ... < CN, best smallest relative margin)."""
    B, R = standards.bores(), standards.rods()
    meeting: set[tuple[float, ...]] = set()
    count = 0
    best = -math.inf

    def grow(d: tuple[float, ...], C: tuple[float, ...]) -> None:
        nonlocal count, best
        for rod in R[R < d[-1]]:
            c = Q * (d[-1] ** 2 - rod**2)
            cs, ds = (*C, c), (*d, float(rod))
            if len(cs) == n:
                count += 1
                score = min((cs[k + 1] - cs[k]) / cs[k + 1] for k in range(n - 1))
                best = max(best, score)
                if score > 0:
                    meeting.add(ds)
                continue
            for bore in B[(B < rod) & ((rod - B) / 2 >= tube_min - 1e-12)]:
                grow((*ds, float(bore)), cs)

    for bore in B:
        grow((float(bore),), ())
    return count, meeting, best


def test_tree_counts_every_nesting_as_the_two_stage_enumeration() -> None:
    from dathc.design import candidates

    grid = tree.stage_grid(5e-3)
    assert tree.count_chains(grid.nests, 2) == candidates(5e-3)[0].size == 38644
    got = tree.chain_diameters(grid, tree.enumerate_chains(grid.nests, 2))
    assert set(zip(*got, strict=True)) == set(zip(*candidates(5e-3), strict=True))


def test_tree_keeps_exactly_the_three_stage_nestings_that_meet_the_constraint() -> None:
    count, meeting, best = _brute_force(3, 5e-3)
    grid = tree.stage_grid(5e-3)
    assert tree.count_chains(grid.nests, 3) == count == 780307
    kept = tree.chain_diameters(grid, tree.enumerate_chains(tree.constraint_edges(grid, -1.0, 0.0), 3))
    rows = set(zip(*kept, strict=True))
    assert meeting <= rows  # no design that meets the constraint is cut
    assert len(rows - meeting) == 5 and len(meeting) == 260  # 5 exact ties C_k = C_(k+1), which the check refuses
    assert tree.best_score(grid, 0.0, 3) == pytest.approx(best, abs=1e-15)


def test_no_four_stage_standard_nesting_meets_the_constraint() -> None:
    grid = tree.stage_grid(5e-3)
    assert tree.count_chains(tree.constraint_edges(grid, -1.0, 0.0), 4) == 0
    # the best reaches min pair margin -4/17: 220/200 over 180/160, C1 = pi/4 8400 mm^2 > C2 = pi/4 6800 mm^2,
    # (6800 - 8400)/6800 = -0.2353
    assert tree.best_score(grid, 0.0, 4) == pytest.approx(-4 / 17, rel=1e-12)
    t = tree.nearest_threshold(grid, 0.0, 4, 50)
    assert tree.count_chains(tree.relaxed_edges(grid, 0.0, t), 4) >= 50
    assert tree.count_chains(tree.relaxed_edges(grid, 0.0, t + 1e-9), 4) < 50


def test_lambda_max_prunes_the_tree() -> None:
    grid = tree.stage_grid(5e-3)
    loose = tree.count_chains(tree.constraint_edges(grid, -1.0, 0.0), 3)
    tight = tree.count_chains(tree.constraint_edges(grid, -1.05, 0.0), 3)
    assert 0 < tight < loose
    s = screen(_req(3, constraint={"lambda_max": -1.05}))
    assert len(s) == tight and np.all(s.columns["lambda"] < -1.05 + 1e-12)


# stage loads ----------------------------------------------------------------------------------


def test_stage_loads_of_two_stages_are_the_two_stage_load_case() -> None:
    beam = BeamParameters(**load_geometry("F1"))
    lc, sl = ck.load_case(beam, 0.911), stage_loads(beam, (0.911, 0.848))
    assert sl.used == (lc.s1, lc.s2) and sl.angles[1] == lc.phi_switch
    assert sl.push == (lc.push1, lc.push2) and sl.pull_max == lc.pull and sl.push_max == lc.push


def test_stage_loads_of_the_three_stage_rig() -> None:
    beam = BeamParameters(**THREE_STAGE.beam_geometry())
    sl = stage_loads(beam, THREE_STAGE.strokes)
    # L0 = |(800, 694)| = sqrt(1121636) = 1059.07 mm; upright o2 -> (-94, 2000): |(-1294, 2600)| = 2904.21 mm
    assert sl.L0 == pytest.approx(1.05907, abs=1e-5) and sl.L_top == pytest.approx(2.90421, abs=1e-5)
    # stages 1 and 2 make their 650 mm, stage 3 the rest 1845.14 - 1300 = 545.14 mm
    assert sl.used == pytest.approx((0.65, 0.65, 0.54514), abs=1e-5)
    # F(0) = G x_g / arm, arm = (1200 * 94 + 600 * 2000)/1059.07 = 1239.58 mm: 195369.2/1.23958 = 157.61 kN
    assert sl.push[0] == pytest.approx(157610, rel=1e-4) and sl.phi_push[0] == 0.0
    g = geometry(beam)
    for k in (1, 2):  # stage k ends where the cylinder has made u_1 + .. + u_k
        L = cylinder_length(sl.angles[k], g.l1, g.l2, g.alpha)
        assert L == pytest.approx(sl.L0 + sum(sl.used[:k]), abs=1e-9)
    assert sl.angles[-1] == pytest.approx(math.pi / 2) and list(sl.angles) == sorted(sl.angles)
    assert sl.pull[:2] == (0.0, 0.0) and sl.pull[2] > 0  # the load pulls only near the top


def test_short_strokes_leave_the_rest_to_the_last_stage() -> None:
    assert used_strokes((0.5, 0.5, 0.5), 1.8) == (0.5, 0.5, pytest.approx(0.8))
    assert used_strokes((1.0, 0.5, 0.5), 0.8) == (0.8, 0.0, 0.0)
    s = screen(_req(3, stroke={"total": "1500 mm"}), *([x] for x in (0.25, 0.22, 0.2, 0.16, 0.14, 0.063)))
    # 1500/1845.14 - 1 = -0.18706
    assert s.columns["margin_stroke"][0] == pytest.approx(1500 / 1845.137 - 1, rel=1e-5)


def test_column_segments_and_stage_masses() -> None:
    assert column_segments((0.911, 0.848), 1.6, 0.1) == pytest.approx((2.411, 0.948))  # as the two-stage column
    # extended 1.059 + 1.95 = 3.009 m; stages 2 and 3 show 650 mm each, segment 1 the rest 1.709 m
    assert column_segments((0.65,) * 3, 1.059, 0.0) == pytest.approx((1.709, 0.65, 0.65))
    # tube 220/200 over 1 m: 7850 pi/4 (0.0484 - 0.04) = 51.79 kg; rod 63 mm: 7850 pi/4 0.003969 = 24.47 kg
    m = stage_masses((0.25, 0.22, 0.2, 0.16, 0.14, 0.063), 1.0, 7850.0)
    assert [float(x) for x in m] == pytest.approx([51.79, 7850 * Q * (0.0256 - 0.0196), 24.47], abs=0.01)


# the checks -----------------------------------------------------------------------------------


def _paper_margins(req: Any, d1: Any, d2: Any, d3: Any, d4: Any) -> dict[str, Any]:
    """The two-stage checks written out in the paper's areas S1-S4 and its load case (the former
    two-stage screen), as an independent reference for N = 2 of the N-stage screen."""
    p, eta, s, total = req.force.max_pressure, req.force.efficiency, req.walls, sum(req.strokes)
    lc = ck.load_case(req.beam_parameters(), req.strokes[0])
    S1, S2, S3, S4 = Q * (d1**2 - d3**2), Q * (d1**2 - d2**2), Q * d3**2, Q * (d3**2 - d4**2)
    lam = (d1**2 * d4**2 - d2**2 * d3**2) / ((d1**2 - d3**2) * (d3**2 - d4**2))  # Eq. 9
    sa = req.material.yield_strength / s.safety_factor
    _, D = ck.barrel_outer_diameter(p, d1, sa, s.barrel_min, s.barrel_step)
    L_ext = lc.L0 + total
    b = min(req.strokes[1] + req.buckling.rod_extra, L_ext)
    E = req.material.elastic_modulus
    P_cr = ck.stepped_column_critical_load(
        E * ck.tube_second_moment(d2, d3), E * ck.tube_second_moment(d4, 0.0), L_ext - b, b
    )
    return {
        "lambda": req.constraint.lambda_max - lam,
        "annulus": (S4 - S2 - req.constraint.annulus_margin_min) / S4,
        "push1": eta * p * Q * d1**2 / lc.push1 - 1,
        "push2": eta * p * Q * d3**2 / lc.push2 - 1,
        "pull": p * S4 / lc.pull - 1,
        "stroke": np.full_like(d1, total / lc.stroke - 1),
        "barrel": sa / ck.hoop_stress(p, d1, D) - 1,
        "envelope": np.full_like(d1, np.inf),  # no barrel_outer_max in the example
        "tube": sa / ck.hoop_stress(p, d3, d2) - 1,
        "tube_wall": 0.5 * (d2 - d3) / s.tube_min - 1,
        "buckling": P_cr / req.buckling.safety_factor / lc.push - 1,
        "erect_time": req.times.erect_max / ck.erecting_time(lc.s1, lc.s2, d1, d3, req.pump.flow) - 1,
        "lower_time": req.times.lower_max / ck.lowering_time(lc.s1, lc.s2, S2, S4, req.lowering_flow) - 1,
        "mass": ck.steel_mass(lc.L0, D, d1, d2, d3, d4, req.material.density),
        "S": (S1, S2, S3, S4),
    }


def test_n_stage_evaluation_of_two_stages_is_the_paper_screen() -> None:
    """The generalised checks reduce to the paper's for N = 2 (Table 3 designs on the paper's rig),
    and the two-stage screen is N = 2 of them, with the paper's names."""
    req = requirements_from_dict(_data(2))
    d = np.array([[c.d1, c.d2, c.d3, c.d4] for c in cases().values()]).T
    s = screen(req, *d)
    ref = _paper_margins(req, *d)
    assert s.check_names == tuple(c.name for c in CHECKS) and "closed_length" not in s.check_names
    for name in s.check_names:
        np.testing.assert_allclose(s.columns[f"margin_{name}"], ref[name], rtol=1e-12, err_msg=name)
    np.testing.assert_allclose(s.columns["mass"], ref["mass"], rtol=1e-12)
    for name, value in zip(("S1", "S2", "S3", "S4"), ref["S"], strict=True):
        np.testing.assert_allclose(s.columns[name], value, rtol=1e-12, err_msg=name)
    assert "margin_closed_length" not in s.columns  # no dead length: no closed-length limit
    direct = nscreen.evaluate(req, stage_loads(req.beam_parameters(), req.strokes), tuple(d), req.strokes, None)
    assert set(direct) == set(s.columns)  # one screen: screen() is nscreen.evaluate for N = 2 too


def test_every_candidate_of_the_three_stage_screen_meets_the_constraint(three: Any) -> None:
    assert three.space is not None and not three.space.relaxed
    assert len(three) == three.space.meeting == 265 and three.space.nestings == 780307
    c = three.columns
    assert np.all(c["C2"] - c["C1"] > -1e-12) and np.all(c["C3"] - c["C2"] > -1e-12)
    assert three.passes("annulus").sum() == 260  # the 5 exact ties fail the strict check


def test_three_stage_feasible_designs(three: Any) -> None:
    best = [tuple(round(x * 1e3) for x in three.verdict(int(i)).diameters) for i in three.ranked()]
    assert best == [(250, 220, 200, 160, 140, r) for r in (56, 63, 70)]
    masses = three.columns["mass"][three.ranked()]
    assert list(masses) == sorted(masses)


def test_why_three_stages_by_hand() -> None:
    v = why(_req(3), 0.25, 0.22, 0.2, 0.16, 0.14, 0.063)
    m = {c.name: c.margin for c in v.checks}
    # C1 = pi/4 (0.0625 - 0.0484) = 110.74, C2 = pi/4 (0.04 - 0.0256) = 113.10,
    # C3 = pi/4 (0.0196 - 0.003969) = 122.76 cm^2
    C1, C2, C3 = Q * 0.0141, Q * 0.0144, Q * 0.015631
    assert m["annulus"] == pytest.approx(min((C2 - C1) / C2, (C3 - C2) / C3), rel=1e-9)
    # push1: 21 MPa pi/4 0.25^2 = 1030.84 kN against 157.61 kN
    assert m["push1"] == pytest.approx(21e6 * Q * 0.0625 / 157610 - 1, rel=1e-4)
    # stage tubes (Lame: t = 10 mm > r_i/20): 21 (0.0484 + 0.04)/0.0084 = 221.0 MPa,
    # 21 (0.0256 + 0.0196)/0.006 = 158.2 MPa
    assert m["tube1"] == pytest.approx((355 / 1.5) / (21 * 0.0884 / 0.0084) - 1, rel=1e-9)
    assert m["tube2"] == pytest.approx((355 / 1.5) / (21 * 0.0452 / 0.006) - 1, rel=1e-9)
    # closed length: 1059.07/(650 + 250) - 1 = 0.1767; stroke 1950/1845.14 - 1 = 0.0568
    assert m["closed_length"] == pytest.approx(1059.07 / 900 - 1, abs=1e-4)
    assert m["stroke"] == pytest.approx(1950 / 1845.137 - 1, rel=1e-5)
    # erect: (0.65 B1 + 0.65 B2 + 0.54514 B3)/Q = (0.031907 + 0.020420 + 0.008392)/1.125e-3 = 53.97 s
    # lower: (0.65 C1 + 0.65 C2 + 0.54514 C3)/q = (0.0071982 + 0.0073513 + 0.0066919)/5e-4 = 42.48 s
    assert v.metrics["t_erect"] == pytest.approx(53.97, abs=0.01)
    assert v.metrics["t_lower"] == pytest.approx(42.48, abs=0.01)
    assert v.feasible and not v.warnings
    assert len(v.checks) == len(nscreen.stage_checks(3)) == 17


def test_a_requirement_moves_its_check() -> None:
    d = [[x] for x in (0.25, 0.22, 0.2, 0.16, 0.14, 0.063)]
    long_dead = screen(_req(3, stroke={"dead_length": "500 mm"}), *d)
    # 1059.07/(650 + 500) - 1 = -0.0791: the strokes no longer fit between the hinges
    assert long_dead.columns["margin_closed_length"][0] == pytest.approx(1059.07 / 1150 - 1, abs=1e-4)
    assert not long_dead.passes("closed_length")[0] and long_dead.passes("stroke")[0]
    tight = screen(_req(3, walls={"barrel_outer_max": "270 mm"}), *d)
    assert not tight.passes("envelope")[0]  # the barrel is 274 mm
    thrust = screen(_req(3, buckling={"load": "thrust"}), *d)
    # stage-3 thrust 21 MPa pi/4 0.14^2 = 323.27 kN is the compressive load
    assert thrust.columns["buckling_load"][0] == pytest.approx(21e6 * Q * 0.0196, rel=1e-12)


def test_why_refuses_the_wrong_diameters() -> None:
    with pytest.raises(DesignError, match=r"diameters: expected 6 \(d1 \.\. d6\) for stages = 3, got 4"):
        why(_req(3), 0.25, 0.22, 0.2, 0.16)
    with pytest.raises(DesignError, match="d5"):
        why(_req(3), 0.25, 0.22, 0.2, 0.16, 0.17, 0.063)


def test_four_stages_screen_the_nearest_nestings() -> None:
    s = screen(_req(4), near=10)
    assert s.space is not None and s.space.relaxed and s.space.meeting == 0
    assert len(s) >= nscreen.RELAXED_POOL and not s.feasible.any()
    assert not s.passes("annulus").any()
    assert np.all(s.columns["margin_annulus"] >= s.space.threshold - 1e-12)
    closest = [s.verdict(int(i)) for i in s.closest(3)]
    assert all({"lambda", "annulus"} <= {c.name for c in v.failed} for v in closest)


def test_walls_too_thick_for_any_nesting() -> None:
    s = screen(_req(3, walls={"tube_min": "500 mm"}))
    assert len(s) == 0 and s.space is not None and s.space.nestings == 0
    assert s.ranked().size == 0 and s.closest(5).size == 0
