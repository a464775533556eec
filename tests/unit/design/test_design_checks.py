"""Each physics check of the design screen against a hand-computed example (arithmetic in comments)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import eigh_tridiagonal

from dathc.design import checks as ck
from dathc.model.components.beam import BeamParameters
from dathc.model.tables import load_geometry


def test_thin_wall_hoop_stress() -> None:
    # Shigley, thin-walled vessels: t = 4 mm <= r_i/20 = 100/20 = 5 mm, so thin wall:
    # sigma = p (d_i + t)/(2 t) = 10 MPa * (200 + 4)/(2 * 4) = 10 * 25.5 = 255 MPa
    assert ck.hoop_stress(10e6, 0.200, 0.208) == pytest.approx(255e6, rel=1e-12)
    # Lame for the same tube: (208^2 + 200^2)/(208^2 - 200^2) = 83264/3264 = 25.5098 -> 255.1 MPa,
    # so the thin-wall value is within 0.04 % of the exact one
    lame = 10e6 * (0.208**2 + 0.2**2) / (0.208**2 - 0.2**2)
    assert lame == pytest.approx(255.098e6, rel=1e-5)


def test_thick_wall_hoop_stress_is_lame() -> None:
    # the stage-1 tube of Table 3 case 12: bore d3 = 180, outer d2 = 200 mm; t = 10 mm > 90/20 = 4.5 mm
    # Lame at the bore: p (do^2 + di^2)/(do^2 - di^2) = 21 MPa * (40000 + 32400)/(40000 - 32400)
    #                  = 21 * 72400/7600 = 21 * 9.52632 = 200.05 MPa
    assert ck.hoop_stress(21e6, 0.180, 0.200) == pytest.approx(21e6 * 72400 / 7600, rel=1e-12)
    assert float(ck.hoop_stress(21e6, 0.180, 0.200)) == pytest.approx(200.05e6, rel=1e-4)


def test_barrel_wall_sizing() -> None:
    # allowable 355/1.5 = 236.667 MPa, p = 21 MPa, d1 = 220 mm:
    # D_lame = 220 sqrt((236.667 + 21)/(236.667 - 21)) = 220 sqrt(1.194745) = 220 * 1.093044 = 240.47 mm
    sa = 355e6 / 1.5
    assert ck.lame_outer_diameter(21e6, 0.22, sa) == pytest.approx(0.24047, abs=2e-6)
    # t = (240.47 - 220)/2 = 10.235 mm, rounded up to 0.5 mm -> 10.5 mm (above the 8 mm minimum), D = 241 mm
    t, D = ck.barrel_outer_diameter(21e6, np.array([0.22]), sa, 8e-3, 0.5e-3)
    assert t[0] == pytest.approx(10.5e-3) and D[0] == pytest.approx(0.241)
    # a small bore hits the minimum wall: d1 = 50 -> t_lame = 50 * 0.093044/2 = 2.33 mm < 8 mm
    t, D = ck.barrel_outer_diameter(21e6, np.array([0.05]), sa, 8e-3, 0.5e-3)
    assert t[0] == pytest.approx(8e-3) and D[0] == pytest.approx(0.066)
    # Lame stress in the 241 mm barrel: 21 * (241^2 + 220^2)/(241^2 - 220^2) = 21 * 106481/9681 = 230.98 MPa
    assert ck.hoop_stress(21e6, 0.22, 0.241) == pytest.approx(21e6 * 106481 / 9681, rel=1e-12)
    # no wall holds a pressure at or above the allowable stress
    assert np.isinf(ck.lame_outer_diameter(300e6, 0.1, sa))


def test_stepped_column_uniform_limit_is_euler() -> None:
    # EI1 = EI2 = EI: P_cr = pi^2 EI / L^2 = 9.8696 * 1e5 / 3^2 = 109662 N, for any split of the length
    for a in (0.5, 1.5, 2.9):
        P = ck.stepped_column_critical_load(1e5, 1e5, a, 3.0 - a)
        assert P == pytest.approx(math.pi**2 * 1e5 / 9.0, rel=1e-9)


def test_stepped_column_closed_form() -> None:
    # a = b = L/2 and EI2 = EI1/4, so k2 = 2 k1. With u = k1 L/2 the exact condition
    # k2 sin(k1 a) cos(k2 b) + k1 cos(k1 a) sin(k2 b) = 0 becomes
    # 2 sin u cos 2u + cos u sin 2u = 2 sin u (cos 2u + cos^2 u) = 0  ->  3 cos^2 u = 1,
    # u = arccos(1/sqrt 3) = 0.955317, P = k1^2 EI1 = 4 u^2 EI1 / L^2 = 4 * 0.912630 EI1 / L^2 = 3.65052 EI1 / L^2
    u = math.acos(1.0 / math.sqrt(3.0))
    EI1, L = 2.0e6, 4.0
    P = ck.stepped_column_critical_load(EI1, EI1 / 4.0, L / 2, L / 2)
    assert P == pytest.approx(4 * u**2 * EI1 / L**2, rel=1e-9)
    assert 4 * u**2 == pytest.approx(3.65052, abs=1e-5)
    # it lies between the Euler loads of the weak (pi^2/4 = 2.47) and the stiff (pi^2 = 9.87) uniform columns
    assert math.pi**2 / 4 * EI1 / L**2 < P < math.pi**2 * EI1 / L**2


def _finite_difference_buckling(EI1: float, EI2: float, a: float, b: float, n: int = 4000) -> float:
    # independent check: EI(x) y'' + P y = 0, y(0) = y(L) = 0, central differences on n intervals:
    # (2 y_i - y_{i-1} - y_{i+1})/h^2 = (P/EI_i) y_i; with y = sqrt(EI) z the problem is the symmetric
    # tridiagonal eigenproblem sqrt(EI_i EI_j) K_ij z_j = P z_i
    L = a + b
    h = L / n
    x = np.arange(1, n) * h
    r = np.sqrt(np.where(x < a, EI1, EI2))
    diag = 2.0 * r**2 / h**2
    off = -r[:-1] * r[1:] / h**2
    return float(eigh_tridiagonal(diag, off, select="i", select_range=(0, 0), eigvals_only=True)[0])


@pytest.mark.parametrize(
    ("EI1", "EI2", "a", "b"), [(5.6e6, 4.1e5, 2.5, 0.85), (1e6, 8e6, 1.0, 3.0), (3e5, 3e4, 0.3, 2.0)]
)
def test_stepped_column_against_finite_differences(EI1: float, EI2: float, a: float, b: float) -> None:
    P = float(ck.stepped_column_critical_load(EI1, EI2, a, b))
    assert P == pytest.approx(_finite_difference_buckling(EI1, EI2, a, b), rel=2e-3)


def test_stepped_column_vectorised() -> None:
    EI1 = np.array([1e5, 2e6, 4e6])
    P = ck.stepped_column_critical_load(EI1, EI1 / 4, 1.0, 1.0)
    u = math.acos(1.0 / math.sqrt(3.0))
    np.testing.assert_allclose(P, 4 * u**2 * EI1 / 4.0, rtol=1e-9)


def test_tube_second_moment() -> None:
    # rod 2 of d4 = 80 mm: pi 0.08^4/64 = pi * 4.096e-5 / 64 = 2.0106e-6 m^4
    assert ck.tube_second_moment(0.08, 0.0) == pytest.approx(2.0106e-6, rel=1e-4)
    # tube 200/180: pi (0.2^4 - 0.18^4)/64 = pi (1.6e-3 - 1.04976e-3)/64 = 2.7009e-5 m^4
    assert ck.tube_second_moment(0.2, 0.18) == pytest.approx(2.7009e-5, rel=1e-4)


@pytest.fixture(scope="module")
def rig() -> BeamParameters:
    return BeamParameters(**load_geometry("F1"))


def test_load_case_of_the_paper_rig(rig: BeamParameters) -> None:
    lc = ck.load_case(rig, x1max=0.911)
    # L0 = |o1 o2| = sqrt(1200^2 + 1055^2) = 1597.82 mm; upright, o2 -> (-94, 2000):
    # L_top = sqrt(894^2 + 2961^2) = 3093.02 mm; stroke = 1495.20 mm; stage 2 makes 1495.20 - 911 = 584.20 mm
    assert lc.L0 == pytest.approx(1.59782, abs=1e-5)
    assert lc.L_top == pytest.approx(3.09302, abs=1e-5)
    assert lc.s1 == pytest.approx(0.911) and lc.s2 == pytest.approx(0.58420, abs=1e-5)
    # F(0) = G x_g / arm, arm = (x_o1 y_o2 - y_o1 x_o2)/L0 = (800*94 + 961*2000)/1597.82 = 1997200/1597.82
    #      = 1249.95 mm; G x_g = 58379.8 * 3.34652 = 195369.2 N m; F(0) = 195369.2/1.24995 = 156301 N
    assert lc.push1 == pytest.approx(156301, rel=1e-4) and lc.phi_push1 == 0.0
    # stage 1 ends at L = 1597.82 + 911 = 2508.82 mm: cos(phi + alpha) = (l1^2 + l2^2 - L^2)/(2 l1 l2)
    # -> phi_switch = 98.288 - 52.915 = 45.37 deg, where F = 118179 N m / 0.98749 m = 119677 N
    assert math.degrees(lc.phi_switch) == pytest.approx(45.374, abs=1e-3)
    assert lc.push2 == pytest.approx(119677, rel=1e-4)
    # upright: moment -G y_g = -58379.8 * 0.45882 = -26785.8 N m, arm (800*2000 - 961*94)/3093.02
    # = 1509666/3093.02 = 488.09 mm -> F = -54879 N (pull), the largest pull, at the top
    assert lc.pull == pytest.approx(54879, rel=1e-4)
    assert lc.phi_pull == pytest.approx(math.pi / 2)


def test_load_case_without_stage_two(rig: BeamParameters) -> None:
    lc = ck.load_case(rig, x1max=2.0)  # stage 1 alone covers the 1495 mm stroke
    assert lc.s2 == 0.0 and lc.push2 == 0.0 and lc.phi_switch == pytest.approx(math.pi / 2)


def test_times_case8() -> None:
    # case 8 (220/200/140/80), Q = 45 mL * 1500 rpm = 67.5 L/min = 1.125e-3 m^3/s, s1 = 0.911, s2 = 0.5842 m
    # erect: (0.911 * pi 0.22^2/4 + 0.5842 * pi 0.14^2/4)/Q = (0.911 * 0.0380133 + 0.5842 * 0.0153938)/1.125e-3
    #      = (0.0346301 + 0.0089931)/1.125e-3 = 38.78 s
    t = ck.erecting_time(0.911, 0.5842, 0.22, 0.14, 1.125e-3)
    assert t == pytest.approx(38.78, abs=0.01)
    # lower at 30 L/min = 5e-4 m^3/s: S2 = pi (0.22^2 - 0.2^2)/4 = 6.5973e-3, S4 = pi (0.14^2 - 0.08^2)/4 = 1.03673e-2
    #      (0.5842 * 1.03673e-2 + 0.911 * 6.5973e-3)/5e-4 = (6.0566e-3 + 6.0101e-3)/5e-4 = 24.13 s
    S2, S4 = math.pi * (0.22**2 - 0.2**2) / 4, math.pi * (0.14**2 - 0.08**2) / 4
    assert ck.lowering_time(0.911, 0.5842, S2, S4, 5e-4) == pytest.approx(24.13, abs=0.01)


def test_steel_mass() -> None:
    # 7850 * 1.6 m * pi/4 * [(0.241^2 - 0.22^2) + (0.2^2 - 0.14^2) + 0.08^2]
    # = 7850 * 1.6 * 0.785398 * (0.009681 + 0.0204 + 0.0064) = 9864.6 * 0.036481 = 359.87 kg
    m = ck.steel_mass(1.6, 0.241, 0.22, 0.2, 0.14, 0.08, 7850.0)
    assert m == pytest.approx(359.87, abs=0.05)


def _finite_difference_buckling_n(EI: list[float], lengths: list[float], n: int = 6000) -> float:
    # as _finite_difference_buckling, with the stiffness of the segment each node lies in
    L = sum(lengths)
    h = L / n
    x = np.arange(1, n) * h
    edges = np.cumsum(lengths)[:-1]
    r = np.sqrt(np.asarray(EI)[np.searchsorted(edges, x, side="right")])
    diag = 2.0 * r**2 / h**2
    off = -r[:-1] * r[1:] / h**2
    return float(eigh_tridiagonal(diag, off, select="i", select_range=(0, 0), eigvals_only=True)[0])


@pytest.mark.parametrize(
    ("EI1", "EI2", "a", "b"), [(5.6e6, 4.1e5, 2.5, 0.85), (1e6, 8e6, 1.0, 3.0), (3e5, 3e4, 0.3, 2.0)]
)
def test_n_segment_column_of_two_segments_is_the_two_segment_column(EI1: float, EI2: float, a: float, b: float) -> None:
    two = ck.stepped_column_critical_load(EI1, EI2, a, b)
    assert ck.stepped_column_critical_load_n([EI1, EI2], [a, b]) == pytest.approx(two, rel=1e-14)
    # a zero-length segment changes nothing; a segment split in two changes nothing
    assert ck.stepped_column_critical_load_n([EI1, 9e9, EI2], [a, 0.0, b]) == pytest.approx(two, rel=1e-12)
    assert ck.stepped_column_critical_load_n([EI1, EI2, EI2], [a, b / 3, 2 * b / 3]) == pytest.approx(two, rel=1e-12)


def test_n_segment_column_uniform_limit_is_euler() -> None:
    # pi^2 EI / L^2 = 9.8696 * 1e5 / 3^2 = 109662 N for any split
    P = ck.stepped_column_critical_load_n([1e5, 1e5, 1e5], [0.5, 1.0, 1.5])
    assert P == pytest.approx(math.pi**2 * 1e5 / 9.0, rel=1e-9)


@pytest.mark.parametrize(
    ("EI", "lengths"),
    [
        ([5.6e6, 1.2e6, 2.4e5], [1.7, 0.65, 0.65]),  # a three-stage cylinder: tube 1, tube 2, rod 3
        ([2e6, 3e5, 2e6], [1.0, 1.0, 1.0]),  # weak in the middle
        ([8e6, 4e6, 1e6, 2.5e5], [1.2, 0.5, 0.5, 0.5]),  # four stages
    ],
)
def test_n_segment_column_against_finite_differences(EI: list[float], lengths: list[float]) -> None:
    P = float(ck.stepped_column_critical_load_n(EI, lengths))
    assert P == pytest.approx(_finite_difference_buckling_n(EI, lengths), rel=2e-3)
    assert math.pi**2 * min(EI) / sum(lengths) ** 2 < P < math.pi**2 * max(EI) / sum(lengths) ** 2


def test_n_segment_column_vectorised() -> None:
    EI1 = np.array([1e5, 2e6, 4e6])
    P = ck.stepped_column_critical_load_n([EI1, EI1 / 4, EI1 / 4], [1.0, 0.5, 0.5])
    u = math.acos(1.0 / math.sqrt(3.0))  # the closed form of test_stepped_column_closed_form, L = 2
    np.testing.assert_allclose(P, 4 * u**2 * EI1 / 4.0, rtol=1e-9)
    with pytest.raises(ValueError, match="as many stiffnesses as lengths"):
        ck.stepped_column_critical_load_n([1e5, 1e5], [1.0])
