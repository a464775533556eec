"""The paper's 48 runs do not move: their verdicts, onsets, peak lowering speeds and raising amplitudes
as recorded, and x1(t), x2(t) within 0.01 mm of the reference data until the raising's limit cycle grows.

With the counterbalance valve as built the raising holds a limit cycle, and from there on a run's
trajectory follows the last bits of the arithmetic: two builds whose results differ in the 16th digit
(a refactor, another CPU's fused multiply-add) put a runaway's positions up to 25 mm apart after its
onset, while its verdict, onset and peak speed stay within the convergence tests' tolerances
(tests/runtools.py). So the positions are compared point by point over the first :data:`EXACT_UNTIL`
seconds, and the rest by what converges.

``tests/data/paper_runs_x.npz`` holds both stage positions of every run at every 10 ms output
sample, in micrometres (int32, delta-encoded). It was recorded with the two-stage core before the
N-stage rebuild, which kept every run within 0.0005 mm of it (commit 01d8547), and re-recorded once
the cavity law stopped chambers falling below vacuum (issue 10; that moved the runaways' ends by up
to 0.04 mm), and re-recorded with the counterbalance valve as built (issue 20: pilot chamber and
poppet; the raising holds a limit cycle, docs/valve-rerecord.md lists every verdict, onset and peak
lowering speed before and after); the commit it was recorded on is the file's ``commit`` entry.
Regenerating it (``tests/data/record_paper_runs.py``) is a deliberate act: it is the record of what
the paper's reproduction shows.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "paper_runs_x.npz"
TOLERANCE = 1e-5  # [m], the 0.01 mm
EXACT_UNTIL = 5.0
"""Positions are compared point by point up to here [s]: before the raising's cycle has grown."""


@pytest.fixture(scope="module")
def runs(paper_study: list[object]) -> dict[str, object]:  # paper.study(), simulated once per session (conftest)
    return {f"c{r.meta['case']}_{r.meta['load']}": r for r in paper_study}  # type: ignore[attr-defined]


def test_reference_covers_the_48_runs(runs: dict[str, object]) -> None:
    ref = np.load(REFERENCE)
    keys = {k.rsplit("_", 1)[0] for k in ref.files if k != "commit"}
    assert keys == set(runs) and len(keys) == 48


def test_stage_positions_match_the_reference(runs: dict[str, object]) -> None:
    ref = np.load(REFERENCE)
    worst = 0.0
    for key, res in runs.items():
        t0, t1, n = ref[f"{key}_t"]
        t = res.data["t"]  # type: ignore[attr-defined]
        assert len(t) == int(n) and t[0] == t0 and t[-1] == t1, key
        for name in ("x1", "x2"):
            expected = np.cumsum(ref[f"{key}_{name}"].astype(np.int64)) * 1e-6
            got = res.data[name]  # type: ignore[attr-defined]
            early = t <= EXACT_UNTIL
            dev = float(np.max(np.abs(got[early] - expected[early])))
            assert dev < TOLERANCE, f"{key} {name}: {dev * 1e3:.4f} mm off the reference"
            worst = max(worst, dev)
    assert worst < TOLERANCE


def test_verdicts_onsets_and_speeds_match_the_reference(runs: dict[str, object]) -> None:
    from runtools import AMPLITUDE_TOLERANCE, ONSET_TOLERANCE, PEAK_TOLERANCE, VERDICTS, raising_amplitude

    ref = np.load(REFERENCE)
    for key, res in runs.items():
        s = res.summary  # type: ignore[attr-defined]
        assert [float(s[k] or 0) for k in VERDICTS] == list(ref[f"{key}_verdicts"]), key
        onset, peak, amplitude = ref[f"{key}_speeds"]
        assert (s["onset_time"] is None) == bool(np.isnan(onset)), key
        if s["onset_time"] is not None:
            assert abs(s["onset_time"] - onset) <= ONSET_TOLERANCE, key
        assert abs(s["peak_retraction_speed"] - peak) <= PEAK_TOLERANCE * peak, key
        got = raising_amplitude(res)
        assert abs(got - amplitude) <= AMPLITUDE_TOLERANCE * max(got, amplitude, 1e-3), key
