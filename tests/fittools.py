"""The fit tests' rig and measurements: a short rig (3 s of raising) and measurements the model made of it
with known parameters plus noise (shared by tests/unit/fit and tests/cli)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from dathc.fit import load_base
from dathc.fit.problem import Channels, parse_parameters, simulate_channels
from dathc.io.config import example_system_text

T_END = 3.0
TRUE = {"cylinder.F_coul1": 3200.0}
"""The value the synthetic measurements were made with [N] (the file says 2000 N)."""
NOISE = {"x1": 0.2e-3, "p1": 0.05e6, "p2": 0.05e6}
"""Standard deviation of the added noise per channel [SI]."""


def short_rig(path: Path, t_end: float = T_END) -> Path:
    """The `dathc init` rig, raising for ``t_end`` seconds."""
    text = re.sub(r"(?m)^points = .*$", f"points = [[0, 1.0], [{t_end:g}, 1.0]]", example_system_text())
    path.write_text(text)
    return path


def synthetic(rig: Path, out: Path, values: dict[str, float], noise: dict[str, float], seed: int = 1) -> Path:
    """A measurement file of ``noise``'s channels made by the model with ``values`` plus Gaussian noise."""
    base = load_base(rig)
    params = parse_parameters(list(values), base)
    t = np.arange(0.05, T_END - 1e-9, 0.025)
    names = tuple(noise)
    sim = simulate_channels(
        base, tuple(p.target for p in params), tuple(values.values()), Channels(names, (t,) * len(names)), T_END
    )
    rng = np.random.default_rng(seed)
    scale = {"x1": 1e3, "p1": 1e-6, "p2": 1e-6}
    unit = {"x1": "mm", "p1": "MPa", "p2": "MPa"}
    cols = [(y + rng.normal(0.0, noise[n], y.size)) * scale[n] for n, y in zip(names, sim, strict=True)]
    lines = ["t [s]," + ",".join(f"{n} [{unit[n]}]" for n in names)]
    lines += [f"{ti:.4f}," + ",".join(f"{c[i]:.6f}" for c in cols) for i, ti in enumerate(t)]
    out.write_text("\n".join(lines) + "\n")
    return out
