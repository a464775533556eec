"""Integration of the system: stiff, error-controlled, restarted at every command breakpoint.

Default method: SUNDIALS CVODE (variable-order BDF, dense Newton) called through its C interface
(:mod:`dathc.cvode`) with the compiled right-hand side and Jacobian of :mod:`dathc.system`, so the
integrator never calls back into Python. Fallback, and the method of the oil-volume audit:
LSODA (ODEPACK, through ``scipy.integrate.solve_ivp``) with the same compiled functions.
See ``docs/solver.md`` for the measurements behind the choice.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from . import cvode
from .errors import SimulationError
from .state import N_STATES, NAMES, SCALE
from .system import (
    N_AUDIT,
    N_OUTPUTS,
    OUTPUT_NAMES,
    SystemParameters,
    initial_state,
    jacobian,
    outputs,
    pack,
    rhs,
    rhs_audit,
)

DEFAULT_RTOL = 1e-8
"""Default relative tolerance, safely inside the converged range: over the 48 runs of the study the
largest change of x2(t) against rtol 1e-9 is 0.005 mm at 1e-8, 0.09 mm at 1e-7 and 0.9 mm at 1e-6."""

RTOL_MIN = 1e-10
"""Tightest relative tolerance accepted [-] (tighter only costs time: rounding dominates)."""

RTOL_MAX = 1e-6
"""Loosest relative tolerance accepted [-]: the end of the converged range of the convergence sweep
in ``docs/solver.md`` (worst max |dx2| 0.87 mm over the 48 runs, no verdict changed); looser
tolerances flip verdicts (25 of 48 at 1e-2, 9 at 1e-3)."""

MAX_SAMPLES = 10_000_000
"""Most output samples of one run (1e5 s at 10 ms; about 1 GB of states)."""

DEFAULT_DT_OUT = 0.01
"""Default output sampling [s]."""


def default_method(audit: bool = False) -> str:
    """The integrator :func:`integrate` uses when none is named: CVODE, or LSODA for the audit or
    where the SUNDIALS libraries do not load."""
    return "lsoda" if audit or not cvode.available() else "cvode"


SOLVER_NAMES = {
    "cvode": "CVODE (SUNDIALS, C interface), compiled RHS and Jacobian",
    "lsoda": "LSODA (scipy.integrate.solve_ivp), compiled RHS and Jacobian",
}


def integrate(
    sp: SystemParameters,
    *,
    rtol: float | None = None,
    dt_out: float = DEFAULT_DT_OUT,
    t_end: float | None = None,
    max_step: float = 0.5,
    audit: bool = False,
    method: str | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Integrate from rest to ``t_end`` and sample every ``dt_out``.

    Returns
    -------
    t : ndarray
        Sample times [s].
    Y : ndarray
        States at the samples, [n_t x N_STATES].
    D : ndarray
        Derivatives and outputs at the samples, [n_t x (N_STATES + N_OUTPUTS)] (see
        :func:`dathc.system.evaluate`).

    With ``audit=True`` the four audit quadratures of :func:`dathc.system.rhs_audit` are
    integrated alongside (by LSODA) and appended to ``Y`` as its last columns. ``method`` is
    ``"cvode"`` (default where the SUNDIALS libraries load) or ``"lsoda"``.

    Raises
    ------
    SimulationError
        When the integrator fails, naming the time and the state.
    """
    rtol = DEFAULT_RTOL if rtol is None else float(rtol)
    if not (math.isfinite(rtol) and RTOL_MIN <= rtol <= RTOL_MAX):
        raise ValueError(
            f"rtol = {rtol:g} must lie in [{RTOL_MIN:g}, {RTOL_MAX:g}], the converged range (docs/solver.md)"
        )
    if not (math.isfinite(dt_out) and 0 < dt_out <= 0.01 + 1e-15):
        raise ValueError(f"dt_out = {dt_out:g} s must be positive and at most 0.01 s")
    p = pack(sp)
    tc, uc = sp.command.arrays()
    t_stop = sp.command.t_end if t_end is None else float(t_end)
    if not (math.isfinite(t_stop) and t_stop > 0):
        raise ValueError(f"t_end = {t_stop:g} s must be positive")
    scale = np.asarray(SCALE)
    atol = rtol * scale
    fun = rhs
    if audit:
        fun = rhs_audit
        atol = np.concatenate([atol, np.full(N_AUDIT, rtol * 1e-6)])
        base_jac = jacobian

        def jacobian_audit(t, yy, p, tc, uc, scale):  # type: ignore[no-untyped-def]
            # the audit states do not feed back; their Jacobian rows are left to the error control
            j = np.zeros((N_STATES + N_AUDIT, N_STATES + N_AUDIT))
            j[:N_STATES, :N_STATES] = base_jac(t, yy[:N_STATES], p, tc, uc, scale)
            return j

        jac_fn = jacobian_audit
    else:
        jac_fn = jacobian
    if t_stop / dt_out > MAX_SAMPLES:
        raise ValueError(
            f"t_end = {t_stop:g} s is too long: at most {MAX_SAMPLES * dt_out:g} s at dt_out = {dt_out:g} s"
        )
    n_samples = int(round(t_stop / dt_out)) + 1
    t_all = np.linspace(0.0, t_stop, n_samples)
    cuts = [b for b in sp.command.breakpoints() if 0.0 < b < t_stop] + [t_stop]

    if method is None:
        method = default_method(audit)
    if method not in ("cvode", "lsoda"):
        raise ValueError(f"method: {method!r} is not a solver (choose cvode or lsoda)")
    if method == "cvode":
        if audit:
            raise ValueError("method: the oil-volume audit runs with lsoda")
        if not cvode.available():
            raise SimulationError("method cvode: the SUNDIALS libraries of scikit-sundae could not be loaded")
        return _integrate_cvode(sp, p, tc, uc, t_all, cuts, rtol, atol, scale, max_step)
    y = initial_state(sp)
    if audit:
        y = np.concatenate([y, np.zeros(N_AUDIT)])
    Ys = [y[None, :]]
    for t0, t1, sel in _segments(t_all, cuts):
        reach = sel if sel.size and sel[-1] >= t1 else np.append(sel, t1)  # end exactly at the breakpoint
        sol = solve_ivp(
            fun,
            (t0, t1),
            y,
            method="LSODA",
            t_eval=reach,
            rtol=rtol,
            atol=atol,
            jac=lambda t, yy, p, tc, uc: jac_fn(t, yy, p, tc, uc, scale),
            args=(p, tc, uc),
            max_step=max_step,
        )
        if sol.status != 0 or not np.all(np.isfinite(sol.y)):
            t_fail = float(sol.t[-1]) if sol.t.size else t0
            y_fail = sol.y[:, -1] if sol.y.size else y
            state = ", ".join(f"{n}={v:.4g}" for n, v in zip(NAMES, y_fail[:N_STATES], strict=True))
            raise SimulationError(
                f"integrator failed at t = {t_fail:.4f} s ({sol.message}); state: {state}. "
                "Try a looser rtol or check the parameters"
            )
        Ys.append(sol.y[:, : sel.size].T)
        y = sol.y[:, -1].copy()
    Y = np.vstack(Ys)
    t = t_all[: Y.shape[0]]
    D = outputs(t, np.ascontiguousarray(Y[:, :N_STATES]), p, tc, uc)
    assert D.shape[1] == N_STATES + N_OUTPUTS and len(OUTPUT_NAMES) == N_OUTPUTS
    return t, Y, D


