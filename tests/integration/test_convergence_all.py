"""Convergence over the whole study: rtol ten times tighter moves no x2(t) by 0.1 mm (about 7 s)."""

from __future__ import annotations

import numpy as np
import pytest

from dathc.paper import run
from dathc.solvers.driver import DEFAULT_RTOL


@pytest.mark.parametrize("case_number", range(1, 13))
def test_every_run_converges(case_number: int) -> None:
    for load in ("F1", "F2", "F3", "F4"):
        a = run(case_number, load)
        b = run(case_number, load, rtol=DEFAULT_RTOL / 10)
        assert np.max(np.abs(a.data["x2"] - b.data["x2"])) < 1e-4, (case_number, load)
        assert a.summary["overspeed_descent"] == b.summary["overspeed_descent"]
