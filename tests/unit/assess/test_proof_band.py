"""The envelope's margin band from the proof (dathc.assess.proof_band): the rule that derives it from a training
sample, the banded confusion, the held-out sampler's unseen rigs, and a CI-sized held-out sample on which the
declared band must hold (the full-size proof: docs/constraint.md section 11.7)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dathc.assess.proof import BEAM_SCALE, HINGE_SHIFT, RANGES, UNSEEN, draw_designs, sweep_table
from dathc.assess.proof import run as run_proof
from dathc.assess.proof_band import BAND_HEADROOM, BAND_STEP, banded, derive_band, pressure_margins
from dathc.model.envelope_band import MARGIN_BAND
from dathc.model.tables import load_geometry


def _frame(margins_kN: list[float], faults: list[bool], d3: float = 0.1) -> pd.DataFrame:
    return pd.DataFrame(
        {"status": "ok", "erected": True, "envelope_margin": np.array(margins_kN) * 1e3,
         "overspeed_descent": faults, "cylinder.d3": d3}
    )  # fmt: skip


def test_the_band_is_the_largest_false_safe_with_headroom_rounded_up() -> None:
    bore = math.pi / 4 * 0.1**2
    f = _frame([-5.0, 2.0, 7.0, 9.0, 50.0], [True, True, True, False, False])  # 7 kN: the largest false safe
    d = derive_band(f)
    assert d["false_safe"] == 2 and d["largest"] == pytest.approx(7e3 / bore)
    assert d["band"] == pytest.approx(math.ceil(BAND_HEADROOM * 7e3 / bore / BAND_STEP) * BAND_STEP)
    assert derive_band(_frame([3.0, -1.0], [False, True]))["band"] == BAND_STEP  # no false safe: the least band
    with pytest.raises(ValueError, match="two-stage sample"):
        derive_band(f.drop(columns="cylinder.d3"))


def test_banded_confusion_counts_three_calls() -> None:
    b = banded([-1.0, 0.5, 0.5, 2.0, 3.0, 0.0], [False, True, False, True, False, True], band=2.0)
    assert (b.safe_safe, b.safe_fault, b.marginal_safe, b.marginal_fault, b.unsafe_safe, b.unsafe_fault) == (
        1, 1, 1, 1, 1, 1,
    )  # fmt: skip
    assert b.total == 6 and banded([1.0], [False]).band == MARGIN_BAND


def test_the_held_out_rigs_are_ones_the_training_never_saw() -> None:
    d = draw_designs(20, seed=7)
    paper, unseen = sweep_table(d, 7), sweep_table(d, 7, "unseen")
    assert paper["cylinder.d3"] == unseen["cylinder.d3"]  # the same designs, other rigs
    for key, (low, high, _) in RANGES.items():
        v = np.asarray(unseen[key])
        if key in UNSEEN:  # valve settings outside the training's ranges, on both sides
            assert np.all((v < low) | (v > high)) and v.min() < low and v.max() > high, key
    tables = [load_geometry(name) for name in ("F1", "F2", "F3", "F4")]
    G = np.asarray(unseen["beam.G"]) / np.array([tables[r % 4]["G"] for r in range(80)])
    assert G.min() >= BEAM_SCALE["G"][0] and G.max() <= BEAM_SCALE["G"][1] and G.std() > 0.05
    shift = np.asarray(unseen["beam.x_o1"]) - np.array([tables[r % 4]["x_o1"] for r in range(80)])
    assert np.abs(shift).max() <= HINGE_SHIFT["x_o1"] and shift.std() > 0.02
    assert len(set(unseen["beam.J"])) == 80 and "beam.J" not in paper
    with pytest.raises(ValueError, match="rigs: 'other'"):
        sweep_table(d, 7, "other")


def test_the_declared_band_holds_on_a_ci_sized_held_out_sample(tmp_path: Path) -> None:
    """Ten designs under F1-F4 on unseen rigs (another seed): no run the band calls "cannot float" ran away."""
    frame = run_proof(10, 11, tmp_path / "holdout", jobs=2, rigs="unseen")
    ok = frame[(frame["status"] == "ok") & frame["erected"].astype(bool) & frame["envelope_margin"].notna()]
    pm = pressure_margins(ok)
    assert pm is not None and len(ok) >= 20
    fault = ok["overspeed_descent"].astype(bool).to_numpy()
    safe = pm >= MARGIN_BAND
    assert safe.sum() >= 5 and fault.sum() >= 1  # the sample holds both outcomes
    assert not np.any(safe & fault), ok[safe & fault][["cylinder.d1", "cylinder.d3", "envelope_margin"]]
