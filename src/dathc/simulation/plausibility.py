"""Plausibility of a simulated run: does the motion stay within what the hardware can do?

Every run checks its own time series (:func:`dathc.simulation.simulate` calls :func:`check`). A
warning does not change the verdict; it says that part of the result lies outside what the model's
assumptions describe, so the numbers there are not to be trusted as a prediction of the rig:

* a pressure far above every valve setting (the relief valve ``p_k3``, the counterbalance valves
  ``p_mk``): more than :attr:`PlausibilityLimits.pressure_factor` times the highest setting;
* an absolute pressure below zero (gauge pressure below -101.325 kPa by more than
  :attr:`PlausibilityLimits.vacuum_tolerance`): oil cannot be pulled below vacuum;
* a stage beyond its stroke or below full retraction by more than its end stop can be pressed in
  (Eqs. 29-30; :func:`limits` derives the allowance from the stop stiffness);
* the beam beyond its support (phi < 0) or its upright stop (phi > phi_max) by more than those
  stops can be pressed in.

:func:`check` is a pure function of the arrays and the limits; :func:`limits` takes the limits
from a :class:`~dathc.model.system.SystemParameters`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from dathc.model.system import SystemParameters

STANDARD_ATMOSPHERE = 101_325.0
"""Standard atmospheric pressure [Pa]: gauge pressure -101 325 Pa is absolute zero."""

PRESSURES: tuple[str, ...] = ("p_pump", "p_supply", "p_A", "p_B", "p1", "p2")
"""The pressure columns checked [Pa, gauge]."""


@dataclass(frozen=True)
class PlausibilityLimits:
    """What one run may show before it is called implausible (SI).

    Attributes
    ----------
    valve_setting : float
        Highest valve setting of the circuit [Pa, gauge]: ``max(p_k3, p_mk)`` above tank pressure.
    pressure_factor : float
        A pressure above ``pressure_factor * valve_setting`` is far above every setting [-]. Chosen:
        1.5, the proof-test pressure of hydraulic components is 1.5 times their rated pressure (e.g.
        ISO 10100 for cylinders), so beyond it no part rated for the setting is known to hold.
    vacuum_tolerance : float
        How far a gauge pressure may dip below -101 325 Pa (absolute zero) before it counts [Pa].
        Chosen: 1e3, 1 % of an atmosphere, well above the solver's pressure tolerance (1e-3 Pa at
        rtol 1e-8).
    strokes : tuple of float
        Stroke of every stage in the part outside it [m] (Table 1 for two stages: x1max, x12max).
    stroke_tolerance : float
        How far a stage may go beyond a stroke end (or below 0) [m]: the end stop's allowance.
    phi_max : float
        Upright stop of the beam [rad].
    angle_tolerance : float
        How far the beam may go below 0 or above ``phi_max`` [rad]: the stops' allowance.
    """

    valve_setting: float
    strokes: tuple[float, ...]
    phi_max: float
    stroke_tolerance: float = 5e-3
    angle_tolerance: float = math.radians(1.0)
    pressure_factor: float = 1.5
    vacuum_tolerance: float = 1e3


STROKE_TOLERANCE_MIN = 2e-3
"""Least end-stop allowance [m]: a stage that hits its stop at speed carries the beam's inertia into
it and presses in further than a static force would (1.3 mm seen on a 140 mm bore at the paper's
1e9 N/m); within 2 mm a contact is never called implausible."""

STROKE_TOLERANCE_MAX = 5e-3
"""Cap of the end-stop allowance [m]: no steel end stop of a cylinder yields by more than a few
millimetres, however soft its contact stiffness is set."""

ANGLE_TOLERANCE_MAX = math.radians(1.0)
"""Cap of the beam-stop allowance [rad]."""


def limits(sp: SystemParameters, pressure_factor: float = 1.5) -> PlausibilityLimits:
    """The plausibility limits of one system.

    The end-stop allowance is the penetration of a suddenly applied force (twice the static
    deflection) plus the damping ramp ``delta_c`` (Eqs. 29-30): for the cylinder's stops the force
    of ``pressure_factor`` times the highest valve setting on the whole bore ``B_1`` (``S1 + S3``), over
    the smallest end-stop stiffness, kept within [:data:`STROKE_TOLERANCE_MIN`, :data:`STROKE_TOLERANCE_MAX`];
    for the beam's stops the moment of the beam's weight ``G l_g`` plus that force on the arm
    ``l2``, over ``K_stop``, capped at :data:`ANGLE_TOLERANCE_MAX`. On the paper's rig
    (K = 1e9 N/m) the cylinder allowance is 2.1-2.5 mm for the bores of Table 3 and the beam's
    0.26-0.30 deg.
    """
    from dathc.model.components.beam import geometry

    cy, b, s, c = sp.cylinder, sp.beam, sp.supply, sp.counterbalance
    setting = max(s.p_k3, c.p_mk)
    force = pressure_factor * setting * cy.stage_areas.bore[0]
    stroke_tol = min(STROKE_TOLERANCE_MAX, max(STROKE_TOLERANCE_MIN, 2.0 * force / min(cy.stop_stiffness) + cy.delta_c))
    g = geometry(b)
    moment = b.G * g.l_g + force * g.l2
    angle_tol = min(ANGLE_TOLERANCE_MAX, 2.0 * moment / b.K_stop + b.delta_c)
    return PlausibilityLimits(
        valve_setting=setting,
        strokes=cy.strokes,
        phi_max=b.phi_max,
        stroke_tolerance=stroke_tol,
        angle_tolerance=angle_tol,
        pressure_factor=pressure_factor,
    )


def peak_pressures(data: Mapping[str, NDArray[np.float64]]) -> dict[str, float]:
    """Largest pressure of every chamber group and line of a run [Pa, gauge]: ``p1``, ``p2`` (the
    cylinder's cap and rod sides), ``p_supply``, ``p_A``, ``p_B`` (the PDCV's ports)."""
    return {name: float(np.max(data[name])) for name in ("p1", "p2", "p_supply", "p_A", "p_B")}


def rebound(data: Mapping[str, NDArray[np.float64]], n_stages: int) -> float:
    """How far the innermost stage is thrown back out of the stage outside it during the retraction [m]:
    the largest rise of its relative stroke ``xN - x(N-1)`` above the lowest value it had reached since
    the retract command (``u < 0``); 0 without a retraction. An end-of-stroke impact after a runaway
    shows here (the beam thrown back up)."""
    u = np.asarray(data["u"])
    idx = np.flatnonzero(u < 0.0)
    if idx.size == 0:
        return 0.0
    rel = np.asarray(data[f"x{n_stages}"])[idx]
    if n_stages > 1:
        rel = rel - np.asarray(data[f"x{n_stages - 1}"])[idx]
    return float(np.max(rel - np.minimum.accumulate(rel)))


def _mpa(p: float) -> str:
    return f"{p / 1e6:.3g} MPa" if abs(p) < 1e8 else f"{p / 1e6:.0f} MPa"


def check(data: Mapping[str, NDArray[np.float64]], lim: PlausibilityLimits) -> list[str]:
    """Warnings about what a run shows beyond the hardware's limits; empty when plausible.

    Parameters
    ----------
    data : mapping of str to ndarray
        Time series with ``t`` [s], ``x1``, ``x2`` [m], ``phi`` [rad] and the pressures of
        :data:`PRESSURES` [Pa, gauge] (any that are missing are skipped).
    lim : PlausibilityLimits
        The limits (see :func:`limits`).

    Returns
    -------
    list of str
        At most one line per kind (pressure far above the settings, below vacuum, each stage
        beyond either end, the beam beyond either stop), the worst first, e.g. ``"p1 peaked at
        69.5 MPa at 62.20 s, 3.3x the highest valve setting 21 MPa (plausible up to 1.5x); also
        above: p_A 62.3 MPa"``.
    """
    t = np.asarray(data["t"], dtype=float)
    return _pressure_warnings(data, t, lim) + _stroke_warnings(data, t, lim) + _angle_warnings(data, t, lim)


def _pressure_warnings(
    data: Mapping[str, NDArray[np.float64]], t: NDArray[np.float64], lim: PlausibilityLimits
) -> list[str]:
    """The highest pressure far above the valve settings and the lowest below vacuum, one line each,
    naming the other pressures beyond the same limit (``t``: time [s])."""
    out: list[str] = []
    high = lim.pressure_factor * lim.valve_setting
    floor = -STANDARD_ATMOSPHERE - lim.vacuum_tolerance
    peaks: list[tuple[float, str, int]] = []
    dips: list[tuple[float, str, int]] = []
    for name in PRESSURES:
        if name not in data:
            continue
        p = np.asarray(data[name], dtype=float)
        k = int(np.argmax(p))
        if p[k] > high:
            peaks.append((float(p[k]), name, k))
        k = int(np.argmin(p))
        if p[k] < floor:
            dips.append((float(p[k]), name, k))
    if peaks:
        value, name, k = max(peaks)
        also = ", ".join(f"{n} {_mpa(v)}" for v, n, _ in sorted(peaks, reverse=True)[1:])
        out.append(
            f"{name} peaked at {_mpa(value)} at {t[k]:.2f} s, {value / lim.valve_setting:.1f}x the highest valve "
            f"setting {_mpa(lim.valve_setting)} (plausible up to {lim.pressure_factor:g}x)"
            + (f"; also above: {also}" if also else "")
        )
    if dips:
        value, name, k = min(dips)
        also = ", ".join(f"{n} {v / 1e6:.3f} MPa" for v, n, _ in sorted(dips)[1:])
        out.append(
            f"{name} fell to {value / 1e6:.3f} MPa gauge at {t[k]:.2f} s, "
            f"{(-STANDARD_ATMOSPHERE - value) / 1e3:.1f} kPa below vacuum (-0.101 MPa gauge): "
            "an absolute pressure below zero" + (f"; also {also}" if also else "")
        )
    return out


def _stroke_warnings(
    data: Mapping[str, NDArray[np.float64]], t: NDArray[np.float64], lim: PlausibilityLimits
) -> list[str]:
    """Each stage beyond its stroke or below full retraction by more than the end stop allows
    (stage k measured in stage k - 1, ``x_k - x_(k-1)`` [m]; ``t``: time [s])."""
    out: list[str] = []
    tol = lim.stroke_tolerance
    n = len(lim.strokes)
    outer = np.zeros_like(np.asarray(data["x1"], dtype=float))
    stages = []
    for k in range(1, n + 1):
        xk = np.asarray(data[f"x{k}"], dtype=float)
        sym = ("x1max", "x12max")[k - 1] if n == 2 else f"strokes[{k - 1}]"
        stages.append((f"stage {k}", xk - outer, lim.strokes[k - 1], sym))
        outer = xk
    for label, x, xmax, sym in stages:
        k = int(np.argmax(x))
        if x[k] > xmax + tol:
            out.append(
                f"{label} went {(x[k] - xmax) * 1e3:.1f} mm beyond its stroke {sym} = {xmax * 1e3:.0f} mm at "
                f"{t[k]:.2f} s (its end stop allows {tol * 1e3:.1f} mm)"
            )
        k = int(np.argmin(x))
        if x[k] < -tol:
            out.append(
                f"{label} went {-x[k] * 1e3:.1f} mm below full retraction at {t[k]:.2f} s "
                f"(its end stop allows {tol * 1e3:.1f} mm)"
            )
    return out


def _angle_warnings(
    data: Mapping[str, NDArray[np.float64]], t: NDArray[np.float64], lim: PlausibilityLimits
) -> list[str]:
    """The beam past its upright stop or below its support by more than the stops allow (``phi``
    [rad]; ``t``: time [s])."""
    out: list[str] = []
    phi = np.asarray(data["phi"], dtype=float)
    atol = lim.angle_tolerance
    k = int(np.argmax(phi))
    if phi[k] > lim.phi_max + atol:
        out.append(
            f"the beam went {math.degrees(phi[k] - lim.phi_max):.2f} deg past its upright stop "
            f"phi_max = {math.degrees(lim.phi_max):g} deg at {t[k]:.2f} s (the stop allows "
            f"{math.degrees(atol):.2f} deg)"
        )
    k = int(np.argmin(phi))
    if phi[k] < -atol:
        out.append(
            f"the beam went {math.degrees(-phi[k]):.2f} deg below its support at {t[k]:.2f} s "
            f"(the support allows {math.degrees(atol):.2f} deg)"
        )
    return out
