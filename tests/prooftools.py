"""A small proof sample, shared by the proof's tests and the file-ownership tests."""

from __future__ import annotations

from typing import Any


def tiny_proof_frame() -> Any:
    """Four runs with known margins and verdicts (the proof report's worked example)."""
    import pandas as pd

    rows = [(-1.5, 2e5, False), (-0.5, 1e4, False), (0.2, -5e4, True), (0.5, 3e3, True)]
    return pd.DataFrame(
        {
            "sample": range(4), "status": "ok", "erected": True, "lambda": [r[0] for r in rows],
            "envelope_margin": [r[1] for r in rows], "overspeed_descent": [r[2] for r in rows],
            "meets_condition": [r[0] < -1 for r in rows], "stage_reversal": [r[2] for r in rows],
            "reversal_stage": [1.0 if r[2] else None for r in rows], "onset_time": [None, None, 101.0, 102.0],
            "reversal_distance": [0.0, 0.0, 0.02, 0.01], "beam.G": 58e3,
            **{f"cylinder.d{i}": 0.2 - 0.03 * i for i in range(1, 5)},
        }
    )  # fmt: skip
