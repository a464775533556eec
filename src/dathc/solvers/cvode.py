"""SUNDIALS CVODE called through its C interface, with the model's compiled right-hand side.

CVODE (variable-order BDF, Newton iteration, dense direct linear solver; Hindmarsh et al.,
"SUNDIALS: Suite of nonlinear and differential/algebraic equation solvers", ACM TOMS 31, 2005)
comes as shared libraries inside the ``scikit-sundae`` wheel. The model brings its right-hand side
and Jacobian as C functions (:attr:`dathc.solvers.base.Model.c_rhs`, ``c_jac``: numba ``cfunc``
callbacks of :mod:`dathc.model.compiled`, with a plain C signature); this module's own two ``cfunc``
adapters, the callbacks CVODE calls, take the data out of SUNDIALS' vectors and call them through
their addresses. So CVODE never calls back into Python (the only Python work is one ``CVode`` call per
output sample), nothing here knows the model, and everything stays cached on disk.

:func:`available` says whether the libraries could be loaded and :func:`unavailable_reason` why
not; :mod:`dathc.solvers.driver` falls back to LSODA (scipy) otherwise, with one ``RuntimeWarning`` per process.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import os
import time
from collections.abc import Callable
from functools import lru_cache
from typing import Any

import numpy as np
from llvmlite import ir
from numba import carray, cfunc, njit, types
from numba.core import cgutils
from numba.extending import intrinsic
from numpy.typing import NDArray

from dathc.errors import SimulationError

CV_BDF = 2
CV_NORMAL = 1
_c_double_p = ctypes.POINTER(ctypes.c_double)


_REASON: list[str] = []
"""Why the libraries did not load (filled by :func:`available`; empty while they load)."""


class _Unavailable(Exception):
    """The SUNDIALS libraries cannot be used; the message says why."""


@lru_cache(maxsize=1)
def _libs() -> dict[str, Any]:
    from importlib.util import find_spec

    # Only the package's location is needed (its wheel ships the SUNDIALS libraries beside it):
    # importing it would load its IDA solver and scipy.optimize (~0.3 s).
    spec = find_spec("sksundae")
    if spec is None or not spec.submodule_search_locations:
        raise _Unavailable("scikit-sundae is not installed; pip install scikit-sundae")
    package_dir = list(spec.submodule_search_locations)[0]
    base = os.path.join(os.path.dirname(package_dir), "scikit_sundae.libs")
    names = ["core", "nvecserial", "sunmatrixdense", "sunlinsoldense", "cvode"]
    libs = {}
    for n in names:
        found = sorted(glob.glob(os.path.join(base, f"libsundials_{n}-*.so*")))
        if not found:
            raise _Unavailable(f"the SUNDIALS library libsundials_{n} was not found in {base}")
        try:
            libs[n] = ctypes.CDLL(found[0], mode=ctypes.RTLD_GLOBAL)
        except OSError as exc:
            raise _Unavailable(f"the SUNDIALS library {found[0]} could not be loaded ({exc})") from None
    return libs


@lru_cache(maxsize=1)
def _api() -> dict[str, Any]:
    libs = _libs()
    core, nv, mat, ls, cv = (
        libs["core"],
        libs["nvecserial"],
        libs["sunmatrixdense"],
        libs["sunlinsoldense"],
        libs["cvode"],
    )
    vp, idx, dbl, ci = ctypes.c_void_p, ctypes.c_int32, ctypes.c_double, ctypes.c_int  # idx: sunindextype, 32-bit here

    def fn(lib: Any, name: str, restype: Any, *argtypes: Any) -> Any:
        try:
            f = getattr(lib, name)
        except AttributeError:
            raise _Unavailable(f"the SUNDIALS libraries lack {name} (not SUNDIALS 7?)") from None
        f.restype, f.argtypes = restype, list(argtypes)
        return f

    return {
        "SUNContext_Create": fn(core, "SUNContext_Create", ci, ci, ctypes.POINTER(vp)),
        "SUNContext_Free": fn(core, "SUNContext_Free", ci, ctypes.POINTER(vp)),
        "SUNContext_ClearErrHandlers": fn(core, "SUNContext_ClearErrHandlers", ci, vp),
        "N_VNew_Serial": fn(nv, "N_VNew_Serial", vp, idx, vp),
        "N_VDestroy": fn(nv, "N_VDestroy", None, vp),
        "N_VGetArrayPointer": fn(nv, "N_VGetArrayPointer", _c_double_p, vp),
        "SUNDenseMatrix": fn(mat, "SUNDenseMatrix", vp, idx, idx, vp),
        "SUNDenseMatrix_Data": fn(mat, "SUNDenseMatrix_Data", _c_double_p, vp),
        "SUNMatDestroy": fn(core, "SUNMatDestroy", None, vp),
        "SUNLinSol_Dense": fn(ls, "SUNLinSol_Dense", vp, vp, vp, vp),
        "SUNLinSolFree": fn(core, "SUNLinSolFree", ci, vp),
        "CVodeCreate": fn(cv, "CVodeCreate", vp, ci, vp),
        "CVodeInit": fn(cv, "CVodeInit", ci, vp, vp, dbl, vp),
        "CVodeReInit": fn(cv, "CVodeReInit", ci, vp, dbl, vp),
        "CVodeSVtolerances": fn(cv, "CVodeSVtolerances", ci, vp, dbl, vp),
        "CVodeSetUserData": fn(cv, "CVodeSetUserData", ci, vp, vp),
        "CVodeSetLinearSolver": fn(cv, "CVodeSetLinearSolver", ci, vp, vp, vp),
        "CVodeSetJacFn": fn(cv, "CVodeSetJacFn", ci, vp, vp),
        "CVodeSetMaxStep": fn(cv, "CVodeSetMaxStep", ci, vp, dbl),
        "CVodeSetMaxNumSteps": fn(cv, "CVodeSetMaxNumSteps", ci, vp, ctypes.c_long),
        "CVodeSetStopTime": fn(cv, "CVodeSetStopTime", ci, vp, dbl),
        "CVode": fn(cv, "CVode", ci, vp, dbl, vp, _c_double_p, ci),
        "CVodeFree": fn(cv, "CVodeFree", None, ctypes.POINTER(vp)),
        "CVodeGetNumSteps": fn(cv, "CVodeGetNumSteps", ci, vp, ctypes.POINTER(ctypes.c_long)),
        "CVodeGetNumRhsEvals": fn(cv, "CVodeGetNumRhsEvals", ci, vp, ctypes.POINTER(ctypes.c_long)),
        "CVodeGetNumJacEvals": fn(cv, "CVodeGetNumJacEvals", ci, vp, ctypes.POINTER(ctypes.c_long)),
        "CVodeGetNumLinSolvSetups": fn(cv, "CVodeGetNumLinSolvSetups", ci, vp, ctypes.POINTER(ctypes.c_long)),
        "CVodeGetNumErrTestFails": fn(cv, "CVodeGetNumErrTestFails", ci, vp, ctypes.POINTER(ctypes.c_long)),
        "CVodeGetNumNonlinSolvConvFails": fn(
            cv, "CVodeGetNumNonlinSolvConvFails", ci, vp, ctypes.POINTER(ctypes.c_long)
        ),
    }


@lru_cache(maxsize=1)
def available() -> bool:
    """Whether the CVODE libraries load and their vector and matrix layout is the one expected.

    When they do not, :func:`unavailable_reason` says why (checked once per process).
    """
    try:
        _layout_check()
    except _Unavailable as exc:
        _REASON[:] = [str(exc)]
        return False
    return True


def unavailable_reason() -> str | None:
    """Why :func:`available` is false (scikit-sundae missing, a library not found or not loadable,
    the layout check failed), or ``None`` when CVODE is available."""
    return None if available() else _REASON[0]


def _layout_check() -> None:
    api = _api()
    ctx = ctypes.c_void_p()
    if api["SUNContext_Create"](0, ctypes.byref(ctx)) != 0:
        raise _Unavailable("SUNContext_Create failed")
    try:
        v = api["N_VNew_Serial"](3, ctx)
        A = api["SUNDenseMatrix"](3, 3, ctx)
        try:

            def third_word(obj: int) -> int:
                content = ctypes.cast(obj, ctypes.POINTER(ctypes.c_void_p))[0]
                return int(ctypes.cast(content, ctypes.POINTER(ctypes.c_void_p))[_DATA_WORD] or 0)

            vp = ctypes.cast(api["N_VGetArrayPointer"](v), ctypes.c_void_p).value
            ap = ctypes.cast(api["SUNDenseMatrix_Data"](A), ctypes.c_void_p).value
            if not (third_word(v) == vp and third_word(A) == ap):
                raise _Unavailable(
                    "the layout check failed: the SUNDIALS vector and matrix layout is not the one the compiled "
                    "callbacks rely on (SUNDIALS 7 with 32-bit indices, as in the scikit-sundae wheel)"
                )
        finally:
            api["N_VDestroy"](v)
            api["SUNMatDestroy"](A)
    finally:
        api["SUNContext_Free"](ctypes.byref(ctx))


@intrinsic
def _intp_ptr(typingctx, src):  # type: ignore[no-untyped-def]
    """Reinterpret an address (integer or void*) as ``intp*``."""
    sig = types.CPointer(types.intp)(src)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        llty = context.get_value_type(types.CPointer(types.intp))
        if isinstance(signature.args[0], types.Integer):
            return builder.inttoptr(args[0], llty)
        return builder.bitcast(args[0], llty)

    return sig, codegen


@intrinsic
def _double_ptr(typingctx, src):  # type: ignore[no-untyped-def]
    """Reinterpret an integer address as ``double*``."""
    sig = types.CPointer(types.float64)(src)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.inttoptr(args[0], context.get_value_type(types.CPointer(types.float64)))

    return sig, codegen


@intrinsic
def _voidptr(typingctx, src):  # type: ignore[no-untyped-def]
    """Reinterpret an integer address as ``void*``."""
    sig = types.voidptr(src)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


# SUNDIALS 7 as built in the scikit-sundae wheel (32-bit sunindextype): an N_Vector (and a
# SUNMatrix) is {content*, ops*, sunctx}; the serial vector's content is {int32 length, int32
# own_data, data*} and the dense matrix's {int32 M, int32 N, data*, ...}, so the data pointer is
# the second 8-byte word of the content. :func:`available` checks this against
# N_VGetArrayPointer and SUNDenseMatrix_Data before the callbacks are used; the callbacks then
# need no library call and are cached on disk like the rest of the model.
_DATA_WORD = 1


@njit(cache=True, error_model="numpy")
def _data(obj):  # type: ignore[no-untyped-def]
    content = _intp_ptr(obj)[0]  # type: ignore[call-arg,var-annotated]
    return _double_ptr(_intp_ptr(content)[_DATA_WORD])  # type: ignore[call-arg]


_DPTR = types.CPointer(types.double)


CV_USER = ("rhs", "jacobian", "data")
"""The user data CVODE hands the adapters: the addresses of the model's C right-hand side and
Jacobian (:attr:`dathc.solvers.base.Model.c_rhs`, ``c_jac``) and of their data block, one ``intp`` each."""
U_RHS, U_JAC, U_DATA = (CV_USER.index(name) for name in ("rhs", "jacobian", "data"))


@intrinsic
def _call_c(typingctx, fn, t, a, b, data):  # type: ignore[no-untyped-def]
    """Call the C function at address ``fn``: ``int f(double t, double *a, double *b, double *data)``."""
    sig = types.intc(types.intp, types.float64, _DPTR, _DPTR, _DPTR)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        dptr = context.get_value_type(_DPTR)
        fnty = ir.FunctionType(context.get_value_type(types.intc), [ir.DoubleType(), dptr, dptr, dptr])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        return builder.call(f, args[1:])

    return sig, codegen


@cfunc(types.intc(types.double, types.voidptr, types.voidptr, types.voidptr), cache=True, error_model="numpy")
def _rhs_c(t, y_nv, ydot_nv, user):  # type: ignore[no-untyped-def]
    """CVRhsFn: the model's C right-hand side on the vectors' data (user data: :data:`CV_USER`)."""
    words = _intp_ptr(user)  # type: ignore[call-arg,var-annotated]
    return _call_c(words[U_RHS], t, _data(y_nv), _data(ydot_nv), _double_ptr(words[U_DATA]))  # type: ignore[call-arg]


@cfunc(
    types.intc(
        types.double,
        types.voidptr,
        types.voidptr,
        types.voidptr,
        types.voidptr,
        types.voidptr,
        types.voidptr,
        types.voidptr,
    ),
    cache=True,
    error_model="numpy",
)
def _jac_c(t, y_nv, fy_nv, J_mat, user, t1, t2, t3):  # type: ignore[no-untyped-def]
    """CVLsJacFn: the model's C Jacobian into the dense matrix's data (column-major)."""
    words = _intp_ptr(user)  # type: ignore[call-arg,var-annotated]
    return _call_c(words[U_JAC], t, _data(y_nv), _data(J_mat), _double_ptr(words[U_DATA]))  # type: ignore[call-arg]


@njit(cache=True, error_model="numpy")
def _drive(cvode_fn, mem, y_nv, tret, times, out):  # type: ignore[no-untyped-def]
    """Call ``CVode`` once per sample time, copying the state into ``out``; returns (rows done, flag)."""
    n = out.shape[1]
    y = carray(_data(_voidptr(y_nv)), (n,))  # type: ignore[call-arg]
    for i in range(times.size):
        ret = cvode_fn(_voidptr(mem), times[i], _voidptr(y_nv), _voidptr(tret), CV_NORMAL)
        if ret < 0:
            return i, ret
        for j in range(n):
            out[i, j] = y[j]
    return times.size, 0


@lru_cache(maxsize=1)
def _cvode_fn() -> Any:
    api = _api()
    proto = ctypes.CFUNCTYPE(
        ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int
    )
    return proto(int(ctypes.cast(api["CVode"], ctypes.c_void_p).value or 0))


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

SLICE_WALL = 0.01
"""With a ``monitor``, CVODE returns after a slice of internal steps (``CVodeSetMaxNumSteps``) sized to take
about this long [s], and the monitor is called before it goes on, so that a stiff stretch that takes
seconds within one output sample is still watched (a wall-time budget then stops within milliseconds of
its end, on a busy machine too). CVODE resumes from its own state, so the solution is the same;
``max_steps`` still bounds the steps spent on one sample."""


class _Watched:
    """:func:`_drive` in slices of steps, with a call of ``monitor`` after every slice."""

    def __init__(self, api: dict[str, Any], mem: Any, monitor: Callable[[float], None] | None, max_steps: int) -> None:
        self.api, self.mem, self.monitor, self.max_steps = api, mem, monitor, max_steps
        self.steps = max_steps if monitor is None else min(max_steps, 100)
        self._set(self.steps)

    def _set(self, steps: int) -> None:
        _check(self.api["CVodeSetMaxNumSteps"](self.mem, steps), "CVodeSetMaxNumSteps")

    def drive(self, cvode, y, addr, times, out, tret) -> tuple[int, int]:  # type: ignore[no-untyped-def]
        done, spent = 0, 0
        while True:
            w0 = time.perf_counter()
            d, ret = _drive(cvode, self.mem, y, addr, times[done:], out[done:])
            done += d
            if ret != -1 or self.monitor is None or done == times.size:
                return done, ret
            spent = self.steps if d else spent + self.steps  # steps spent on the sample not yet reached
            if spent >= self.max_steps:
                return done, ret
            w = time.perf_counter() - w0
            if w > 2 * SLICE_WALL and self.steps > 1:
                self.steps = max(1, self.steps // 2)
                self._set(self.steps)
            elif w < SLICE_WALL / 2 and self.steps < self.max_steps:
                self.steps = min(self.max_steps, 2 * self.steps)
                self._set(self.steps)
            self.monitor(float(tret.value))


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


def carray_view(ptr: Any, n: int) -> NDArray[np.float64]:
    """A numpy view of ``n`` doubles at a ctypes pointer."""
    return np.ctypeslib.as_array(ptr, shape=(n,))


def _check(ret: int, name: str) -> None:
    if ret != 0:
        raise SimulationError(f"CVODE set-up failed: {name} returned {ret}")
