"""dathc.model.components.beam: hinge geometry (Eqs. 32-35), cylinder kinematics, the load (Eq. 31, corrected) and
BeamParameters, against the paper's Tables 2 and 4.

The hand computation rotates the rod-end hinge o2 (and og) about o by phi, independently of the module's
law-of-cosines form: L(phi) = |R(phi) o2 - o1|, dL/dphi = (o1 x R o2) / L (the z-component of the cross
product), d2L/dphi2 = (o1 . R o2 - (dL/dphi)^2) / L, and the weight's moment about o is G x_g(phi).
Table 2 (load F1): o1 = (800, -961) mm, o2 = (2000, 94) mm, og = (3346.52, 458.82) mm, G = 58379.8 N.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from dathc.errors import DesignError
from dathc.model.components.beam import (
    STANDARD_GRAVITY,
    BeamParameters,
    angle_from_length,
    cylinder_inclination,
    cylinder_length,
    geometry,
    gravity_moment,
    load_force,
    moment_arm,
    moment_of_inertia,
    stroke_kinematics,
)
from dathc.model.components.cylinder import stop_force

HALF_PI = math.pi / 2

# Tables 2 and 4 [m, N]: x_o1, y_o1, x_o2, y_o2, x_g, y_g, G (y_o1, y_o2 of Table 2 for every load)
LOADS = {
    "F1": (0.800, -0.961, 2.000, 0.094, 3.34652, 0.45882, 58379.8),
    "F2": (1.000, -0.961, 2.200, 0.094, 3.31314, 0.50795, 1.17e5),
    "F3": (2.200, -0.961, 1.000, 0.094, 3.31314, 0.50795, 1.17e5),
    "F4": (2.400, -0.961, 1.000, 0.094, 3.31314, 0.50795, 1.17e5),
}


def beam(name: str, **kw: float) -> BeamParameters:
    return BeamParameters(*LOADS[name], **kw)


def rotated(x: float, y: float, phi: float) -> tuple[float, float]:
    return x * math.cos(phi) - y * math.sin(phi), x * math.sin(phi) + y * math.cos(phi)


def by_hand(name: str, phi: float) -> dict[str, float]:
    """Kinematics and static load of the beam at ``phi``, from the rotated hinge coordinates."""
    xo1, yo1, xo2, yo2, xg, yg, G = LOADS[name]
    x2, y2 = rotated(xo2, yo2, phi)
    L = math.hypot(x2 - xo1, y2 - yo1)
    L_phi = (xo1 * y2 - yo1 * x2) / L
    L_phiphi = (xo1 * x2 + yo1 * y2 - L_phi**2) / L
    M_g = G * rotated(xg, yg, phi)[0]  # weight G (downward) at horizontal lever x_g(phi)
    return {"L": L, "L_phi": L_phi, "L_phiphi": L_phiphi, "M_g": M_g, "F": M_g / L_phi, "y_o2": y2}


def test_table2_geometry_eqs_32_35() -> None:
    g = geometry(beam("F1"))
    # (34) l1 = sqrt(0.8^2 + 0.961^2) = sqrt(1.563521) = 1.2504083; (35) l2 = sqrt(2^2 + 0.094^2) = sqrt(4.008836)
    assert g.l1 == pytest.approx(math.sqrt(1.563521), rel=1e-12)
    assert g.l2 == pytest.approx(math.sqrt(4.008836), rel=1e-12)
    assert (g.l1, g.l2) == pytest.approx((1.2504083, 2.0022078), rel=1e-7)
    # (33) l12 = sqrt(1.2^2 + 1.055^2) = sqrt(2.553025) = 1.5978188
    assert g.l12 == pytest.approx(math.sqrt(2.553025), rel=1e-12)
    assert g.l12 == pytest.approx(1.5978188, rel=1e-7)
    # (32) l_g = sqrt(3.34652^2 + 0.45882^2) = sqrt(11.1991961 + 0.2105158) = 3.3778265
    assert g.l_g == pytest.approx(math.sqrt(3.34652**2 + 0.45882**2), rel=1e-12)
    assert g.l_g == pytest.approx(3.3778265, rel=1e-7)
    # alpha = angle o1-o-o2: l1 l2 sin(alpha) = o1 x o2 = 0.8 * 0.094 + 0.961 * 2 = 1.9972,
    # l1 l2 cos(alpha) = o1 . o2 = 1.6 - 0.090334 = 1.509666 -> alpha = 52.915 deg
    assert g.l1 * g.l2 * math.sin(g.alpha) == pytest.approx(1.9972, rel=1e-12)
    assert g.l1 * g.l2 * math.cos(g.alpha) == pytest.approx(1.509666, rel=1e-12)
    assert math.degrees(g.alpha) == pytest.approx(52.914, abs=1e-3)
    # theta = elevation of o-og = atan(0.45882 / 3.34652) = 7.807 deg
    assert math.degrees(g.theta) == pytest.approx(math.degrees(math.atan(0.45882 / 3.34652)), rel=1e-12)
    assert math.degrees(g.theta) == pytest.approx(7.807, abs=1e-3)


@pytest.mark.parametrize("name", list(LOADS))
@pytest.mark.parametrize("phi", [0.0, HALF_PI])
def test_length_and_moment_arm_against_rotated_hinges(name: str, phi: float) -> None:
    g, h = geometry(beam(name)), by_hand(name, phi)
    assert float(cylinder_length(phi, g.l1, g.l2, g.alpha)) == pytest.approx(h["L"], rel=1e-12)
    assert float(moment_arm(phi, g.l1, g.l2, g.alpha)) == pytest.approx(h["L_phi"], rel=1e-12)


def test_f1_kinematics_at_0_and_90_deg() -> None:
    """Table 2 by hand.

    phi = 0:  L = sqrt(1.2^2 + 1.055^2) = 1.5978188 m (= l12), dL/dphi = 1.9972 / 1.5978188 = 1.2499540 m.
    phi = 90: R o2 = (-0.094, 2.0), L = sqrt(0.894^2 + 2.961^2) = sqrt(9.566757) = 3.0930175 m,
              dL/dphi = (0.8 * 2.0 - 0.961 * 0.094) / L = 1.509666 / 3.0930175 = 0.4880884 m.
    """
    g = geometry(beam("F1"))
    L = cylinder_length(np.array([0.0, HALF_PI]), g.l1, g.l2, g.alpha)
    Lp = moment_arm(np.array([0.0, HALF_PI]), g.l1, g.l2, g.alpha)
    assert L == pytest.approx([math.sqrt(2.553025), math.sqrt(9.566757)], rel=1e-12)
    assert Lp == pytest.approx([1.9972 / math.sqrt(2.553025), 1.509666 / math.sqrt(9.566757)], rel=1e-12)
    assert L == pytest.approx([1.5978188, 3.0930175], rel=1e-7)
    assert Lp == pytest.approx([1.2499540, 0.4880884], rel=1e-7)


def test_f3_kinematics_at_0_and_90_deg() -> None:
    """Table 4, F3: o1 = (2200, -961) mm, o2 = (1000, 94) mm.

    phi = 0:  L = sqrt(1.2^2 + 1.055^2) = 1.5978188 m, dL/dphi = (2.2 * 0.094 + 0.961 * 1.0) / L = 1.1678 / L
              = 0.7308713 m.
    phi = 90: R o2 = (-0.094, 1.0), L = sqrt(2.294^2 + 1.961^2) = sqrt(9.107957) = 3.0179392 m,
              dL/dphi = (2.2 * 1.0 - 0.961 * 0.094) / L = 2.109666 / L = 0.6990419 m.
    """
    g = geometry(beam("F3"))
    assert cylinder_length(np.array([0.0, HALF_PI]), g.l1, g.l2, g.alpha) == pytest.approx(
        [1.5978188, 3.0179392], rel=1e-7, abs=0
    )
    assert moment_arm(np.array([0.0, HALF_PI]), g.l1, g.l2, g.alpha) == pytest.approx(
        [1.1678 / 1.5978188, 2.109666 / 3.0179392], rel=1e-7, abs=0
    )


def test_stroke_to_upright_fits_the_cylinder() -> None:
    # F1: 3.0930175 - 1.5978188 = 1.4951987 m of the 0.911 + 0.848 = 1.759 m stroke (docs/model.md: 1495 mm)
    assert by_hand("F1", HALF_PI)["L"] - by_hand("F1", 0.0)["L"] == pytest.approx(1.4951987, rel=1e-7)
    g = geometry(beam("F1"))
    stroke = float(cylinder_length(HALF_PI, g.l1, g.l2, g.alpha) - cylinder_length(0.0, g.l1, g.l2, g.alpha))
    assert stroke == pytest.approx(1.4951987, rel=1e-7)
    assert stroke < 0.911 + 0.848


@pytest.mark.parametrize("name", list(LOADS))
@pytest.mark.parametrize("phi", [0.0, math.radians(30.0), math.radians(60.0), HALF_PI])
def test_static_load_against_rotated_hinges(name: str, phi: float) -> None:
    # F dL/dphi = G x_g(phi): moment balance about o with phi'' = 0
    h = by_hand(name, phi)
    assert float(load_force(phi, 0.0, beam(name))) == pytest.approx(h["F"], rel=1e-12)
    g = geometry(beam(name))
    assert float(gravity_moment(phi, LOADS[name][6], g.l_g, g.theta)) == pytest.approx(h["M_g"], rel=1e-12)


def test_f1_load_at_0_and_90_deg() -> None:
    """phi = 0:  F = G x_g / L_phi = 58379.8 * 3.34652 / 1.2499540 = 195369.2 / 1.2499540 = 156301.1 N (compression).
    phi = 90: F = -G y_g / L_phi = -58379.8 * 0.45882 / 0.4880884 = -26785.8 / 0.4880884 = -54879.0 N (tension:
    og is 458.82 mm beyond the vertical through o)."""
    b = beam("F1")
    F = load_force(np.array([0.0, HALF_PI]), np.zeros(2), b)
    assert F == pytest.approx([58379.8 * 3.34652 / 1.2499540, -58379.8 * 0.45882 / 0.4880884], rel=1e-7)
    assert F == pytest.approx([156301.09, -54879.03], rel=1e-7)


def test_f3_load_at_0_and_90_deg() -> None:
    # 1.17e5 * 3.31314 / 0.7308713 = 530377.0 N; -1.17e5 * 0.50795 / 0.6990419 = -85016.6 N
    F = load_force(np.array([0.0, HALF_PI]), np.zeros(2), beam("F3"))
    assert F == pytest.approx([530377.04, -85016.58], rel=1e-7)


def test_corrected_eq31_equals_the_printed_one_at_phi_0_static() -> None:
    """Printed Eq. 31 with phi'' = 0: G l_g cos(theta) l12 / (l1 l2 sin(alpha))
    = 58379.8 * 3.34652 * 1.5978188 / 1.9972 = 156301.1 N.

    The corrected form uses L(phi) (docs/model.md); at phi = 0, L = l12 and the two agree. At 90 deg they
    differ by L(90)/l12 = 3.0930175 / 1.5978188 = 1.9358, the documented departure.
    """
    b = beam("F1")
    printed_0 = 58379.8 * 3.34652 * 1.5978188 / 1.9972
    assert float(load_force(0.0, 0.0, b)) == pytest.approx(printed_0, rel=1e-7)
    printed_90 = -58379.8 * 0.45882 * 1.5978188 / 1.509666
    assert float(load_force(HALF_PI, 0.0, b)) == pytest.approx(printed_90 * 3.0930175 / 1.5978188, rel=1e-7)


def test_assumed_moment_of_inertia() -> None:
    # J = (4/3) (G/g) l_g^2: F1 4/3 * 58379.8 / 9.80665 * 11.4097119 = 90563.9 kg m^2 (docs/model.md 9.06e4);
    # F2-F4 4/3 * 1.17e5 / 9.80665 * 11.2349... = 178720.1 kg m^2 (1.79e5)
    assert STANDARD_GRAVITY == 9.80665
    l_g2 = 3.34652**2 + 0.45882**2
    assert moment_of_inertia(58379.8, math.sqrt(l_g2)) == pytest.approx(
        4 / 3 * 58379.8 / 9.80665 * l_g2, rel=1e-12, abs=0
    )
    assert beam("F1").inertia == pytest.approx(90563.95, rel=1e-7)
    assert beam("F2").inertia == pytest.approx(178720.15, rel=1e-7)
    assert beam("F1", J=1e5).inertia == 1e5


def test_load_with_angular_acceleration() -> None:
    # F1 at phi = 0, phi'' = 0.02 rad/s^2: (90563.95 * 0.02 + 195369.17) / 1.2499540 = 1.9718045e5 / 1.2499540
    # = 157750.17 N
    b = beam("F1")
    J = 4 / 3 * 58379.8 / 9.80665 * (3.34652**2 + 0.45882**2)
    expected = (J * 0.02 + 58379.8 * 3.34652) / (1.9972 / math.sqrt(2.553025))
    assert float(load_force(0.0, 0.02, b)) == pytest.approx(expected, rel=1e-12)
    assert float(load_force(0.0, 0.02, b)) == pytest.approx(157750.17, rel=1e-7)
    # with a given J: (1e5 * -0.5 + 195369.2) / 1.2499540
    assert float(load_force(0.0, -0.5, beam("F1", J=1e5))) == pytest.approx(
        (-5e4 + 58379.8 * 3.34652) / 1.2499540, rel=1e-7, abs=0
    )


def test_angle_from_length_inverts_the_length() -> None:
    g = geometry(beam("F1"))
    assert float(angle_from_length(math.sqrt(2.553025), g.l1, g.l2, g.alpha)) == pytest.approx(0.0, abs=1e-7)
    assert float(angle_from_length(math.sqrt(9.566757), g.l1, g.l2, g.alpha)) == pytest.approx(
        HALF_PI, rel=1e-12, abs=0
    )


def _kin(name: str, x2: float, v2: float) -> tuple[float, float, float, float, float]:
    g = geometry(beam(name))
    L0 = by_hand(name, 0.0)["L"]
    return stroke_kinematics(x2, v2, g.l1, g.l2, g.alpha, L0)


@pytest.mark.parametrize("name", list(LOADS))
def test_stroke_kinematics_at_0_and_90_deg(name: str) -> None:
    h0, h90 = by_hand(name, 0.0), by_hand(name, HALF_PI)
    for x2, phi, h in ((0.0, 0.0, h0), (h90["L"] - h0["L"], HALF_PI, h90)):
        phi_k, dphi, L_phi, L_phiphi, L = _kin(name, x2, 0.03)
        assert phi_k == pytest.approx(phi, abs=1e-7)
        assert L == pytest.approx(h["L"], rel=1e-12)
        assert L_phi == pytest.approx(h["L_phi"], rel=1e-6)
        assert L_phiphi == pytest.approx(h["L_phiphi"], rel=1e-5, abs=1e-7)
        assert dphi == pytest.approx(0.03 / h["L_phi"], rel=1e-6)  # phi' = v2 / L_phi


def test_stroke_kinematics_f1_literals() -> None:
    # phi = 0: L_phiphi = (1.509666 - 1.2499540^2) / 1.5978188 = -0.0329943 m; phi' = 0.03 / 1.2499540 = 0.0240009
    phi, dphi, L_phi, L_phiphi, L = _kin("F1", 0.0, 0.03)
    assert (phi, L) == pytest.approx((0.0, 1.5978188), abs=1e-7)
    assert (dphi, L_phi, L_phiphi) == pytest.approx((0.0240009, 1.2499540, -0.0329943), rel=1e-5)
    # phi = 90 deg: x2 = 1.4951987 m, L_phiphi = (-1.9972 - 0.4880884^2) / 3.0930175 = -0.7227345 m
    phi, dphi, L_phi, L_phiphi, L = _kin("F1", 1.4951987, 0.03)
    assert phi == pytest.approx(HALF_PI, abs=1e-6)
    assert (L_phi, L_phiphi) == pytest.approx((0.4880884, -0.7227345), rel=1e-5)


def test_second_derivative_matches_a_finite_difference_of_the_moment_arm() -> None:
    g = geometry(beam("F2"))
    L0 = float(cylinder_length(0.0, g.l1, g.l2, g.alpha))
    phi0, h = math.radians(40.0), 1e-6
    x2 = float(cylinder_length(phi0, g.l1, g.l2, g.alpha)) - L0
    L_phiphi = stroke_kinematics(x2, 0.0, g.l1, g.l2, g.alpha, L0)[3]
    fd = float(moment_arm(phi0 + h, g.l1, g.l2, g.alpha) - moment_arm(phi0 - h, g.l1, g.l2, g.alpha)) / (2 * h)
    assert L_phiphi == pytest.approx(fd, rel=1e-6)


def test_stroke_kinematics_saturates_beyond_full_reach() -> None:
    # L > l1 + l2: the cosine is clipped to -1, psi = pi, so phi = pi - alpha (finite)
    g = geometry(beam("F1"))
    L0 = math.sqrt(2.553025)
    phi = stroke_kinematics(g.l1 + g.l2 + 0.1 - L0, 0.0, g.l1, g.l2, g.alpha, L0)[0]
    assert phi == pytest.approx(math.pi - g.alpha, rel=1e-12)


def test_cylinder_inclination() -> None:
    # phi = 0: (0.094 + 0.961) / 1.5978188 = 0.6602751; phi = 90: (2.0 + 0.961) / 3.0930175 = 0.9573176
    b = beam("F1")
    g = geometry(b)
    beta2 = math.atan2(0.094, 2.0)
    assert cylinder_inclination(0.0, g.l2, beta2, -0.961, math.sqrt(2.553025)) == pytest.approx(
        1.055 / 1.5978188, rel=1e-7, abs=0
    )
    assert cylinder_inclination(HALF_PI, g.l2, beta2, -0.961, math.sqrt(9.566757)) == pytest.approx(
        0.9573176, rel=1e-7, abs=0
    )
    for phi in (0.3, 1.1):
        h = by_hand("F1", phi)
        assert cylinder_inclination(phi, g.l2, beta2, -0.961, h["L"]) == pytest.approx((h["y_o2"] + 0.961) / h["L"])


def test_upright_stop_and_support_moments() -> None:
    # the beam's stops use the cylinder's one-sided law with K_stop = 1e9 N m/rad, c_stop = 2e7, ramp 1e-4 rad
    b = beam("F1")
    # 1e-4 rad past upright, at rest: -K * 1e-4 = -1e5 N m (pushes the beam back)
    assert stop_force(HALF_PI + 1e-4, 0.0, b.phi_max, b.K_stop, b.c_stop, b.delta_c) == pytest.approx(
        -1e5, rel=1e-6, abs=0
    )
    # 5e-5 rad into the support, falling at 0.01 rad/s: 1e9 * 5e-5 + 2e7 * 0.5 * 0.01 = 5e4 + 1e5 = 1.5e5 N m
    assert stop_force(-5e-5, -0.01, b.phi_max, b.K_stop, b.c_stop, b.delta_c) == pytest.approx(1.5e5, rel=1e-6)
    assert stop_force(0.7, 0.2, b.phi_max, b.K_stop, b.c_stop, b.delta_c) == 0.0


@pytest.mark.parametrize(
    ("kw", "match"),
    [
        ({"G": 0.0}, r"^beam\.G = 0\.0 must be greater than zero$"),
        ({"K_stop": -1.0}, r"^beam\.K_stop = -1\.0 must be greater than zero$"),
        ({"delta_c": 0.0}, r"^beam\.delta_c = 0\.0 must be greater than zero$"),
        ({"x_o1": math.nan}, r"^beam\.x_o1 = nan must be finite$"),
        ({"y_g": math.inf}, r"^beam\.y_g = inf must be finite$"),
        ({"J": -1.0}, r"^beam\.J = -1\.0 must be finite and greater than zero$"),
        ({"J": math.inf}, r"^beam\.J = inf must be finite and greater than zero$"),
        ({"phi_max": 0.0}, r"^beam\.phi_max = 0 deg must lie between 0 and 180 deg$"),
        ({"phi_max": math.pi}, r"^beam\.phi_max = 180 deg must lie between 0 and 180 deg$"),
        ({"x_o1": 0.0, "y_o1": 0.0}, r"^beam: the hinges o1 and o2 must not coincide with the beam hinge o$"),
        # alpha = 52.9 deg + 143.2 deg passes 180 deg: the cylinder would pass through o
        (
            {"phi_max": 2.5},
            r"^beam: angle o1-o-o2 = 52\.9 deg must stay between 0 and 180 deg up to phi_max = 143\.239 deg",
        ),
        # o2 clockwise of o1: alpha = -90 + 50.2 = -39.8 deg < 0
        ({"x_o2": 0.0, "y_o2": -2.0}, r"^beam: angle o1-o-o2 = -39\.8 deg must stay between 0 and 180 deg"),
    ],
)
def test_validation_names_the_field(kw: dict[str, float], match: str) -> None:
    args = dict(zip(("x_o1", "y_o1", "x_o2", "y_o2", "x_g", "y_g", "G"), LOADS["F1"], strict=True)) | kw
    with pytest.raises(DesignError, match=match) as info:
        BeamParameters(**args)
    assert "\n" not in str(info.value)


def test_frozen() -> None:
    with pytest.raises(dataclasses.FrozenInstanceError):
        beam("F1").G = 1.0  # type: ignore[misc]
