"""The stability of a run in words (simulation/stability_words.py), and in explain, from a summary's fields."""

from __future__ import annotations

import math

from dathc.report.explain import explain_summary
from dathc.simulation.stability_words import stability_lines


def _point(phase: str, deg: float, zeta: float, f: float = 5.0) -> dict[str, object]:
    return {"phase": phase, "t": 0.0, "phi": math.radians(deg), "frequency": f, "damping": zeta, "growth": 0.0}


def test_a_self_excited_raising_with_its_cause_and_a_stable_lowering() -> None:
    osc = {
        "phase": "raising", "t_start": 2.0, "t_end": 30.0, "phi_start": math.radians(3.0),
        "phi_end": math.radians(41.0), "amplitude": 0.033, "frequency": 4.7,
        "cause": "the rod-side counterbalance valve meters a resistive load",
    }  # fmt: skip
    summary = {
        "stability": [_point("raising", 10, -0.12), _point("raising", 60, 0.02), _point("lowering", 30, 0.061, 4.9)],
        "oscillations": [osc],
    }
    raising, lowering = stability_lines(summary)
    assert raising == (
        "raising self-excited at 4.7 Hz, +-33 mm/s, between 3 and 41 deg (2.0-30.0 s), damping ratio down to "
        "-0.120: the rod-side counterbalance valve meters a resistive load"
    )
    assert lowering == "lowering stable against oscillation: least damping ratio 0.061 (4.9 Hz at 30 deg)"


def test_a_growing_mode_without_sustained_oscillation_and_an_old_summary() -> None:
    (line,) = stability_lines({"stability": [_point("raising", 66, -0.053, 1.2)], "oscillations": []})
    assert (
        line
        == "raising: a mode grows (damping ratio -0.053, 1.2 Hz at 66 deg), but the run shows no sustained oscillation"
    )
    assert stability_lines({"erected": True}) == []
    assert "Stability" not in explain_summary({"erected": True, "events": []})
