"""The envelope criterion (dathc.model.envelope): the paper's Eq. 3 kept whole, checked symbolically,
against the frictionless N-stage form (D9), against the 48 paper runs, and for convergence."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp_
from hypothesis import given, settings
from hypothesis import strategies as st

from dathc import paper
from dathc.assess.proof import lambdas, valid_designs
from dathc.model import nstage
from dathc.model.components.beam import BeamParameters
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.envelope import contact_margin, envelope, group_load, seat_senses, start_thresholds
from dathc.model.system import SystemParameters
from dathc.model.tables import load_geometry


def test_two_stage_margin_is_the_papers_eq3_solved_for_F12() -> None:
    """Eqs. 1 and 2 (F01 = 0, no inertia, f12 = 0 at the seat) solved for p1 and F12 give exactly the
    envelope's contact force with p1 from the group balance, in extension (f01 inward, as the paper's
    sign) and in retraction (f01 outward)."""
    p1, p2, F, F12, f01, Fg1, Fg2 = sp_.symbols("p1 p2 F F12 f01 Fg1 Fg2")
    S1, S2, S3, S4 = sp_.symbols("S1 S2 S3 S4", positive=True)
    eq1 = sp_.Eq(p1 * S3 + F12, p2 * S4 + Fg2 + F)  # Eq. 1, f12 = 0, F_a2 = 0
    eq2 = sp_.Eq(p1 * S1 + p2 * S4, p2 * S2 + F12 + f01 + Fg1)  # Eq. 2 with the reactions, F01 = F_a1 = 0
    sol = sp_.solve([eq1, eq2], [p1, F12], dict=True)[0]
    # the paper's Eq. 3 rearranged: F12 (S1 + S3) = F S1 - p2 [S2 S3 - (S1 + S3) S4] - (f01 + Fg1) S3 + Fg2 S1
    eq3 = (F * S1 - p2 * (S2 * S3 - (S1 + S3) * S4) - (f01 + Fg1) * S3 + Fg2 * S1) / (S1 + S3)
    assert sp_.simplify(sol[F12] - eq3) == 0
    for extend in (True, False):
        f = sp_.Symbol("f", positive=True)
        load = group_load(F, Fg1 + Fg2, f, extend)  # p1 (S1 + S3) - p2 S2 = load
        p1_group = (load + p2 * S2) / (S1 + S3)
        ours = contact_margin(F, Fg2, p1_group, p2, S3, S4)
        theirs = sol[F12].subs(f01, f if extend else -f)
        assert sp_.simplify(ours - theirs) == 0


@settings(max_examples=60, deadline=None)
@given(
    d=st.lists(st.floats(0.02, 0.4), min_size=6, max_size=6, unique=True),
    F=st.floats(-3e5, 3e5),
    p2=st.floats(0.0, 3e7),
)
def test_frictionless_weightless_margin_is_D9(d: list[float], F: float, p2: float) -> None:
    """With no weight and no friction the contact force is the N-stage constraint's D9 for every
    contact of a moving group (docs/constraint.md)."""
    diam = sorted(d, reverse=True)
    a = nstage.stage_areas(diam)
    for j in range(a.n_stages - 1):
        p1 = (group_load(F, 0.0, 0.0, True) + p2 * a.annulus[j]) / a.bore[j]
        for k in range(j + 1, a.n_stages):
            ours = contact_margin(F, 0.0, p1, p2, a.bore[k], a.annulus[k])
            assert ours == pytest.approx(nstage.group_contact(a, j + 1, k + 1, F, p2), rel=1e-9, abs=1e-6)


@pytest.fixture(scope="module")
def study(paper_study: list) -> list:  # type: ignore[type-arg]
    return paper_study  # paper.study(), simulated once per session (tests/conftest.py)


def test_envelope_agrees_with_every_erected_paper_run(study) -> None:  # type: ignore[no-untyped-def]
    """Tables 3-4: the envelope's verdict is the simulation's in all 45 erected runs; it calls cases 6
    and 7 (lambda = -0.94, -1.04) safe and 1-5 unsafe, where lambda < -1 calls case 6 unsafe."""
    erected = 0
    for res in study:
        s = res.summary
        env = envelope(paper.system(s["case"], s["load"]))
        if s["erected"]:
            erected += 1
            assert env.cannot_float == (not s["overspeed_descent"]), (s["case"], s["load"], env.margin)
        assert env.cannot_float == (s["case"] >= 6), (s["case"], s["load"])
    assert erected == 45


def test_the_margin_converges_with_the_angle_grid() -> None:
    sp = paper.system(6, "F3")
    coarse, fine = envelope(sp, 31).margin, envelope(sp, 241).margin
    assert fine == pytest.approx(coarse, rel=0.02)
    assert envelope(sp, 121).margin == pytest.approx(fine, rel=0.005)


def test_start_sequence_of_the_paper_designs() -> None:
    """At the top the innermost stage starts first unless an outer annulus is larger by enough: cases 1-5
    (S2 > S4 by 25-135 cm^2) start with stage 1, 6-12 with stage 2."""
    for case in range(1, 13):
        sp = paper.system(case, "F1")
        thr = start_thresholds(sp)
        assert (thr[0] > thr[1]) == (case <= 5), case
        assert seat_senses(sp)[0] == (-1.0 if case <= 5 else 1.0)


def test_lambda_below_minus_one_always_cannot_float() -> None:
    """Property over every standard design the proof draws from, with lambda < -1, under the lightest and
    the heaviest beam: the envelope (real load, friction, weights, pressures) never calls it unsafe,
    as the paper's derivation says (the constraint is sufficient)."""
    designs = valid_designs()
    lam = lambdas(*designs.T)
    rng = np.random.default_rng(3)
    chosen = designs[lam < -1.0]
    chosen = chosen[rng.choice(len(chosen), size=min(60, len(chosen)), replace=False)]
    for d in chosen:
        for load in ("F1", "F4"):
            cyl = CylinderParameters(diameters=tuple(float(x) for x in d))
            rig = SystemParameters(cylinder=cyl, beam=BeamParameters(**load_geometry(load)))
            assert envelope(rig).cannot_float, (d, load)


