"""Record ``tests/data/paper_runs_x.npz``: both stage positions of the paper's 48 runs (the reference).

Run from the repository root, on a clean commit of the model to be recorded::

    PYTHONPATH=src python tests/data/record_paper_runs.py

Every run's ``<case>_t`` holds ``(t0, t1, n)`` [s, s, -]; ``<case>_x1`` and ``<case>_x2`` the positions
at every 10 ms output sample in micrometres, rounded, delta-encoded as int32; ``<case>_verdicts`` the
summary's verdicts (erected, overspeed_descent, stage_reversal, flow_excess as 0/1, reversal_stage);
``<case>_speeds`` the onset [s] (NaN for none), the peak lowering speed [m/s] and the raising's
peak-to-peak speed [m/s] (tests/runtools.py); ``commit`` the commit recorded on. Re-recording is a
deliberate act (tests/integration/test_paper_reference.py).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from dathc import paper

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from runtools import VERDICTS, raising_amplitude  # noqa: E402

OUT = Path(__file__).resolve().parent / "paper_runs_x.npz"


def main() -> None:
    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    arrays: dict[str, np.ndarray] = {"commit": np.array(commit)}
    for res in paper.study():
        key = f"c{res.meta['case']}_{res.meta['load']}"
        t = res.data["t"]
        arrays[f"{key}_t"] = np.array([t[0], t[-1], len(t)], dtype=float)
        for name in ("x1", "x2"):
            um = np.round(res.data[name] * 1e6).astype(np.int64)
            arrays[f"{key}_{name}"] = np.diff(um, prepend=0).astype(np.int32)
        s = res.summary
        arrays[f"{key}_verdicts"] = np.array([float(s[k] or 0) for k in VERDICTS])
        onset = s["onset_time"]
        arrays[f"{key}_speeds"] = np.array(
            [np.nan if onset is None else onset, s["peak_retraction_speed"], raising_amplitude(res)]
        )
    np.savez_compressed(OUT, **arrays)
    print(f"{OUT}: {sum(k.endswith('_t') for k in arrays)} runs recorded on {commit}")


if __name__ == "__main__":
    main()
