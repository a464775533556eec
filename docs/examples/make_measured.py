"""Write docs/examples/measured.csv: what a rig measured, made here by the model itself.

The `dathc init` rig raising for 3 s with its stage-1 Coulomb friction at 3200 N (the file says
2000 N), sampled every 25 ms with Gaussian noise of 0.2 mm on x1 and 0.05 MPa on p1 and p2 (seed 1).
The README's `dathc fit` example fits that friction back. Run from the project's root:

    .venv/bin/python docs/examples/make_measured.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1] / "tests"))

from dathc.io.config import example_system_text  # noqa: E402
from fittools import NOISE, TRUE, synthetic  # noqa: E402

if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as d:
        rig = Path(d) / "rig.toml"
        rig.write_text(example_system_text())
        synthetic(rig, HERE / "measured.csv", TRUE, NOISE, seed=1)
    print(f"wrote {HERE / 'measured.csv'}")
