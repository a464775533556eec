"""The simulation entry point: :func:`simulate` turns a :class:`SystemParameters` into a result."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from dathc.model.constraint import structural_parameter
from dathc.model.state import N_STATES, NAMES, P1, P2, P_A, P_B, P_PUMP, P_S, V1, V2, X1, X2, XS
from dathc.model.system import OUTPUT_NAMES, SystemParameters
from dathc.simulation import plausibility
from dathc.simulation.detect import DetectorSettings, detect
from dathc.simulation.result import Event, SimulationResult
from dathc.solvers.driver import DEFAULT_DT_OUT, DEFAULT_RTOL, ProgressCallback, integrate


def simulate(
    sp: SystemParameters,
    *,
    rtol: float | None = None,
    dt_out: float = DEFAULT_DT_OUT,
    t_end: float | None = None,
    detector: DetectorSettings | None = None,
    meta: dict[str, Any] | None = None,
    progress: ProgressCallback | None = None,
    max_wall_time: float | None = None,
) -> SimulationResult:
    """Simulate the erecting system from rest through the command profile.

    Parameters
    ----------
    sp : SystemParameters
        The system; every value SI.
    rtol : float, optional
        Relative tolerance of the integrator (default :data:`dathc.solvers.driver.DEFAULT_RTOL`).
    dt_out : float
        Output sampling [s], at most 0.01.
    t_end : float, optional
        Stop time [s]; default the end of the command profile.
    detector : DetectorSettings, optional
        Thresholds of the overspeed-descent detector.
    meta : dict, optional
        Extra metadata stored with the result (case, load, ...).
    progress : callable, optional
        ``progress(t, t_end)`` [s], called at most every 0.2 s of wall time while the integration
        runs and once at its end (see :func:`dathc.solvers.driver.integrate`).
    max_wall_time : float, optional
        Wall-time budget of the integration [s]; ``None`` (default): no limit.

    Returns
    -------
    SimulationResult
        Time series (``.to_frame()``), summary, events. Besides the detector's verdict
        (:func:`dathc.simulation.detect.detect`) the summary holds ``lambda`` (Eq. 9), ``not_erected_reason``
        (only when the beam was not erected: what limited the run), ``relief_pressure`` [Pa] (the
        run's ``supply.p_k3``), ``peak_pressures`` (``{"p1", "p2", "p_supply"}`` maxima [Pa]),
        ``warnings`` (one line per implausible finding, :func:`dathc.simulation.plausibility.check`) and
        ``plausible`` (no warning).

    Raises
    ------
    SimulationError
        When the integrator fails or the run exceeds ``max_wall_time``.
    """
    ran: dict[str, Any] = {}
    t, Y, D = integrate(
        sp, rtol=rtol, dt_out=dt_out, t_end=t_end, progress=progress, max_wall_time=max_wall_time, run_info=ran
    )
    out = {name: D[:, N_STATES + i] for i, name in enumerate(OUTPUT_NAMES)}
    data = {
        "t": t,
        "x1": Y[:, X1],
        "x2": Y[:, X2],
        "v1": Y[:, V1],
        "v2": Y[:, V2],
        "phi": out["phi"],
        "F": out["F"],
        "p_pump": Y[:, P_PUMP],
        "p_supply": Y[:, P_S],
        "p_A": Y[:, P_A],
        "p_B": Y[:, P_B],
        "p1": Y[:, P1],
        "p2": Y[:, P2],
        "q_pump": out["q_pump"],
        "u": out["u"],
        "q1": out["q1"],
        "q2": out["q2"],
        "F01": out["F01"],
        "F12": out["F12"],
        "x_spool": Y[:, XS],
        "a1": D[:, V1],
        "a2": D[:, V2],
        "f01": out["f01"],
        "f12": out["f12"],
    }
    data = {k: np.ascontiguousarray(v) for k, v in data.items()}  # own columns, so Y and D can be freed
    cy = sp.cylinder
    a = cy.areas
    data["margin4"] = _margin4(data, sp, out["sin_psi"])
    del Y, D, out
    summary = detect(data, a.S2, a.S4, sp.beam.phi_max, detector)
    lam = structural_parameter(cy.d1, cy.d2, cy.d3, cy.d4)
    summary = {"lambda": lam, **summary}
    if not summary["erected"]:
        summary["not_erected_reason"] = _stall_reason(data, sp)
    summary["relief_pressure"] = sp.supply.p_k3
    summary["peak_pressures"] = plausibility.peak_pressures(data)
    found = plausibility.check(data, plausibility.limits(sp))
    summary["warnings"] = found
    summary["plausible"] = not found
    events = _events(data, summary, sp)
    info = {
        "rtol": DEFAULT_RTOL if rtol is None else rtol,
        "dt_out": dt_out,
        "solver": ran["solver"],  # the backend that ran: {"name", "description"}
        "solver_stats": ran["solver_stats"],
        "states": list(NAMES),
    }
    info.update(meta or {})
    return SimulationResult(data=data, summary=summary, events=events, meta=info)


def _margin4(data: dict[str, np.ndarray], sp: SystemParameters, sin_psi: np.ndarray) -> np.ndarray:
    """Inequality (4) along the run with the simulated F, p2, friction, gravity and inertia."""
    from dathc.model.components.beam import STANDARD_GRAVITY
    from dathc.model.constraint import margin_inequality4

    cy = sp.cylinder
    g = STANDARD_GRAVITY
    return np.asarray(
        margin_inequality4(
            cy.areas,
            data["F"],
            data["p2"],
            f01=data["f01"],
            f12=data["f12"],
            Fg1=cy.m1 * g * sin_psi,
            Fg2=cy.m2 * g * sin_psi,
            Fa1=-cy.m1 * data["a1"],
            Fa2=-cy.m2 * data["a2"],
        )
    )


def _fixed(x: float, digits: int) -> str:
    """``x`` with ``digits`` decimals, never ``-0.00``."""
    return f"{round(x, digits) + 0.0:.{digits}f}"


MOVING_SPEED = 1e-3
"""Extension speed above which the beam counts as still rising [m/s] (the detector's threshold)."""


def _stall_reason(data: dict[str, np.ndarray], sp: SystemParameters) -> str:
    """Why the beam did not reach its upright stop, read from what the run shows.

    The extend phase runs from the first sample with an extend command (``u > 0``) to the next
    retract command (``u < 0``) or the end of the run. At its last sample:

    * no extend command at all: ``"the command never extended the cylinder ..."``;
    * the beam still rising (``v2 > 1 mm/s``): ``"still rising at 45 mm/s (stage 2 moving, 87.7 deg)
      when the extend command ended at 50.00 s"``;
    * both stages at the end of their strokes: the cylinder is too short for the upright stop;
    * at rest with the relief valve open (supply pressure above ``p_tank + 0.99 p_k3``) and that
      pressure reaching the cylinder (``p1`` within 10 % of it): the stage that should move next,
      the pressure it needs, ``(F + p2 S_back) / A`` (Eqs. 1-2 with the stage on its stop:
      ``A = S1 + S3``, ``S_back = S2`` for stage 1 carrying stage 2, ``A = S3``, ``S_back = S4`` for
      stage 2) and the relief setting;
    * otherwise what was seen: angle, speed, supply pressure against the relief setting, ``p1``
      and the command (and, with the relief open but ``p1`` far below it, that the flow is
      throttled before the cylinder).
    """
    t, u = data["t"], data["u"]
    ext = np.flatnonzero(u > 0.0)
    if ext.size == 0:
        return f"the command never extended the cylinder (the PDCV command peaked at {float(np.max(u)) * 100:+.0f} %)"
    i0 = int(ext[0])
    later = np.flatnonzero(u[i0:] < 0.0)
    i1 = i0 + int(later[0]) if later.size else t.size
    e = i1 - 1
    when = f"when the extend command ended at {t[i1]:.2f} s" if i1 < t.size else f"when the run ended at {t[e]:.2f} s"
    cy, a = sp.cylinder, sp.cylinder.areas
    deg = round(math.degrees(float(data["phi"][e])), 1) + 0.0  # no "-0.0"
    v1, v2 = float(data["v1"][e]), float(data["v2"][e])
    stage = 1 if float(data["x1"][e]) < cy.x1max - 1e-3 else 2
    if v2 > MOVING_SPEED:
        moving = 1 if v1 > MOVING_SPEED else 2
        return f"still rising at {v2 * 1e3:.0f} mm/s (stage {moving} moving, {deg:.1f} deg) {when}"
    x1e, xre = float(data["x1"][e]), float(data["x2"][e]) - float(data["x1"][e])
    if x1e >= cy.x1max - 1e-3 and xre >= cy.x12max - 1e-3:
        return (
            f"the cylinder is fully extended ({cy.x1max * 1e3:.0f} + {cy.x12max * 1e3:.0f} mm) at {deg:.1f} deg, "
            f"short of the upright stop at {math.degrees(sp.beam.phi_max):g} deg"
        )
    p_t, relief = sp.fluid.p_tank, sp.supply.p_k3
    ps, p1, p2 = float(data["p_supply"][e]), float(data["p1"][e]), float(data["p2"][e])
    cmd = f"{float(u[e]) * 100:+.3g} %"
    relief_open = ps - p_t >= 0.99 * relief
    if relief_open and p1 - p_t >= 0.9 * (ps - p_t):
        area, back = (a.S1 + a.S3, a.S2) if stage == 1 else (a.S3, a.S4)
        need = (float(data["F"][e]) + (p2 - p_t) * back) / area
        return (
            f"stage {stage} stalled at {deg:.1f} deg: it needs about {need / 1e6:.1f} MPa on {area * 1e4:.0f} cm^2 "
            f"and the relief valve limits the supply to {relief / 1e6:.3g} MPa"
        )
    seen = (
        f"stopped at {deg:.1f} deg {when}: stage {stage} at {_fixed(v2 * 1e3, 1)} mm/s, supply "
        f"{_fixed(ps / 1e6, 2)} MPa (relief setting {relief / 1e6:.3g} MPa), p1 {_fixed(p1 / 1e6, 2)} MPa, "
        f"PDCV command {cmd}"
    )
    if relief_open:
        seen += (
            "; the supply is at the relief setting but p1 is far below it: the flow is throttled before the cylinder"
        )
    return seen


def _events(data: dict[str, np.ndarray], summary: dict[str, Any], sp: SystemParameters) -> list[Event]:
    t = data["t"]
    ev: list[Event] = []
    u = data["u"]
    changes = np.where(np.abs(np.diff(u)) > 1e-9)[0]
    ev.append(Event(float(t[0]), "command", f"PDCV command {float(u[0]) * 100:+.0f} %"))
    last = float(u[0])
    for k in changes:
        val = float(u[k + 1])
        if abs(val - last) > 0.05:
            ev.append(Event(float(t[k + 1]), "command", f"PDCV command {val * 100:+.0f} %"))
            last = val
    x1 = data["x1"]
    full1 = np.where(x1 >= sp.cylinder.x1max - 1e-3)[0]
    if full1.size:
        ev.append(Event(float(t[full1[0]]), "stage1_full", "stage 1 reached full stroke; stage 2 starts to extend"))
    up = np.where(data["phi"] >= sp.beam.phi_max - 1e-3)[0]
    if up.size:
        ev.append(Event(float(t[up[0]]), "upright", "beam reached the upright stop"))
    rs = summary.get("retract_start")
    if rs is not None:
        r = t >= rs
        v1, v2 = data["v1"], data["v2"]
        k1 = np.where(r & (v1 < -2e-3))[0]
        k2 = np.where(r & (v2 - v1 < -2e-3))[0]
        first = []
        if k1.size:
            first.append((float(t[k1[0]]), "stage 1"))
        if k2.size:
            first.append((float(t[k2[0]]), "stage 2"))
        if first:
            tt, who = min(first)
            ev.append(Event(tt, "first_mover", f"{who} moved first in the retraction"))
        m = data["margin4"]
        sign = np.sign(m)
        flips = np.where(r[1:] & (sign[1:] != sign[:-1]) & (sign[:-1] != 0))[0]
        if flips.size:
            k = flips[0] + 1
            ev.append(
                Event(float(t[k]), "margin4_sign", f"margin of inequality (4) changed sign to {m[k] / 1e3:+.1f} kN")
            )
    if summary.get("stage1_reversal_start") is not None:
        ev.append(
            Event(
                summary["stage1_reversal_start"],
                "stage1_reversal",
                f"stage 1 began to move outward, against the retract command "
                f"({summary['stage1_reversal_distance'] * 1e3:.0f} mm in all)",
            )
        )
    if summary.get("onset_time") is not None:
        kind = "stage-1 reversal" if summary.get("stage1_reversal") else "flow excess"
        ev.append(Event(summary["onset_time"], "overspeed_onset", f"overspeed descent begins ({kind})"))
        rr = t >= summary["onset_time"]
        k = int(np.argmin(np.where(rr, data["v2"], np.inf)))
        ev.append(Event(float(t[k]), "peak_speed", f"peak retraction speed {-data['v2'][k] * 1e3:.0f} mm/s"))
    ev.sort(key=lambda e: e.t)
    return ev
