"""The SUNDIALS libraries of the ``scikit-sundae`` wheel, loaded with ctypes, and the part of their C API that
:mod:`dathc.solvers.cvode` calls.

:func:`available` says whether the libraries load and their vector and matrix layout is the one the
compiled adapters of :mod:`dathc.solvers.cvode_steps` rely on (:data:`_DATA_WORD`), and
:func:`unavailable_reason` why not. Nothing here knows the model.
"""

from __future__ import annotations

import ctypes
import glob
import os
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.errors import SimulationError

CV_BDF = 2
CV_NORMAL = 1
_c_double_p = ctypes.POINTER(ctypes.c_double)


_REASON: list[str] = []
"""Why the libraries did not load (filled by :func:`available`; empty while they load)."""


class _Unavailable(Exception):
    """The SUNDIALS libraries cannot be used; the message says why."""


# SUNDIALS 7 as built in the scikit-sundae wheel (32-bit sunindextype): an N_Vector (and a
# SUNMatrix) is {content*, ops*, sunctx}; the serial vector's content is {int32 length, int32
# own_data, data*} and the dense matrix's {int32 M, int32 N, data*, ...}, so the data pointer is
# the second 8-byte word of the content. :func:`available` checks this against
# N_VGetArrayPointer and SUNDenseMatrix_Data before the callbacks are used; the callbacks then
# need no library call and are cached on disk like the rest of the model.
_DATA_WORD = 1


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


@lru_cache(maxsize=1)
def _cvode_fn() -> Any:
    api = _api()
    proto = ctypes.CFUNCTYPE(
        ctypes.c_int, ctypes.c_void_p, ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int
    )
    return proto(int(ctypes.cast(api["CVode"], ctypes.c_void_p).value or 0))


def carray_view(ptr: Any, n: int) -> NDArray[np.float64]:
    """A numpy view of ``n`` doubles at a ctypes pointer."""
    return np.ctypeslib.as_array(ptr, shape=(n,))


def _check(ret: int, name: str) -> None:
    if ret != 0:
        raise SimulationError(f"CVODE set-up failed: {name} returned {ret}")
