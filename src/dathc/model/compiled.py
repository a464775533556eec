"""The compiled model as the solvers take it: one system's right-hand side, Jacobian and C callbacks.

The solvers (:mod:`dathc.solvers`) know no model: a problem brings its functions.
:func:`compile_system` (also :meth:`dathc.model.system.SystemParameters.compiled`) bundles them for
one system as a :class:`CompiledSystem`, which satisfies :class:`dathc.solvers.base.Model`:

* ``rhs(t, y, p, tc, uc)`` and ``jacobian(t, y, p, tc, uc, scale)`` of :mod:`dathc.model.system`
  (Eqs. 10-35) and the audit's ``rhs_audit`` (:mod:`dathc.model.audit`), called from Python
  (scipy's integrators);
* the same right-hand side and Jacobian as numba ``cfunc`` callbacks with a plain C signature
  (no SUNDIALS type), for integrators that call C (CVODE through :mod:`dathc.solvers.cvode`):
  ``int rhs(double t, double *y, double *ydot, double *data)`` and
  ``int jac(double t, double *y, double *J, double *data)`` (``J`` column-major, n x n). Both return
  0, or 1 (recoverable: retry with a smaller step) when a value is not finite. ``data`` is the block
  :attr:`CompiledSystem.c_data` (laid out as :data:`DATA_HEADER` says), which they also use as
  scratch: give each integration its own copy.

The callbacks are compiled once and cached on disk (``cache=True``) like the rest of the model; they
are module-level functions, not closures, so that numba can cache them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import carray, cfunc, njit, types
from numpy.typing import NDArray

from dathc.model.audit import AUDIT_SCALES, rhs_audit
from dathc.model.system import SystemParameters, evaluate, initial_state, jacobian, outputs, pack, rhs

DATA_HEADER = ("m", "n_states", "n_params", "n_outputs")
"""The data block the C callbacks read: this header, then the packed parameters (``n_params``),
the command profile's times and values (``m`` each), the state scales (``n_states``) and a scratch
row for the derivatives and outputs (``n_states + n_outputs``), all doubles."""
_H = len(DATA_HEADER)
D_M, D_NS, D_NP, D_NO = (DATA_HEADER.index(name) for name in ("m", "n_states", "n_params", "n_outputs"))

_DPTR = types.CPointer(types.float64)
C_SIGNATURE = types.intc(types.float64, _DPTR, _DPTR, _DPTR)
"""The C signature of both callbacks: ``int f(double t, double *y, double *out, double *data)``."""


@njit(cache=True, error_model="numpy")
def _parts(data):  # type: ignore[no-untyped-def]
    """``(p, tc, uc, scale, scratch)`` views of the data block (see :data:`DATA_HEADER`)."""
    m, ns, npar, no = int(data[D_M]), int(data[D_NS]), int(data[D_NP]), int(data[D_NO])
    block = carray(data, (_H + npar + 2 * m + ns + ns + no,))
    a = _H + npar
    return (
        block[_H:a],
        block[a : a + m],
        block[a + m : a + 2 * m],
        block[a + 2 * m : a + 2 * m + ns],
        block[a + 2 * m + ns :],
    )


@cfunc(C_SIGNATURE, cache=True, error_model="numpy")
def _rhs_c(t, y_ptr, ydot_ptr, data):  # type: ignore[no-untyped-def]
    """``ydot = f(t, y)`` (Eqs. 10-35) from the data block; 1 when a derivative is not finite."""
    n = int(data[D_NS])
    y = carray(y_ptr, (n,))
    ydot = carray(ydot_ptr, (n,))
    p, tc, uc, _, out = _parts(data)
    evaluate(t, y, p, tc, uc, out)
    bad = 0
    for i in range(n):
        ydot[i] = out[i]
        if not np.isfinite(out[i]):
            bad = 1  # recoverable: the integrator retries with a smaller step
    return bad


@cfunc(C_SIGNATURE, cache=True, error_model="numpy")
def _jac_c(t, y_ptr, J_ptr, data):  # type: ignore[no-untyped-def]
    """The compiled forward-difference Jacobian, written column-major; 1 when an entry is not finite."""
    n = int(data[D_NS])
    y = carray(y_ptr, (n,))
    J = carray(J_ptr, (n * n,))
    p, tc, uc, scale, _ = _parts(data)
    jac = jacobian(t, y.copy(), p, tc, uc, scale)
    bad = 0
    for j in range(n):
        for i in range(n):
            J[j * n + i] = jac[i, j]
            if not np.isfinite(jac[i, j]):
                bad = 1  # recoverable: the integrator retries with a smaller step
    return bad


@dataclass(frozen=True, eq=False)
class CompiledSystem:
    """One system, packed, with the compiled functions that integrate it (:class:`dathc.solvers.base.Model`)."""

    p: NDArray[np.float64]
    """Packed parameters (:func:`dathc.model.packing.pack`)."""
    tc: NDArray[np.float64]
    """Command profile times [s]."""
    uc: NDArray[np.float64]
    """Command profile values."""
    y0: NDArray[np.float64]
    """Initial state (:func:`dathc.model.system.initial_state`)."""
    scale: NDArray[np.float64]
    """State scales (:mod:`dathc.model.layout`): absolute tolerances and Jacobian steps."""
    breakpoints: tuple[float, ...]
    """The command's breakpoints [s], where an integrator restarts."""
    t_end: float
    """End of the command profile [s]."""
    state_names: tuple[str, ...]
    """Names of the states, in order."""
    n_outputs: int
    """Outputs after the derivatives in a row of :attr:`outputs`."""
    c_data: NDArray[np.float64]
    """The C callbacks' data block (:data:`DATA_HEADER`); they write its scratch part: copy it per integration."""
    rhs: Callable[..., NDArray[np.float64]] = rhs
    """``rhs(t, y, p, tc, uc) -> dy/dt``."""
    jacobian: Callable[..., NDArray[np.float64]] = jacobian
    """``jacobian(t, y, p, tc, uc, scale)`` [n_states x n_states]."""
    outputs: Callable[..., NDArray[np.float64]] = outputs
    """``outputs(t, Y, p, tc, uc)``: derivatives and outputs along a solution."""
    audit_rhs: Callable[..., NDArray[np.float64]] = rhs_audit
    """The right-hand side extended by the audit quadratures (:func:`dathc.model.audit.rhs_audit`)."""
    audit_scales: tuple[float, ...] = AUDIT_SCALES
    """Scales of the audit quadratures (their absolute tolerances are rtol times these)."""
    c_rhs: int = int(_rhs_c.address or 0)
    """Address of the C right-hand side (:data:`C_SIGNATURE`)."""
    c_jac: int = int(_jac_c.address or 0)
    """Address of the C Jacobian (:data:`C_SIGNATURE`, ``J`` column-major)."""


