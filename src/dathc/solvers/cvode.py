"""SUNDIALS CVODE called through its C interface, with the model's compiled right-hand side.

CVODE (variable-order BDF, Newton iteration, dense direct linear solver; Hindmarsh et al.,
"SUNDIALS: Suite of nonlinear and differential/algebraic equation solvers", ACM TOMS 31, 2005)
comes as shared libraries inside the ``scikit-sundae`` wheel. The model brings its right-hand side
and Jacobian as C functions (:attr:`dathc.solvers.base.Model.c_rhs`, ``c_jac``: numba ``cfunc``
callbacks of :mod:`dathc.model.compiled`, with a plain C signature); two ``cfunc`` adapters, the
callbacks CVODE calls, take the data out of SUNDIALS' vectors and call them through their addresses.
So CVODE never calls back into Python (the only Python work is one ``CVode`` call per chunk of output
samples), nothing here knows the model, and everything stays cached on disk.

Three modules, one seam each:

- :mod:`dathc.solvers.sundials`: loading the libraries, the ctypes binding of their API, the layout check;
- :mod:`dathc.solvers.cvode_steps`: the compiled adapters and the watched slices of steps;
- this module: the integration loop over the segments, with its statistics (:func:`integrate_cvode`).

:func:`available` says whether the libraries could be loaded and :func:`unavailable_reason` why
not; :mod:`dathc.solvers.driver` falls back to LSODA (scipy) otherwise, with one ``RuntimeWarning`` per process.
The names of the other two modules stay importable from here (``cvode._api``, ``cvode._rhs_c``, ...);
to patch one, patch it in its own module.
"""

from __future__ import annotations

import contextlib
import ctypes
import time
from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.errors import SimulationError
from dathc.solvers.cvode_steps import CV_USER, U_DATA, U_JAC, U_RHS, _drive, _Watched
from dathc.solvers.cvode_steps import SLICE_WALL as SLICE_WALL
from dathc.solvers.cvode_steps import _jac_c as _jac_c
from dathc.solvers.cvode_steps import _rhs_c as _rhs_c
from dathc.solvers.sundials import _DATA_WORD as _DATA_WORD
from dathc.solvers.sundials import CV_BDF, _api, _check, _cvode_fn, carray_view
from dathc.solvers.sundials import CV_NORMAL as CV_NORMAL
from dathc.solvers.sundials import _libs as _libs
from dathc.solvers.sundials import _Unavailable as _Unavailable
from dathc.solvers.sundials import available as available
from dathc.solvers.sundials import unavailable_reason as unavailable_reason

STAT_KEYS = ("Steps", "RhsEvals", "JacEvals", "LinSolvSetups", "ErrTestFails", "NonlinSolvConvFails")


def _read_stats(api: dict[str, Any], mem: Any) -> dict[str, int]:
    """CVODE's counters since the last (re)initialisation."""
    out = {}
    for key in STAT_KEYS:
        value = ctypes.c_long(0)
        api[f"CVodeGetNum{key}"](mem, ctypes.byref(value))
        out[key] = value.value
    return out


CHUNK_WALL = (0.01, 0.05)
"""With a ``monitor``, the samples are driven in chunks whose wall time is kept in this range [s]:
the chunk doubles when it took less than the first value and halves when it took more than the second."""

CHUNK_MAX = 1024
"""Most output samples in one chunk. The wall time between two monitor calls is bounded by the slices
of steps (:data:`SLICE_WALL`) when the solution turns stiff suddenly, so a chunk may be long: with
16 samples at most, the 600 or so calls into CVODE of a 10,000-sample run cost 10 % of it (a sweep's
runs always have a budget, so a monitor); with 1024, some 20 calls."""


