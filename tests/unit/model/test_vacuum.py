"""No chamber of any of the paper's 48 runs goes below absolute vacuum (the vapour pressure of mineral
oil, taken as zero) by more than the solver's tolerance: the cavity law of dathc.model.components.fluid."""

from __future__ import annotations

import numpy as np

from dathc.model.components.fluid import ATMOSPHERE
from dathc.simulation.result import SimulationResult

PRESSURES = ("p_pump", "p_supply", "p_A", "p_B", "p1", "p2")


def test_no_chamber_below_vacuum_in_the_48_runs(paper_study: list[SimulationResult]) -> None:
    """``paper_study``: paper.study(), simulated once per session (tests/conftest.py)."""
    lowest = {}
    for res in paper_study:
        key = f"{res.meta['case']}-{res.meta['load']}"
        lowest[key] = min(float(np.min(res.data[n])) for n in PRESSURES)
        assert not any("below vacuum" in w for w in res.summary["warnings"]), key
    assert len(lowest) == 48
    # at most the pressure states' absolute tolerance (rtol 1e-8 x 1e5 Pa = 1e-3 Pa) below absolute zero
    assert min(lowest.values()) > -ATMOSPHERE - 1e-3
    # runaways do reach the cavity: the check is not vacuous
    assert sum(v < -0.1e6 for v in lowest.values()) >= 10
