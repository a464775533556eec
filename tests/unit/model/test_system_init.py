"""The initial equilibrium (``initial_state``): the stages at rest on their contacts under gravity.

Its root finder (``_newton``) stands in for ``scipy.optimize.fsolve`` to keep scipy.optimize out of
``dathc simulate``'s start; these tests hold it to fsolve's answer and to a zero residual.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import fsolve

from dathc.model import rigs
from dathc.model.system import _newton, evaluate, initial_state, pack


def _accelerations(sp):  # type: ignore[no-untyped-def]
    lay = sp.layout
    c = 2 * lay.n_stages
    y0 = initial_state(sp).copy()
    y0[0:c:2] = 0.0
    p = pack(sp)
    tc, uc = np.array([0.0, 1.0]), np.array([0.0, 0.0])
    out = np.empty(lay.n_states + lay.n_outputs)

    def f(x):  # type: ignore[no-untyped-def]
        y = y0.copy()
        y[0:c:2] = x * 1e-6
        evaluate(0.0, y, p, tc, uc, out)
        return out[1:c:2].copy()

    return f


@pytest.mark.parametrize(("case", "load"), [(1, "F1"), (3, "F2"), (8, "F4"), (12, "F3")])
def test_initial_equilibrium_equals_fsolve(case: int, load: str) -> None:
    sp = rigs.paper_system(case, load)
    f = _accelerations(sp)
    guess = -np.arange(1.0, sp.layout.n_stages + 1.0)
    ref, _, ier, _ = fsolve(f, guess, full_output=True, xtol=1e-12)
    assert ier == 1
    y = initial_state(sp)
    c = 2 * sp.layout.n_stages
    assert np.all(y[0:c:2] < 0.0)  # pressed into the seats by gravity
    np.testing.assert_allclose(y[0:c:2] * 1e6, ref, rtol=0, atol=1e-6)  # micrometres


def test_three_stage_rig_starts_at_rest() -> None:
    # fsolve stops this one with "not making good progress" at a residual of 1e-12 m/s^2; the
    # stages must still start at their equilibrium, not at zero penetration
    sp = rigs.three_stage_rig()
    f = _accelerations(sp)
    y = initial_state(sp)
    c = 2 * sp.layout.n_stages
    x = y[0:c:2] * 1e6
    assert np.all(x < 0.0)
    assert np.max(np.abs(f(x))) < 1e-6  # [m/s^2]


def test_newton_finds_a_root_and_says_when_there_is_none() -> None:
    root = _newton(lambda x: np.array([x[0] ** 3 - 8.0, x[1] - 2.0 * x[0]]), np.array([1.0, 1.0]))
    assert root is not None
    np.testing.assert_allclose(root, [2.0, 4.0], rtol=1e-10)
    assert _newton(lambda x: x**2 + 1.0, np.array([0.5])) is None
