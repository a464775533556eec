"""dathc.model.components.cylinder: volumes (Eqs. 21-24), pressure forces (Eqs. 1-2), friction (Eqs. 27-28),
end stops (Eqs. 29-30) and CylinderParameters.

Worked on Table 3's case 8: d = 220, 200, 140, 80 mm, so
S1 = pi/4 (0.22^2 - 0.14^2) = pi/4 * 0.0288 = 2.2619467e-2 m^2, S2 = pi/4 (0.22^2 - 0.20^2) = pi/4 * 0.0084
= 6.5973446e-3, S3 = pi/4 * 0.14^2 = 1.5393804e-2, S4 = pi/4 (0.14^2 - 0.08^2) = pi/4 * 0.0132 = 1.0367256e-2.
Strokes (Table 1): x1max = 0.911 m, x12max = 0.848 m.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dathc.errors import DesignError
from dathc.model.components.cylinder import (
    CylinderParameters,
    chamber_volumes,
    displacement_flows,
    friction,
    hydraulic_force,
    stop_force,
)
from dathc.model.constraint import areas

Q = math.pi / 4
S1, S2, S3, S4 = Q * 0.0288, Q * 0.0084, Q * 0.0196, Q * 0.0132
V10 = 0.5e-3
V20 = 0.911 * S2 + 0.848 * S4 + 0.5e-3  # 6.010181e-3 + 8.791433e-3 + 5e-4 = 1.5301614e-2 m^3


# The paper's two-stage forms (Eqs. 1-2, 21-24) of the array functions: bores B = (S1 + S3, S3),
# pistons A = (S1, S3), annuli C = (S2, S4).
def volumes(x1: float, x2: float, S1: float, S2: float, S3: float, S4: float, V10: float, V20: float):  # type: ignore[no-untyped-def]
    return chamber_volumes(np.array([x1, x2]), np.array([S1 + S3, S3]), np.array([S2, S4]), V10, V20)


def volume_rates(v1: float, v2: float, S1: float, S2: float, S3: float, S4: float):  # type: ignore[no-untyped-def]
    return displacement_flows(np.array([v1, v2]), np.array([S1, S3]), np.array([S2, S4]))


def hydraulic_forces(p1: float, p2: float, S1: float, S2: float, S3: float, S4: float):  # type: ignore[no-untyped-def]
    piston, annulus = np.array([S1, S3]), np.array([S2, S4])
    return hydraulic_force(0, p1, p2, piston, annulus), hydraulic_force(1, p1, p2, piston, annulus)


K, C, DC = 1e9, 2e6, 1e-4  # stop stiffness, damping, damping ramp (defaults)


@pytest.fixture(scope="module")
def case8() -> CylinderParameters:
    return CylinderParameters(diameters=(0.220, 0.200, 0.140, 0.080))


def test_areas_of_case_8(case8: CylinderParameters) -> None:
    a = areas(*case8.diameters)
    assert (a.S1, a.S2, a.S3, a.S4) == pytest.approx((S1, S2, S3, S4), rel=1e-12)
    assert (a.S1, a.S2, a.S3, a.S4) == pytest.approx(
        (2.2619467e-2, 6.5973446e-3, 1.5393804e-2, 1.0367256e-2), rel=1e-7, abs=0
    )


def test_defaults_and_retracted_volumes(case8: CylinderParameters) -> None:
    assert (case8.strokes, case8.masses) == ((0.911, 0.848), (120.0, 60.0))
    assert case8.V10 == V10
    assert case8.V20 == pytest.approx(V20, rel=1e-12)
    assert case8.V20 == pytest.approx(1.5301614e-2, rel=1e-7)


def test_volumes_eqs_22_24() -> None:
    # fully retracted: V1 = V10, V2 = V20
    assert volumes(0.0, 0.0, S1, S2, S3, S4, V10, V20) == pytest.approx((V10, V20), rel=1e-15)
    # stage 1 out 0.5 m carrying stage 2 (x2 = x1): V1 = 0.5 (S1 + S3) + V10 = 0.5 * pi/4 * 0.0484 + 5e-4
    #   = 1.9006636e-2 + 5e-4; V2 = -0.5 S2 + V20
    V1, V2 = volumes(0.5, 0.5, S1, S2, S3, S4, V10, V20)
    assert V1 == pytest.approx(0.5 * Q * 0.0484 + V10, rel=1e-12)
    assert V1 == pytest.approx(1.9506636e-2, rel=1e-7)
    assert V2 == pytest.approx(V20 - 0.5 * S2, rel=1e-12)
    # fully extended (x1 = 0.911, x2 = 0.911 + 0.848): the rod side is down to its dead volume
    V1, V2 = volumes(0.911, 1.759, S1, S2, S3, S4, V10, V20)
    assert V2 == pytest.approx(0.5e-3, rel=1e-9)
    assert V1 == pytest.approx(0.911 * (S1 + S3) + 0.848 * S3 + V10, rel=1e-12)
    assert V1 == pytest.approx(4.8184036e-2, rel=1e-7)


def test_volume_rates_eqs_21_23() -> None:
    # stage 1 extending with stage 2 at 20 mm/s: dV1 = 0.02 (S1 + S3) = 0.02 * 3.8013271e-2 = 7.6026542e-4,
    # dV2 = -0.02 S2 = -1.3194689e-4 m^3/s
    dV1, dV2 = volume_rates(0.02, 0.02, S1, S2, S3, S4)
    assert dV1 == pytest.approx(7.6026542e-4, rel=1e-7)
    assert dV2 == pytest.approx(-0.02 * S2, rel=1e-12)
    # stage 2 alone at 30 mm/s: dV1 = 0.03 S3, dV2 = -0.03 S4
    assert volume_rates(0.0, 0.03, S1, S2, S3, S4) == pytest.approx((0.03 * S3, -0.03 * S4), rel=1e-12)


def test_volume_rates_are_the_time_derivative_of_the_volumes() -> None:
    x1, x2, v1, v2, dt = 0.3, 0.5, 0.013, -0.021, 1e-4
    a = volumes(x1, x2, S1, S2, S3, S4, V10, V20)
    b = volumes(x1 + v1 * dt, x2 + v2 * dt, S1, S2, S3, S4, V10, V20)
    rates = volume_rates(v1, v2, S1, S2, S3, S4)
    assert ((b[0] - a[0]) / dt, (b[1] - a[1]) / dt) == pytest.approx(rates, rel=1e-8)


def test_hydraulic_forces_eqs_1_2() -> None:
    # p1 = 10 MPa, p2 = 1 MPa: stage 1 p1 S1 + p2 (S4 - S2) = 226194.67 + 3769.91 = 229964.58 N;
    # stage 2 p1 S3 - p2 S4 = 153938.04 - 10367.26 = 143570.78 N
    F1, F2 = hydraulic_forces(10e6, 1e6, S1, S2, S3, S4)
    assert F1 == pytest.approx(10e6 * S1 + 1e6 * S4 - 1e6 * S2, rel=1e-12)
    assert (F1, F2) == pytest.approx((229964.582, 143570.784), rel=1e-8)
    # the relief pressure on piston 2 alone: 21e6 * 1.5393804e-2 = 323269.9 N
    assert hydraulic_forces(21e6, 0.0, S1, S2, S3, S4)[1] == pytest.approx(323269.88, rel=1e-7)


def test_friction_at_typical_speeds() -> None:
    # v = 30 mm/s >> v_s: F_coul tanh(30) + k_f v = 2000 + 1e4 * 0.03 = 2300 N, Eq. 27's F_coul + k_f v
    assert friction(0.03, 2000.0, 1e4, 1e-3) == pytest.approx(2000.0 + 1e4 * 0.03, rel=1e-12)
    assert friction(0.03, 2000.0, 1e4, 1e-3) == pytest.approx(2300.0, rel=1e-12)
    # opposite direction: the Coulomb part follows the sign of the velocity (model.md departure from Eq. 27)
    assert friction(-0.03, 2000.0, 1e4, 1e-3) == pytest.approx(-2300.0, rel=1e-12)
    # stage 2's seal, v_rel = 10 mm/s: 1500 + 100 = 1600 N
    assert friction(0.01, 1500.0, 1e4, 1e-3) == pytest.approx(1600.0, rel=1e-8)


def test_friction_smoothing_near_zero() -> None:
    assert friction(0.0, 2000.0, 1e4, 1e-3) == 0.0
    # v = v_s: 2000 tanh(1) + 1e4 * 1e-3 = 2000 * 0.76159416 + 10 = 1533.1883 N
    assert friction(1e-3, 2000.0, 1e4, 1e-3) == pytest.approx(2000 * 0.7615941559557649 + 10, rel=1e-12)
    assert friction(1e-3, 2000.0, 1e4, 1e-3) == pytest.approx(1533.1883, rel=1e-8)
    # slope at zero is finite: F_coul / v_s + k_f = 2e6 + 1e4 N s/m
    h = 1e-9
    assert (friction(h, 2000.0, 1e4, 1e-3) - friction(-h, 2000.0, 1e4, 1e-3)) / (2 * h) == pytest.approx(
        2000.0 / 1e-3 + 1e4, rel=1e-6, abs=0
    )


def test_no_stop_force_between_the_stops() -> None:
    # at touch (x = 0 or x_max) and just short of it, whichever way the stage moves: zero
    for x, v in ((0.0, 0.5), (0.0, -1.0), (0.45, -0.2), (0.911, 0.5), (0.911, -1.0), (0.9105, -1.0), (5e-4, 1.0)):
        assert stop_force(x, v, 0.911, K, C, DC) == 0.0


def test_outer_stop_continuous_at_touch() -> None:
    """Eq. 29 with full damping from first touch would jump by c v = 2e6 * 0.5 = 1e6 N; the ramp makes it continuous.

    At 1e-9 m penetration and 0.5 m/s: -(1e9 * 1e-9 + 2e6 * (1e-9 / 1e-4) * 0.5) = -(1 + 10) = -11 N.
    """
    f = stop_force(0.911 + 1e-9, 0.5, 0.911, K, C, DC)
    assert f == pytest.approx(-(1.0 + 10.0), rel=1e-5)
    assert abs(f) < 1e-4 * C * 0.5
    # and it goes to zero with the penetration
    assert abs(stop_force(0.911 + 1e-12, 0.5, 0.911, K, C, DC)) < 0.1


def test_outer_stop_in_and_beyond_the_damping_ramp() -> None:
    # d = 5e-5 m (half the ramp), v = 0.1 m/s: -(1e9 * 5e-5 + 2e6 * 0.5 * 0.1) = -(5e4 + 1e5) = -1.5e5 N
    assert stop_force(0.911 + 5e-5, 0.1, 0.911, K, C, DC) == pytest.approx(-1.5e5, rel=1e-6)
    # d = 2e-4 m (past the ramp): Eq. 29's full law, -(K d + c v) = -(2e5 + 2e5) = -4e5 N
    assert stop_force(0.911 + 2e-4, 0.1, 0.911, K, C, DC) == pytest.approx(-(1e9 * 2e-4 + 2e6 * 0.1), rel=1e-6)
    # static: only the spring, 1 mm -> -1e6 N
    assert stop_force(0.912, 0.0, 0.911, K, C, DC) == pytest.approx(-1e6, rel=1e-6)


def test_stop_force_continuous_at_the_end_of_the_ramp() -> None:
    h = 1e-12
    a = stop_force(0.911 + DC - h, 0.1, 0.911, K, C, DC)
    b = stop_force(0.911 + DC + h, 0.1, 0.911, K, C, DC)
    assert a == pytest.approx(b, rel=1e-6)
    assert b == pytest.approx(-(1e9 * 1e-4 + 2e6 * 0.1), rel=1e-6)  # -3e5 N


def test_inner_stop() -> None:
    # x = -2e-4 m moving in at 0.1 m/s: +(K d - c v) = 2e5 + 2e5 = +4e5 N (outward)
    assert stop_force(-2e-4, -0.1, 0.911, K, C, DC) == pytest.approx(4e5, rel=1e-6)
    # x = -5e-5, v = -0.1: 5e4 + 2e6 * 0.5 * 0.1 = 1.5e5 N
    assert stop_force(-5e-5, -0.1, 0.911, K, C, DC) == pytest.approx(1.5e5, rel=1e-6)


def test_stop_pushes_never_pulls() -> None:
    # rebounding fast off the outer stop: -(1e9 * 1e-5 + 2e6 * 0.1 * (-1)) = +1.9e5 would pull -> clipped to 0
    assert stop_force(0.911 + 1e-5, -1.0, 0.911, K, C, DC) == 0.0
    # off the inner stop: 1e4 - 2e6 * 0.1 * 1 = -1.9e5 -> 0
    assert stop_force(-1e-5, 1.0, 0.911, K, C, DC) == 0.0


def test_paper_sign_of_eq_29_past_the_ramp() -> None:
    # paper's F01 (barrel on piston 1, inward positive) = K01 (x1 - x1max) + c01 v = minus the module's outward force
    x1, v1 = 0.911 + 3e-4, 0.05
    paper = 1e9 * (x1 - 0.911) + 2e6 * v1
    assert stop_force(x1, v1, 0.911, K, C, DC) == pytest.approx(-paper, rel=1e-6)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"diameters": (0.22, 0.2, 0.14, 0.15)}, r"^d4 = 150 mm must be smaller than d3 = 140 mm$"),
        ({"diameters": (0.22, 0.2, 0.2, 0.08)}, r"^d3 = 200 mm must be smaller than d2 = 200 mm \(rod 1 is a tube"),
        ({"diameters": (math.nan, 0.2, 0.14, 0.08)}, r"^d1 = nan must be finite$"),
        ({"masses": (0.0, 60.0)}, r"^cylinder\.masses\[0\] = 0 must be greater than zero$"),
        ({"strokes": (0.911, -0.848)}, r"^cylinder\.strokes\[1\] = -0\.848 must be greater than zero$"),
        ({"v_s": 0.0}, r"^cylinder\.v_s = 0 must be greater than zero$"),
        ({"delta_c": math.inf}, r"^cylinder\.delta_c = inf must be finite$"),
        ({"V_dead2": 0.0}, r"^cylinder\.V_dead2 = 0 must be greater than zero$"),
    ],
)
def test_validation_names_the_field(kw: dict[str, object], match: str) -> None:
    args = {"diameters": (0.220, 0.200, 0.140, 0.080)} | kw
    with pytest.raises(DesignError, match=match) as info:
        CylinderParameters(**args)  # type: ignore[arg-type]
    assert "\n" not in str(info.value)


def test_frozen(case8: CylinderParameters) -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        case8.masses = (1.0, 1.0)  # type: ignore[misc]


# Three stages: d = 250, 240, 200, 180, 160, 110 mm (the verification rig of dathc.model.tables).
# B = pi/4 (0.0625, 0.04, 0.0256) = (4.9087385e-2, 3.1415927e-2, 2.0106193e-2) m^2,
# A = pi/4 (0.0625 - 0.04, 0.04 - 0.0256, 0.0256) = (1.7671459e-2, 1.1309734e-2, 2.0106193e-2),
# C = pi/4 (0.0625 - 0.0576, 0.04 - 0.0324, 0.0256 - 0.0121) = (3.8484510e-3, 5.9690260e-3, 1.0602875e-2).
THREE = CylinderParameters(
    diameters=(0.250, 0.240, 0.200, 0.180, 0.160, 0.110), strokes=(0.65, 0.65, 0.65), masses=(100.0, 70.0, 60.0)
)


def test_three_stage_arrays() -> None:
    arr = THREE.stage_arrays()
    assert arr["bore"] == pytest.approx([4.9087385e-2, 3.1415927e-2, 2.0106193e-2], rel=1e-7)
    assert arr["piston"] == pytest.approx([1.7671459e-2, 1.1309734e-2, 2.0106193e-2], rel=1e-7)
    assert arr["annulus"] == pytest.approx([3.8484510e-3, 5.9690260e-3, 1.0602875e-2], rel=1e-7)
    assert THREE.V20 == pytest.approx(0.65 * (3.8484510e-3 + 5.9690260e-3 + 1.0602875e-2) + 0.5e-3, rel=1e-7)
    assert THREE.coulomb_friction == (2000.0, 1500.0, 1500.0) and THREE.stop_stiffness == (1e9,) * 3


def test_three_stage_volumes_and_forces() -> None:
    arr = THREE.stage_arrays()
    x = np.array([0.65, 0.9, 1.0])  # stage 1 out, stage 2 0.25 m in stage 1, stage 3 0.1 m in stage 2
    V1, V2 = chamber_volumes(x, arr["bore"], arr["annulus"], 0.5e-3, THREE.V20)
    assert V1 == pytest.approx(0.65 * 4.9087385e-2 + 0.25 * 3.1415927e-2 + 0.1 * 2.0106193e-2 + 0.5e-3, rel=1e-7)
    assert V2 == pytest.approx(THREE.V20 - 0.65 * 3.8484510e-3 - 0.25 * 5.9690260e-3 - 0.1 * 1.0602875e-2, rel=1e-7)
    # p1 = 10 MPa, p2 = 1 MPa: stage k gets p1 A_k - p2 C_k + p2 C_(k+1)
    F = [hydraulic_force(k, 10e6, 1e6, arr["piston"], arr["annulus"]) for k in range(3)]
    assert F == pytest.approx(
        [176714.59 - 3848.451 + 5969.026, 113097.34 - 5969.026 + 10602.875, 201061.93 - 10602.875]
    )
    # the rates are the derivative of the volumes
    v = np.array([0.01, 0.03, -0.02])
    dt = 1e-6
    a = chamber_volumes(x, arr["bore"], arr["annulus"], 0.5e-3, THREE.V20)
    b = chamber_volumes(x + v * dt, arr["bore"], arr["annulus"], 0.5e-3, THREE.V20)
    rates = displacement_flows(v, arr["piston"], arr["annulus"])
    assert rates == pytest.approx(((b[0] - a[0]) / dt, (b[1] - a[1]) / dt), rel=1e-6)


def test_the_stage_forces_balance_a_rigid_cylinder() -> None:
    """All stages locked together: the net pressure force is p1 B_1 - p2 C_1, the two-stage Eq. 1 + Eq. 2."""
    arr = THREE.stage_arrays()
    total = sum(hydraulic_force(k, 7e6, 2e6, arr["piston"], arr["annulus"]) for k in range(3))
    assert total == pytest.approx(7e6 * arr["bore"][0] - 2e6 * arr["annulus"][0], rel=1e-12)


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"strokes": ()}, r"^cylinder\.strokes: give 3 values, one per stage \(no default for 3 stages\)$"),
        ({"masses": (1.0, 2.0)}, r"^cylinder\.masses: expected 3 values \(one per stage\), got 2$"),
        ({"coulomb_friction": (1.0, -2.0, 1.0)}, r"^cylinder\.coulomb_friction\[1\] = -2 must be greater than zero$"),
        ({"diameters": (0.25, 0.24, 0.2, 0.21, 0.16, 0.11)}, r"^d4 = 210 mm must be smaller than d3 = 200 mm"),
    ],
)
def test_three_stage_validation_names_the_field(kw: dict[str, object], match: str) -> None:
    args: dict[str, object] = {
        "diameters": THREE.diameters,
        "strokes": THREE.strokes,
        "masses": THREE.masses,
    } | kw
    with pytest.raises(DesignError, match=match):
        CylinderParameters(**args)  # type: ignore[arg-type]


def test_two_stages_are_n_equals_2(case8: CylinderParameters) -> None:
    """One dialect: the paper's cylinder is N = 2 of the stage tuples, with no two-stage names of its own
    (the system file's d1, x1max, m1 ... are keys of those tuples, tests/unit/io)."""
    assert case8.n_stages == 2 and case8.diameters == (0.22, 0.2, 0.14, 0.08)
    for name in ("two_stage", "areas", "d1", "d4", "x1max", "x12max", "m1", "m2"):
        assert not hasattr(CylinderParameters, name), name