def compile_system(sp: SystemParameters) -> CompiledSystem:
    """``sp`` packed, with its initial state and the compiled functions (nothing is compiled per call)."""
    p = pack(sp)
    tc, uc = sp.command.arrays()
    lay = sp.layout
    scale = np.asarray(lay.scales, dtype=np.float64)
    data = _data_block(p, tc, uc, scale, lay.n_outputs)
    return CompiledSystem(
        p=p,
        tc=tc,
        uc=uc,
        y0=initial_state(sp),
        scale=scale,
        breakpoints=tuple(sp.command.breakpoints()),
        t_end=float(sp.command.t_end),
        state_names=tuple(lay.state_names),
        n_outputs=int(lay.n_outputs),
        c_data=data,
    )


def _data_block(
    p: NDArray[np.float64], tc: NDArray[np.float64], uc: NDArray[np.float64], scale: NDArray[np.float64], n_outputs: int
) -> NDArray[np.float64]:
    """The C callbacks' data block (:data:`DATA_HEADER`) of these packed parameters, command and scales."""
    n_states = scale.size
    header = np.zeros(_H)
    header[[D_M, D_NS, D_NP, D_NO]] = tc.size, n_states, p.size, n_outputs
    return np.concatenate([header, p, tc, uc, scale, np.zeros(n_states + n_outputs)]).astype(np.float64)


def held(model: CompiledSystem, command: float, p: NDArray[np.float64] | None = None) -> CompiledSystem:
    """``model`` with the PDCV command held at ``command`` [-] for all time (a profile of two equal
    points, so the right-hand side sees no breakpoint) and, given, the packed parameters ``p``
    (:func:`dathc.model.packing.pack` of a system of the same N). Used by a stepper that integrates one
    communication step at a time (:mod:`dathc.simulation.stepper`); nothing is compiled."""
    u = float(command)
    if not (math.isfinite(u) and -1.0 <= u <= 1.0):
        raise ValueError(f"command = {u:g} must lie in [-1, 1]")
    packed = model.p if p is None else np.ascontiguousarray(p, dtype=np.float64)
    if packed.shape != model.p.shape:
        raise ValueError(f"p: {packed.size} packed parameters, the model has {model.p.size}")
    tc, uc = np.array([0.0, 1.0]), np.array([u, u])
    return dataclasses.replace(
        model, p=packed, tc=tc, uc=uc, breakpoints=(), c_data=_data_block(packed, tc, uc, model.scale, model.n_outputs)
    )