def integrate_cvode(
    c_rhs: int,
    c_jac: int,
    c_data: NDArray[np.float64],
    y0: NDArray[np.float64],
    t_all: NDArray[np.float64],
    cuts: NDArray[np.float64],
    ends: NDArray[np.intp],
    rtol: float,
    atol: NDArray[np.float64],
    max_step: float,
    max_steps: int = 200_000,
    monitor: Callable[[float], None] | None = None,
) -> tuple[NDArray[np.float64], int, float, str, dict[str, int]]:
    """Integrate with CVODE from ``t_all[0]``, restarting at each cut.

    The right-hand side and the Jacobian are the C functions at ``c_rhs`` and ``c_jac``
    (:attr:`dathc.solvers.base.Model.c_rhs`), called with a copy of ``c_data``.

    Segment ``k`` runs from ``cuts[k - 1]`` (``t_all[0]`` for the first) to ``cuts[k]``; the
    integrator restarts at its start, integrates to ``cuts[k]`` and the solution is recorded at the
    samples ``t_all[ends[k - 1]:ends[k]]`` (``ends[-1]`` counts as 1; a segment may hold none).

    ``monitor(t)``, if given, is called after every chunk of samples and every segment with the
    time reached [s]; the chunks are sized so that calls come every 0.01-0.05 s of wall time (see
    :data:`CHUNK_WALL`). It may raise to stop the run (the CVODE memory is freed). Without a
    monitor each segment is driven in one compiled loop. The solution is the same either way:
    CVODE is called with the same output times.

    Returns
    -------
    Y : ndarray
        [n_done x n_states], the states at ``t_all[1 : 1 + n_done]`` (fewer rows than samples
        when the solver failed).
    flag : int
        0 on success, else CVODE's negative return flag.
    t_fail : float
        Time reached when it failed.
    message : str
        Empty on success.
    stats : dict
        CVODE's counters (:data:`STAT_KEYS`) summed over the segments, also after a failure.
    """
    if not (c_rhs and c_jac):
        raise ValueError("cvode: the model brings no C right-hand side and Jacobian (c_rhs, c_jac)")
    api = _api()
    n = y0.size
    data = np.array(c_data, dtype=np.float64)  # the callbacks' own copy: they write its scratch part
    user = np.zeros(len(CV_USER), dtype=np.intp)
    user[[U_RHS, U_JAC, U_DATA]] = c_rhs, c_jac, data.ctypes.data
    ctx = ctypes.c_void_p()
    if api["SUNContext_Create"](0, ctypes.byref(ctx)) != 0:
        return np.empty((0, n)), -100, 0.0, "SUNContext_Create failed", dict.fromkeys(STAT_KEYS, 0)
    api["SUNContext_ClearErrHandlers"](ctx)  # failures are reported as SimulationError, not printed
    y = api["N_VNew_Serial"](n, ctx)
    av = api["N_VNew_Serial"](n, ctx)
    yv = carray_view(api["N_VGetArrayPointer"](y), n)
    avv = carray_view(api["N_VGetArrayPointer"](av), n)
    yv[:] = y0
    avv[:] = atol
    mem = api["CVodeCreate"](CV_BDF, ctx)
    A = api["SUNDenseMatrix"](n, n, ctx)
    LS = api["SUNLinSol_Dense"](y, A, ctx)
    times = np.ascontiguousarray(t_all, dtype=np.float64)
    out = np.empty((max(times.size - 1, 0), n))  # row i holds the state at times[i + 1]
    tret = ctypes.c_double(0.0)
    addr = ctypes.addressof(tret)
    one = np.empty((1, n))
    chunk = 1
    stats = dict.fromkeys(STAT_KEYS, 0)
    try:
        _check(api["CVodeInit"](mem, ctypes.c_void_p(_rhs_c.address), float(times[0]), y), "CVodeInit")
        _check(api["CVodeSVtolerances"](mem, rtol, av), "CVodeSVtolerances")
        _check(api["CVodeSetUserData"](mem, user.ctypes.data), "CVodeSetUserData")
        _check(api["CVodeSetLinearSolver"](mem, LS, A), "CVodeSetLinearSolver")
        _check(api["CVodeSetJacFn"](mem, ctypes.c_void_p(_jac_c.address)), "CVodeSetJacFn")
        _check(api["CVodeSetMaxStep"](mem, max_step), "CVodeSetMaxStep")
        watched = _Watched(api, mem, monitor, max_steps)
        cvode = _cvode_fn()
        i0 = 1
        t_start = float(times[0])
        for k in range(cuts.size):
            t_stop, i1 = float(cuts[k]), int(ends[k])
            if k > 0:
                for key, value in _read_stats(api, mem).items():
                    stats[key] += value
                _check(api["CVodeReInit"](mem, t_start, y), "CVodeReInit")
            _check(api["CVodeSetStopTime"](mem, t_stop), "CVodeSetStopTime")
            i = i0
            while i < i1:
                j = i1 if monitor is None else min(i1, i + chunk)
                w0 = time.perf_counter()
                done, ret = watched.drive(cvode, y, addr, times[i:j], out[i - 1 : j - 1], tret)
                if ret < 0:
                    return out[: i - 1 + done], ret, tret.value, _FLAGS.get(ret, f"CVODE flag {ret}"), stats
                i = j
                if monitor is not None:
                    w = time.perf_counter() - w0
                    if w < CHUNK_WALL[0]:
                        chunk = min(2 * chunk, CHUNK_MAX)
                    elif w > CHUNK_WALL[1]:
                        chunk = max(1, chunk // 2)
                    monitor(float(times[j - 1]))
            if i1 == i0 or times[i1 - 1] < t_stop:  # reach the breakpoint itself
                _, ret = watched.drive(cvode, y, addr, np.array([t_stop]), one, tret)
                if ret < 0:
                    return out[: i1 - 1], ret, tret.value, _FLAGS.get(ret, f"CVODE flag {ret}"), stats
                if monitor is not None:
                    monitor(t_stop)
            i0, t_start = i1, t_stop
    finally:
        for key, value in _read_stats(api, mem).items():  # the returned dict is this one
            stats[key] += value
        pmem = ctypes.c_void_p(mem)
        api["CVodeFree"](ctypes.byref(pmem))
        api["SUNLinSolFree"](LS)
        api["SUNMatDestroy"](A)
        api["N_VDestroy"](y)
        api["N_VDestroy"](av)
        api["SUNContext_Free"](ctypes.byref(ctx))
    return out[: int(ends[-1]) - 1] if ends.size else out[:0], 0, 0.0, "", stats


class CvodeSession:
    """One CVODE memory kept for many integrations of one system, each restarted at its start.

    A stepper (:class:`dathc.solvers.driver.Stepping`) integrates thousands of short stretches; setting
    CVODE up for each (context, vectors, matrix, linear solver) would cost more than the stretch.
    Here it is set up once with the tolerances; :meth:`advance` integrates to the stretch's end
    (``CVodeSetStopTime``: never past it), going on from where the last stretch ended when it starts
    there with the same data, and re-initialising CVODE otherwise (``CVodeReInit``, as
    :func:`integrate_cvode` does at every cut): after :meth:`set_data` or from another state.
    :meth:`set_data` puts another data block of the same system (a new held command) in place.
    Call :meth:`close` to free it (also done when it is garbage-collected).
    """

    def __init__(
        self,
        c_rhs: int,
        c_jac: int,
        c_data: NDArray[np.float64],
        atol: NDArray[np.float64],
        rtol: float,
        max_step: float,
        max_steps: int = 200_000,
    ) -> None:
        if not (c_rhs and c_jac):
            raise ValueError("cvode: the model brings no C right-hand side and Jacobian (c_rhs, c_jac)")
        api = self._api = _api()
        n = self.n = int(atol.size)
        self.data = np.array(c_data, dtype=np.float64)  # the callbacks' own copy: they write its scratch part
        self.user = np.zeros(len(CV_USER), dtype=np.intp)
        self.user[[U_RHS, U_JAC, U_DATA]] = c_rhs, c_jac, self.data.ctypes.data
        self.stats = dict.fromkeys(STAT_KEYS, 0)
        self._closed = True
        ctx = self._ctx = ctypes.c_void_p()
        if api["SUNContext_Create"](0, ctypes.byref(ctx)) != 0:
            raise SimulationError("CVODE set-up failed: SUNContext_Create")
        api["SUNContext_ClearErrHandlers"](ctx)
        self._y = api["N_VNew_Serial"](n, ctx)
        self._av = api["N_VNew_Serial"](n, ctx)
        self._yv = carray_view(api["N_VGetArrayPointer"](self._y), n)
        carray_view(api["N_VGetArrayPointer"](self._av), n)[:] = atol
        self._mem = api["CVodeCreate"](CV_BDF, ctx)
        self._A = api["SUNDenseMatrix"](n, n, ctx)
        self._LS = api["SUNLinSol_Dense"](self._y, self._A, ctx)
        self._closed = False
        self._tret = ctypes.c_double(0.0)
        self._addr = ctypes.addressof(self._tret)
        self._one = np.empty((1, n))
        self._initialised = False
        self._settings = (rtol, max_step, max_steps)
        self._last: tuple[float, NDArray[np.float64]] | None = None
        self.restarts = 0
        """Integrations (re)started: the first, and every one after new data or from another state."""

    def _init(self, t0: float) -> None:
        api, mem = self._api, self._mem
        rtol, max_step, max_steps = self._settings
        _check(api["CVodeInit"](mem, ctypes.c_void_p(_rhs_c.address), t0, self._y), "CVodeInit")
        _check(api["CVodeSVtolerances"](mem, rtol, self._av), "CVodeSVtolerances")
        _check(api["CVodeSetUserData"](mem, self.user.ctypes.data), "CVodeSetUserData")
        _check(api["CVodeSetLinearSolver"](mem, self._LS, self._A), "CVodeSetLinearSolver")
        _check(api["CVodeSetJacFn"](mem, ctypes.c_void_p(_jac_c.address)), "CVodeSetJacFn")
        _check(api["CVodeSetMaxStep"](mem, max_step), "CVodeSetMaxStep")
        _check(api["CVodeSetMaxNumSteps"](mem, max_steps), "CVodeSetMaxNumSteps")
        self._initialised = True

    def set_data(self, c_data: NDArray[np.float64]) -> None:
        """Use the data block ``c_data`` (the same system's layout, any command length) from the next
        :meth:`advance` on; the callbacks find it through the user data, read at every call."""
        self._last = None  # the right-hand side changes: the next advance restarts
        if c_data.size == self.data.size:
            self.data[:] = c_data
        else:
            self.data = np.array(c_data, dtype=np.float64)
            self.user[U_DATA] = self.data.ctypes.data

    def advance(self, y0: NDArray[np.float64], t0: float, t1: float) -> tuple[NDArray[np.float64], int, float, str]:
        """Integrate from ``y0`` at ``t0`` to ``t1`` [s]: ``(y1, flag, t_reached, message)``, flag 0 on
        success (else CVODE's negative flag, ``y1`` the last state reached)."""
        if self._closed:
            raise ValueError("cvode: the session is closed")
        api, mem = self._api, self._mem
        going_on = self._last is not None and self._last[0] == t0 and np.array_equal(self._last[1], y0)
        if not going_on:  # a new start, a new data block or another state: restart
            self._yv[:] = y0
            if not self._initialised:
                self._init(t0)
            else:
                for key, value in _read_stats(api, mem).items():
                    self.stats[key] += value
                _check(api["CVodeReInit"](mem, t0, self._y), "CVodeReInit")
            self.restarts += 1
        self._last = None
        _check(api["CVodeSetStopTime"](mem, t1), "CVodeSetStopTime")
        _, ret = _drive(_cvode_fn(), mem, self._y, self._addr, np.array([t1]), self._one)
        if ret < 0:
            return self._yv.copy(), ret, self._tret.value, _FLAGS.get(ret, f"CVODE flag {ret}")
        y1 = self._one[0].copy()
        self._last = (t1, y1.copy())
        return y1, 0, t1, ""

    def counters(self) -> dict[str, int]:
        """CVODE's counters summed over every :meth:`advance` so far."""
        if self._closed or not self._initialised:
            return dict(self.stats)
        now = _read_stats(self._api, self._mem)
        return {key: self.stats[key] + now[key] for key in STAT_KEYS}

    def close(self) -> None:
        """Free CVODE's memory (idempotent)."""
        if self._closed:
            return
        self._closed = True
        api = self._api
        pmem = ctypes.c_void_p(self._mem)
        api["CVodeFree"](ctypes.byref(pmem))
        api["SUNLinSolFree"](self._LS)
        api["SUNMatDestroy"](self._A)
        api["N_VDestroy"](self._y)
        api["N_VDestroy"](self._av)
        api["SUNContext_Free"](ctypes.byref(self._ctx))

    def __del__(self) -> None:
        with contextlib.suppress(Exception):
            self.close()


_FLAGS = {
    -1: "too many steps (CV_TOO_MUCH_WORK)",
    -2: "could not satisfy the accuracy demanded (CV_TOO_MUCH_ACC)",
    -3: "error test failed repeatedly (CV_ERR_FAILURE)",
    -4: "corrector convergence failed repeatedly (CV_CONV_FAILURE)",
    -8: "the right-hand side failed unrecoverably (CV_RHSFUNC_FAIL)",
    -9: "the right-hand side failed at the first call (CV_FIRST_RHSFUNC_ERR)",
    -10: "the right-hand side failed repeatedly with recoverable errors (CV_REPTD_RHSFUNC_ERR)",
    -11: "the right-hand side failed and could not recover (CV_UNREC_RHSFUNC_ERR)",
}
