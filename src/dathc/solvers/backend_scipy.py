"""Backends ``lsoda`` and ``radau``: ``scipy.integrate.solve_ivp`` with the compiled right-hand side
and Jacobian the problem brings (:attr:`dathc.solvers.base.Problem.rhs`, ``jacobian``), called from
Python at every evaluation.

``lsoda`` (ODEPACK) is the fallback where CVODE does not load and the integrator of the oil-volume
audit; ``radau`` (implicit Runge-Kutta, order 5) is a second opinion, and with ``NUMBA_DISABLE_JIT=1``
and :attr:`dathc.solvers.base.Problem.own_jacobian` the benchmark's pure-Python baseline.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.solvers.base import IntegrationFailure, Problem, Stats


class ScipyBackend:
    """One ``solve_ivp`` method, restarted at every segment."""

    supports_audit = True

    def __init__(self, name: str, method: str, description: str) -> None:
        self.name, self.method, self.description = name, method, description

    def available(self) -> bool:
        return True

    def unavailable_reason(self) -> str | None:
        return None

    def integrate(self, problem: Problem) -> tuple[NDArray[np.float64], NDArray[np.float64], Stats]:
        from scipy.integrate import solve_ivp  # loaded only when this backend runs (~0.5 s)

        rtol, atol, scale, audit, monitor = problem.rtol, problem.atol, problem.scale, problem.audit, problem.monitor
        ns = problem.y0.size
        fun: Callable[..., Any] = problem.rhs
        jacobian = problem.jacobian
        n_audit = len(problem.audit_scales)
        if audit:
            if problem.audit_rhs is None or not n_audit:
                raise ValueError(f"method {self.name}: the audit needs the model's audit_rhs and audit_scales")
            fun = problem.audit_rhs
            atol = np.concatenate([atol, rtol * np.asarray(problem.audit_scales)])
            base_jac = jacobian

            def jacobian_audit(t, yy, p, tc, uc, scale):  # type: ignore[no-untyped-def]
                # the audit states do not feed back; their Jacobian rows are left to the error control
                j = np.zeros((ns + n_audit, ns + n_audit))
                j[:ns, :ns] = base_jac(t, yy[:ns], p, tc, uc, scale)
                return j

            jac_fn = jacobian_audit
        else:
            jac_fn = jacobian
        if monitor is not None:
            compiled, watch = fun, monitor

            def watched(t, yy, p, tc, uc):  # type: ignore[no-untyped-def]
                watch(t)
                return compiled(t, yy, p, tc, uc)

            fun = watched
        jac = None if problem.own_jacobian else (lambda t, yy, p, tc, uc: jac_fn(t, yy, p, tc, uc, scale))

        t_all = problem.t_all
        y = problem.y0
        if audit:
            y = np.concatenate([y, np.zeros(n_audit)])
        Ys = [y[None, :]]
        stats = {"rhs_evals": 0, "jac_evals": 0, "lu_decompositions": 0, "segments": 0}
        i0, t0 = 1, float(t_all[0])
        for t1, i1 in zip(problem.cuts.tolist(), problem.ends.tolist(), strict=True):
            sel = t_all[i0:i1]
            reach = sel if sel.size and sel[-1] >= t1 else np.append(sel, t1)  # end exactly at the breakpoint
            sol = solve_ivp(
                fun,
                (t0, t1),
                y,
                method=self.method,
                t_eval=reach,
                rtol=rtol,
                atol=atol,
                jac=jac,
                args=(problem.p, problem.tc, problem.uc),
                max_step=problem.max_step,
            )
            stats["rhs_evals"] += int(sol.nfev)
            stats["jac_evals"] += int(sol.njev)
            stats["lu_decompositions"] += int(sol.nlu)
            stats["segments"] += 1
            if sol.status != 0 or not np.all(np.isfinite(sol.y)):
                t_fail = float(sol.t[-1]) if sol.t.size else t0
                y_fail = sol.y[:, -1] if sol.y.size else y
                raise IntegrationFailure(t_fail, y_fail, str(sol.message))
            Ys.append(sol.y[:, : sel.size].T)
            y = sol.y[:, -1].copy()
            if monitor is not None:
                monitor(t1)
            i0, t0 = i1, t1
        Y = np.vstack(Ys)
        return t_all[: Y.shape[0]], Y, stats


LSODA = ScipyBackend("lsoda", "LSODA", "LSODA (scipy.integrate.solve_ivp), compiled RHS and Jacobian")
RADAU = ScipyBackend("radau", "Radau", "Radau (scipy.integrate.solve_ivp), compiled RHS and Jacobian")