def test_margin_reports_where_and_the_pressures() -> None:
    env = envelope(paper.system(5, "F1"))
    w = env.worst["retract"]
    assert w is not None and w.phase == "retract" and (w.group, w.seated) == (1, 2)
    assert 0.0 <= w.phi <= math.pi / 2 + 1e-9
    assert 15e6 < w.p2 < 25e6  # the rod side sits near the relief setting while lowering
    assert env.margin == w.margin and not env.cannot_float
    phis, margins = env.curves["retract"]
    assert phis.size == margins.size > 10 and margins.min() == pytest.approx(w.margin)


def _reference_rigs() -> dict[str, SystemParameters]:
    """The rigs of envelope_bisection.json, by its keys."""
    from dataclasses import replace

    from dathc.model.rigs import paper_system, three_stage_rig

    rigs = {f"{c}/{load}": paper_system(c, load) for c in range(1, 13) for load in ("F1", "F2", "F3", "F4")}
    rigs["three-stage"] = three_stage_rig()
    for c in (1, 3, 8, 12):
        rigs[f"{c}/F1/pilot_check"] = replace(paper_system(c, "F1"), holding="pilot_check")
    rigs["three-stage/pilot_check"] = replace(three_stage_rig(), holding="pilot_check")
    return rigs


def test_brent_roots_give_the_bisections_margins() -> None:
    """The roots are found by Brent's method now: every rig's worst margin, its angle, pressures and speed
    are those the 60-step bisections gave (envelope_bisection.json, recorded before the change) to 1e-9
    relative, for both valve kinds and three stages."""
    import json
    from pathlib import Path

    ref = json.loads((Path(__file__).parent / "envelope_bisection.json").read_text())
    rigs = _reference_rigs()
    assert set(rigs) == set(ref) - {"_about"}
    for name, sp in rigs.items():
        env = envelope(sp)
        for phase in ("extend", "retract"):
            w, want = env.worst[phase], ref[name][phase]
            if want is None:
                assert w is None, (name, phase)
                continue
            assert w is not None, (name, phase)
            got = [w.margin, w.phi, w.p1, w.p2, w.speed]
            assert got == pytest.approx(want, rel=1e-9, abs=1e-9), (name, phase)


def test_operating_points_is_operating_point_at_each_load() -> None:
    from dathc.model.envelope import circuit_arrays
    from dathc.model.quasistatic import POINT, operating_point, operating_points

    sp = paper.system(8, "F1")
    sup, edge, kind, blk = circuit_arrays(sp)
    a = sp.cylinder.stage_areas
    loads = np.linspace(-2e5, 4e5, 13)
    for extend, u in ((True, max(sp.command.values)), (False, min(sp.command.values))):
        rows = operating_points(loads, a.bore[0], a.annulus[0], u, extend, sup, edge, kind, blk)
        assert rows.shape == (loads.size, len(POINT))
        for load, row in zip(loads, rows, strict=True):
            assert np.array_equal(row, operating_point(load, a.bore[0], a.annulus[0], u, extend, sup, edge, kind, blk))
