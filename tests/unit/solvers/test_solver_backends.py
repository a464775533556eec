"""The solver backends: the registry, agreement between them, the name of the one that ran."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from dathc.errors import SimulationError
from dathc.model.layout import layout
from dathc.paper import system
from dathc.simulation import simulate
from dathc.solvers import cvode
from dathc.solvers import driver as solver
from dathc.solvers.base import IntegrationFailure, SolverBackend

X1, X2 = layout(2).state("x1"), layout(2).state("x2")

T_END = 10.0


@pytest.fixture(scope="module")
def reference() -> np.ndarray:
    _, Y, _ = solver.integrate(system(8, "F1"), t_end=T_END, method="cvode")
    return Y


def test_the_registry_lists_the_three_backends() -> None:
    assert list(solver.BACKENDS) == ["cvode", "lsoda", "radau"]
    for name, b in solver.BACKENDS.items():
        assert isinstance(b, SolverBackend) and b.name == name
        assert solver.SOLVER_NAMES[name] == b.description
        assert b.available() and b.unavailable_reason() is None
    assert solver.default_method() == "cvode" and solver.default_method(audit=True) == "lsoda"


@pytest.mark.parametrize("method", ["cvode", "lsoda", "radau"])
def test_each_backend_agrees_with_cvode_to_a_tenth_of_a_millimetre(method: str, reference: np.ndarray) -> None:
    info: dict[str, object] = {}
    t, Y, D = solver.integrate(system(8, "F1"), t_end=T_END, method=method, run_info=info)
    assert t.shape == (1001,) and Y.shape == reference.shape and D.shape[0] == t.size
    assert np.max(np.abs(Y[:, [X1, X2]] - reference[:, [X1, X2]])) < 1e-4  # [m]
    assert info["solver"] == {"name": method, "description": solver.BACKENDS[method].description}
    stats = info["solver_stats"]
    assert isinstance(stats, dict) and stats["rhs_evals"] > 0 and stats["segments"] >= 1
    if method == "cvode":
        assert stats["steps"] > 0 and stats["jac_evals"] > 0


def test_an_unknown_method_names_the_valid_ones() -> None:
    with pytest.raises(ValueError) as info:
        solver.integrate(system(8, "F1"), t_end=0.1, method="euler")
    msg = str(info.value)
    assert "\n" not in msg and "'euler'" in msg and "cvode, lsoda or radau" in msg


def test_the_audit_is_refused_by_cvode_and_runs_with_radau() -> None:
    sp = system(8, "F1")
    with pytest.raises(ValueError, match="audit runs with lsoda or radau"):
        solver.integrate(sp, t_end=0.1, audit=True, method="cvode")
    _, Y, _ = solver.integrate(sp, t_end=0.1, audit=True, method="radau")
    assert Y.shape[1] > 13


def test_meta_names_the_backend_that_ran(monkeypatch: pytest.MonkeyPatch) -> None:
    sp = system(8, "F1")
    res = simulate(sp, t_end=1.0)
    assert res.meta["solver"]["name"] == "cvode"
    assert res.meta["solver_stats"]["steps"] > 0
    monkeypatch.setattr(cvode, "available", lambda: False)
    monkeypatch.setattr(cvode, "unavailable_reason", lambda: "scikit-sundae is not installed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        res = simulate(sp, t_end=1.0)
    assert res.meta["solver"] == {"name": "lsoda", "description": solver.SOLVER_NAMES["lsoda"]}
    assert res.meta["solver_stats"]["rhs_evals"] > 0 and res.meta["solver_stats"]["jac_evals"] > 0
    with pytest.raises(SimulationError, match="method cvode: the SUNDIALS libraries cannot be used"):
        solver.integrate(sp, t_end=1.0, method="cvode")


def test_cvode_counters_add_up_over_the_restarts() -> None:
    sp = system(1, "F1")
    first, both = {}, {}  # type: ignore[var-annotated]
    solver.integrate(sp, t_end=50.0, run_info=first)
    solver.integrate(sp, t_end=51.0, run_info=both)
    a, b = first["solver_stats"], both["solver_stats"]
    assert (a["segments"], b["segments"]) == (1, 2)
    assert b["steps"] > a["steps"]  # CVodeReInit resets CVODE's own counters; the backend sums them


def test_a_backend_failure_becomes_a_simulation_error(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(problem):  # type: ignore[no-untyped-def]
        raise IntegrationFailure(0.25, problem.y0, "step size too small")

    monkeypatch.setattr(solver.BACKENDS["radau"], "integrate", fail)
    with pytest.raises(SimulationError) as info:
        solver.integrate(system(8, "F1"), t_end=1.0, method="radau")
    msg = str(info.value)
    assert msg.startswith("integrator failed at t = 0.2500 s (step size too small); state: x1=")


def test_the_backends_integrate_a_model_they_were_given() -> None:
    """The solvers know no model: a problem brings its functions. A decay dy/dt = -k y, its C
    callbacks compiled here, integrates with every backend to exp(-k t), and CVODE's counters come
    back in the result (no module global)."""
    import dataclasses

    from numba import carray, cfunc, njit

    from dathc.model.compiled import C_SIGNATURE
    from dathc.solvers.base import Problem

    @cfunc(C_SIGNATURE)
    def decay(t, y_ptr, out_ptr, data):  # type: ignore[no-untyped-def]
        carray(out_ptr, (1,))[0] = -data[0] * carray(y_ptr, (1,))[0]
        return 0

    @cfunc(C_SIGNATURE)
    def decay_jac(t, y_ptr, J_ptr, data):  # type: ignore[no-untyped-def]
        carray(J_ptr, (1,))[0] = -data[0]
        return 0

    @njit
    def rhs(t, y, p, tc, uc):  # type: ignore[no-untyped-def]
        return -p[0] * y

    @njit
    def jac(t, y, p, tc, uc, scale):  # type: ignore[no-untyped-def]
        return np.full((1, 1), -p[0])

    k, t_all = 2.0, np.linspace(0.0, 1.0, 11)
    problem = Problem(
        p=np.array([k]), tc=np.zeros(2), uc=np.zeros(2), y0=np.array([1.0]), t_all=t_all,
        cuts=np.array([0.5, 1.0]), ends=np.array([6, 11]), rtol=1e-10, atol=np.array([1e-12]),
        scale=np.array([1.0]), max_step=0.1, rhs=rhs, jacobian=jac,
        c_rhs=decay.address, c_jac=decay_jac.address, c_data=np.array([k]),
    )  # fmt: skip
    assert not hasattr(cvode, "LAST_STATS")
    for name, b in solver.BACKENDS.items():
        t, Y, stats = b.integrate(problem)
        assert Y.shape == (11, 1) and np.allclose(Y[:, 0], np.exp(-k * t), rtol=1e-6), name
        assert stats["segments"] == 2 and stats["rhs_evals"] > 0, name
    t, Y, stats = solver.CVODE.integrate(problem)
    assert stats["steps"] > 0 and stats["jac_evals"] > 0
    with pytest.raises(ValueError, match="C callbacks"):
        solver.CVODE.integrate(dataclasses.replace(problem, c_data=None))


def test_the_c_callbacks_load_from_the_cache() -> None:
    """The model's C callbacks and CVODE's adapters are module-level cfuncs, not closures, so a new
    process loads them from numba's on-disk cache instead of compiling them (seconds) again."""
    import subprocess
    import sys

    code = (
        "from dathc.model import compiled; from dathc.solvers import cvode; "
        "print([f.cache_hits for f in (compiled._rhs_c, compiled._jac_c, cvode._rhs_c, cvode._jac_c)])"
    )
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300) for _ in "12"]
    assert all(r.returncode == 0 for r in runs), runs[-1].stderr
    assert runs[-1].stdout.split() == ["[1,", "1,", "1,", "1]"]
