"""Convergence over the whole study: rtol ten times tighter changes no verdict, onset, peak lowering speed
or raising amplitude (tests/runtools.py: a limit cycle in the raising does not converge point by point)."""

from __future__ import annotations

import pytest

from dathc.paper import run
from dathc.solvers.driver import DEFAULT_RTOL
from runtools import converged


@pytest.mark.parametrize("case_number", range(1, 13))
def test_every_run_converges(case_number: int) -> None:
    for load in ("F1", "F2", "F3", "F4"):
        a = run(case_number, load)
        b = run(case_number, load, rtol=DEFAULT_RTOL / 10)
        assert not converged(a, b), (case_number, load, converged(a, b))
