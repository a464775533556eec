"""The solver-backend protocol: what an integrator of the system is given and what it returns.

A backend is one module (``backend_cvode.py``, ``backend_scipy.py``) plus one entry in
:data:`dathc.solvers.driver.BACKENDS`. It integrates a :class:`Problem` (the packed system with its
compiled functions, the output times and the restarts at the command's breakpoints, the tolerances)
and returns the states at the samples with its own counters; :func:`dathc.solvers.driver.integrate`
validates the input, chooses the backend, turns an :class:`IntegrationFailure` into a
:class:`dathc.errors.SimulationError` with advice, and computes the outputs.

The solvers know no model: what they integrate comes in as a :class:`Model` (the model layer's
:class:`dathc.model.compiled.CompiledSystem`), whose functions travel in the :class:`Problem`.
No numba here: this module is cheap to import.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

Stats = dict[str, int]
"""A backend's counters, summed over the segments: any of ``steps``, ``rhs_evals``, ``jac_evals``,
``lu_decompositions``, ``error_test_failures``, ``nonlinear_convergence_failures`` (what the
integrator reports), and ``segments`` (restarts + 1)."""


Function = Callable[..., Any]
"""A compiled function of the model (a numba dispatcher), called from Python."""


class Model(Protocol):
    """A system as the solvers take it: packed, with its compiled functions
    (:class:`dathc.model.compiled.CompiledSystem`)."""

    @property
    def p(self) -> NDArray[np.float64]:
        """Packed parameters, the functions' ``p``."""
        ...

    @property
    def tc(self) -> NDArray[np.float64]:
        """Command profile times [s], the functions' ``tc``."""
        ...

    @property
    def uc(self) -> NDArray[np.float64]:
        """Command profile values, the functions' ``uc``."""
        ...

    @property
    def y0(self) -> NDArray[np.float64]:
        """Initial state."""
        ...

    @property
    def scale(self) -> NDArray[np.float64]:
        """State scales: absolute tolerances (times rtol) and Jacobian steps."""
        ...

    @property
    def breakpoints(self) -> tuple[float, ...]:
        """Times where the integration restarts [s]."""
        ...

    @property
    def t_end(self) -> float:
        """Default stop time [s]."""
        ...

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the states, for messages."""
        ...

    @property
    def n_outputs(self) -> int:
        """Outputs after the derivatives in a row of ``outputs``."""
        ...

    @property
    def rhs(self) -> Function:
        """``rhs(t, y, p, tc, uc) -> dy/dt``."""
        ...

    @property
    def jacobian(self) -> Function:
        """``jacobian(t, y, p, tc, uc, scale)`` [n_states x n_states]."""
        ...

    @property
    def outputs(self) -> Function:
        """``outputs(t, Y, p, tc, uc)``: derivatives and outputs along a solution [n_t x (n_states + n_outputs)]."""
        ...

    @property
    def audit_rhs(self) -> Function:
        """``rhs`` extended by the audit quadratures (their states after the model's)."""
        ...

    @property
    def audit_scales(self) -> tuple[float, ...]:
        """Scales of the audit quadratures."""
        ...

    @property
    def c_rhs(self) -> int:
        """Address of ``int rhs(double t, double *y, double *ydot, double *data)`` (0: none)."""
        ...

    @property
    def c_jac(self) -> int:
        """Address of ``int jac(double t, double *y, double *J, double *data)``, ``J`` column-major (0: none)."""
        ...

    @property
    def c_data(self) -> NDArray[np.float64]:
        """The block the C callbacks read as ``data`` (and write as scratch: copied per integration)."""
        ...


class System(Protocol):
    """What :func:`dathc.solvers.driver.integrate` takes: a system that compiles to a :class:`Model`
    (:class:`dathc.model.system.SystemParameters`)."""

    def compiled(self) -> Model:
        """The system packed, with its compiled functions."""
        ...


@dataclasses.dataclass(frozen=True, eq=False)
class Problem:
    """One integration from ``t_all[0]`` to ``cuts[-1]``, restarted at each cut.

    Segment ``k`` runs from ``cuts[k - 1]`` (``t_all[0]`` for the first) to ``cuts[k]`` and its
    samples are ``t_all[ends[k - 1]:ends[k]]`` (``ends[-1]`` counts as 1; a segment may hold none).
    """

    p: NDArray[np.float64]
    """Packed parameters (:attr:`Model.p`)."""
    tc: NDArray[np.float64]
    """Command profile times [s]."""
    uc: NDArray[np.float64]
    """Command profile values."""
    y0: NDArray[np.float64]
    """Initial state (the layout's states; the audit quadratures, if any, start at zero)."""
    t_all: NDArray[np.float64]
    """Sample times [s], ``t_all[0] = 0``."""
    cuts: NDArray[np.float64]
    """Segment ends [s] (the command's breakpoints inside the run, then the stop time)."""
    ends: NDArray[np.intp]
    """Sample index bounds of the segments (see above)."""
    rtol: float
    """Relative tolerance."""
    atol: NDArray[np.float64]
    """Absolute tolerances of the states."""
    scale: NDArray[np.float64]
    """State scales, for the finite-difference Jacobian."""
    max_step: float
    """Largest step [s]."""
    rhs: Function
    """``rhs(t, y, p, tc, uc) -> dy/dt`` (:attr:`Model.rhs`)."""
    jacobian: Function
    """``jacobian(t, y, p, tc, uc, scale)`` (:attr:`Model.jacobian`)."""
    c_rhs: int = 0
    """Address of the C right-hand side (:attr:`Model.c_rhs`); 0: none (backends that call C need it)."""
    c_jac: int = 0
    """Address of the C Jacobian (:attr:`Model.c_jac`)."""
    c_data: NDArray[np.float64] | None = None
    """The C callbacks' data block (:attr:`Model.c_data`); a backend integrates with a copy."""
    audit_rhs: Function | None = None
    """The right-hand side extended by the audit quadratures (:attr:`Model.audit_rhs`), for ``audit``."""
    audit_scales: tuple[float, ...] = ()
    """Scales of the audit quadratures (their absolute tolerances are rtol times these)."""
    audit: bool = False
    """Integrate the audit quadratures of :attr:`audit_rhs` alongside and return them as the last
    columns of ``Y`` (backends with :attr:`SolverBackend.supports_audit` only)."""
    monitor: Callable[[float], None] | None = None
    """Called with the simulated time reached, often enough for progress reports; may raise to stop."""
    own_jacobian: bool = False
    """Let the integrator form the Jacobian by its own finite differences instead of the compiled
    one (scipy backends only: the benchmark's baseline)."""


class IntegrationFailure(Exception):
    """The integrator failed: where it got to, the state there, and its own words."""

    def __init__(self, t: float, y: NDArray[np.float64], message: str) -> None:
        super().__init__(t, y, message)
        self.t, self.y, self.message = t, y, message

    def __str__(self) -> str:
        return f"integrator failed at t = {self.t:.4f} s: {self.message}"


@runtime_checkable
class SolverBackend(Protocol):
    """An integrator :func:`dathc.solvers.driver.integrate` can run."""

    name: str
    """Its name in :data:`dathc.solvers.driver.BACKENDS` and for ``method=``, e.g. ``"cvode"``."""
    description: str
    """One line: the integrator and how the model reaches it."""
    supports_audit: bool
    """Whether it can integrate the audit quadratures (:attr:`Problem.audit`)."""

    def available(self) -> bool:
        """Whether it can run in this process."""
        ...

    def unavailable_reason(self) -> str | None:
        """Why :meth:`available` is false; ``None`` when it is available."""
        ...

    def integrate(self, problem: Problem) -> tuple[NDArray[np.float64], NDArray[np.float64], Stats]:
        """``(t, Y, stats)``: the sample times reached, the states there [n_t x n], the counters.

        Raises :class:`IntegrationFailure` when the integrator fails or the state turns non-finite.
        """
        ...
