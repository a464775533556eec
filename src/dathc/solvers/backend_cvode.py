"""Backend ``cvode``: SUNDIALS CVODE (BDF) through its C interface (:mod:`dathc.solvers.cvode`), the default."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from dathc.solvers import cvode
from dathc.solvers.base import IntegrationFailure, Problem, Stats

_STATS = {
    "Steps": "steps",
    "RhsEvals": "rhs_evals",
    "JacEvals": "jac_evals",
    "LinSolvSetups": "lu_decompositions",
    "ErrTestFails": "error_test_failures",
    "NonlinSolvConvFails": "nonlinear_convergence_failures",
}


class CvodeBackend:
    """CVODE, variable-order BDF with a dense Newton solver; the model's compiled C callbacks
    (:attr:`dathc.solvers.base.Problem.c_rhs`, ``c_jac``), so the integrator never calls back into Python."""

    name = "cvode"
    description = "CVODE (SUNDIALS, C interface), compiled RHS and Jacobian"
    supports_audit = False

    def available(self) -> bool:
        return cvode.available()

    def unavailable_reason(self) -> str | None:
        reason = cvode.unavailable_reason()
        return None if reason is None else f"the SUNDIALS libraries cannot be used: {reason}"

    def integrate(self, problem: Problem) -> tuple[NDArray[np.float64], NDArray[np.float64], Stats]:
        if problem.audit:
            raise ValueError("method: the oil-volume audit runs with lsoda (or radau), not cvode")
        if problem.own_jacobian:
            raise ValueError("method cvode: always uses the compiled Jacobian")
        if problem.c_data is None:
            raise ValueError("method cvode: the model brings no C callbacks (c_rhs, c_jac, c_data)")
        Y, flag, t_fail, message, counters = cvode.integrate_cvode(
            problem.c_rhs,
            problem.c_jac,
            problem.c_data,
            problem.y0,
            problem.t_all,
            problem.cuts,
            problem.ends,
            problem.rtol,
            problem.atol,
            problem.max_step,
            monitor=problem.monitor,
        )
        Y = np.concatenate([problem.y0[None, :], Y])
        if flag != 0 or not np.all(np.isfinite(Y)):
            raise IntegrationFailure(t_fail, Y[-1], message)
        stats = {ours: counters[theirs] for theirs, ours in _STATS.items() if theirs in counters}
        stats["segments"] = int(problem.cuts.size)
        return problem.t_all[: Y.shape[0]], Y, stats


CVODE = CvodeBackend()