def _segments(t_all: NDArray[np.float64], cuts: list[float]) -> list[tuple[float, float, NDArray[np.float64]]]:
    """``(t_start, t_stop, samples in (t_start, t_stop])`` for each stretch between restarts."""
    out = []
    t0 = 0.0
    for t1 in cuts:
        out.append((t0, t1, t_all[(t_all > t0 + 1e-12) & (t_all <= t1 + 1e-12)]))
        t0 = t1
    return out


def _integrate_cvode(
    sp: SystemParameters,
    p: NDArray[np.float64],
    tc: NDArray[np.float64],
    uc: NDArray[np.float64],
    t_all: NDArray[np.float64],
    cuts: list[float],
    rtol: float,
    atol: NDArray[np.float64],
    scale: NDArray[np.float64],
    max_step: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    y0 = initial_state(sp)
    segments = _segments(t_all, cuts)
    Y, flag, t_fail, message = cvode.integrate_cvode(p, tc, uc, y0, segments, rtol, atol, scale, max_step)
    Y = np.vstack([y0[None, :], Y])
    if flag != 0 or not np.all(np.isfinite(Y)):
        state = ", ".join(f"{n}={v:.4g}" for n, v in zip(NAMES, Y[-1], strict=True))
        raise SimulationError(
            f"integrator failed at t = {t_fail:.4f} s ({message}); state: {state}. "
            "Try a looser rtol or check the parameters"
        )
    t = t_all[: Y.shape[0]]
    D = outputs(t, np.ascontiguousarray(Y), p, tc, uc)
    return t, Y, D
