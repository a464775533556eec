"""Convergence over the whole study: rtol ten times tighter changes no verdict, onset, peak lowering speed
or raising amplitude (tests/runtools.py: a limit cycle in the raising does not converge point by point).

By default four runs, one of each kind the study holds: a runaway (3/F1), a stall that never erects (3/F2),
the design the envelope calls safe for this rig only (6/F3) and one safe by design (12/F4); the other 44 of the
96 simulations run with ``-m slow`` (``make test-slow``, ``.ci/run``), so the two together cover all 48 runs.
"""

from __future__ import annotations

import pytest

from dathc.model.tables import LOAD_NAMES
from dathc.paper import run
from dathc.solvers.driver import DEFAULT_RTOL
from runtools import converged

FAST = {(3, "F1"), (3, "F2"), (6, "F3"), (12, "F4")}
RUNS = [
    pytest.param(case, load, id=f"{case}-{load}", marks=() if (case, load) in FAST else pytest.mark.slow)
    for case in range(1, 13)
    for load in LOAD_NAMES
]


@pytest.mark.parametrize(("case_number", "load"), RUNS)
def test_every_run_converges(case_number: int, load: str) -> None:
    a = run(case_number, load)
    b = run(case_number, load, rtol=DEFAULT_RTOL / 10)
    assert not converged(a, b), (case_number, load, converged(a, b))


def test_the_fast_runs_are_of_every_kind() -> None:
    """The default four stay one of each kind (the slow ones cover the rest)."""
    assert len(RUNS) == 48 and FAST <= {(p.values[0], p.values[1]) for p in RUNS}
