"""The envelope's proof for three stages: random standard designs on the three-stage rig.

The rig is :data:`dathc.model.tables.THREE_STAGE` (the paper's beam and pump with the barrel hinge
moved so that the cylinder needs three stages; strokes 3 x 0.65 m; extend until 80 s, retract at
-20 % until 200 s), carrying each beam of Table 4 with that moved hinge. Designs: every nesting
d1 > ... > d6 with bores d1, d3, d5 and tube and rod diameters d2, d4, d6 from GB/T 2348, tube walls
of at least :data:`WALL_MIN`, that the system file accepts and that can lift every beam (each stage's
bore at :data:`dathc.assess.proof.LIFT_SHARE` of 19 MPa carries the largest push) and fill its stroke
within the extension; half drawn among those meeting the N-stage condition C1 < C2 < C3, half among
those breaking it. Friction, masses and valve settings are drawn per run as for two stages
(:data:`dathc.assess.proof.RANGES`, per stage).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.assess.proof import LIFT_SHARE, RANGES
from dathc.model.tables import LOAD_NAMES, THREE_STAGE, load_geometry

WALL_MIN = 0.005
"""Least tube wall (d2 - d3)/2 and (d4 - d5)/2 [m]."""
D1_RANGE = (0.2, 0.32)


def beam_geometry(load: str) -> dict[str, float]:
    """Table 4's beam ``load`` with the three-stage rig's moved barrel hinge [m], weight [N]."""
    return {**load_geometry(load), "x_o1": THREE_STAGE.x_o1, "y_o1": THREE_STAGE.y_o1}


def _largest_pushes() -> NDArray[np.float64]:
    """The largest push [N] while each stage moves (stage 1 first), over the beams of Table 4."""
    from dathc.design.stages import stage_loads
    from dathc.model.components.beam import BeamParameters

    pushes = [stage_loads(BeamParameters(**beam_geometry(n)), THREE_STAGE.strokes).push for n in LOAD_NAMES]
    return np.max(np.array(pushes, dtype=float), axis=0)


def valid_designs() -> NDArray[np.float64]:
    """Every admissible three-stage design (module docstring): shape ``(n, 6)`` [m]."""
    from dathc.model.components.cylinder import CylinderParameters
    from dathc.model.components.pump import PumpParameters
    from dathc.model.standards import bores, rods

    B, R = bores(), rods()
    area_min = _largest_pushes() / (LIFT_SHARE * RANGES["supply.p_k3"][0])  # bore of each stage
    pump = PumpParameters()
    volume_max = 0.92 * THREE_STAGE.extend_time * pump.geometric_flow * pump.volumetric_efficiency
    q = math.pi / 4
    out = []
    for d1 in B[(B >= D1_RANGE[0] - 1e-9) & (B <= D1_RANGE[1] + 1e-9) & (q * B**2 >= area_min[0])]:
        for d2 in R[R < d1]:
            for d3 in B[(B <= d2 - 2 * WALL_MIN + 1e-12) & (q * B**2 >= area_min[1])]:
                for d4 in R[R < d3]:
                    for d5 in B[(B <= d4 - 2 * WALL_MIN + 1e-12) & (q * B**2 >= area_min[2])]:
                        if 0.65 * q * (d1**2 + d3**2 + d5**2) > volume_max:
                            continue
                        for d6 in R[R < d5]:
                            out.append((d1, d2, d3, d4, d5, d6))
    designs = np.array(out, dtype=float)
    ok = np.ones(len(designs), dtype=bool)
    for i, d in enumerate(designs):
        try:
            CylinderParameters(
                diameters=tuple(float(x) for x in d), strokes=THREE_STAGE.strokes, masses=THREE_STAGE.masses
            )
        except ValueError:
            ok[i] = False
    return designs[ok]


def meets(designs: NDArray[np.float64]) -> NDArray[np.bool_]:
    """The N-stage condition C1 < C2 < C3 of each design."""
    q = math.pi / 4
    c = [q * (designs[:, 2 * k] ** 2 - designs[:, 2 * k + 1] ** 2) for k in range(3)]
    return np.asarray((c[0] < c[1]) & (c[1] < c[2]), dtype=bool)


def draw_designs(n: int, seed: int) -> NDArray[np.float64]:
    """``n`` designs, half meeting the condition and half breaking it."""
    pool = valid_designs()
    good = meets(pool)
    rng = np.random.default_rng([seed, 3])
    half = n // 2
    a = pool[good][rng.choice(int(good.sum()), size=half)]
    b = pool[~good][rng.choice(int((~good).sum()), size=n - half)]
    return np.concatenate([a, b])[rng.permutation(n)]


def sweep_table(designs: NDArray[np.float64], seed: int) -> dict[str, list[float]]:
    """Each design under each beam of Table 4, with friction, masses and valve settings drawn per run."""
    rng = np.random.default_rng([seed, 4])
    loads = list(LOAD_NAMES)
    n = designs.shape[0] * len(loads)
    table: dict[str, list[float]] = {}
    for i in range(6):
        table[f"cylinder.diameters[{i}]"] = np.repeat(designs[:, i], len(loads)).tolist()
    geometry = [beam_geometry(name) for name in loads]
    for name in geometry[0]:
        table[f"beam.{name}"] = [geometry[r % len(loads)][name] for r in range(n)]
    per_stage = {"cylinder.coulomb_friction": (0.25, 2.0), "cylinder.masses": (2 / 3, 4 / 3)}
    from dathc.model.components.cylinder import CylinderParameters

    base = CylinderParameters(diameters=THREE_STAGE.diameters, strokes=THREE_STAGE.strokes, masses=THREE_STAGE.masses)
    arrays = base.stage_arrays()
    for key, (lo, hi) in per_stage.items():
        values = arrays[key.split(".")[1]]
        for k in range(3):
            table[f"{key}[{k}]"] = (float(values[k]) * rng.uniform(lo, hi, n)).tolist()
    for key in ("counterbalance.p_mk", "counterbalance.kappa", "supply.p_k3"):
        low, high, _ = RANGES[key]
        table[key] = rng.uniform(low, high, n).tolist()
    return table


def run(designs: int, seed: int, out: str | os.PathLike[str], *, jobs: int | None = None) -> Any:
    """Draw a three-stage sample, write the rig and the sweep file into ``out`` and run it into ``out/store``.

    Raises
    ------
    ValueError
        More designs than :data:`dathc.assess.proof.MAX_DESIGNS`.
    """
    from dathc.assess.proof import check_designs, finished_or_run, sweep_text, write_sample_files
    from dathc.io.config_example import example_system_text

    check_designs(designs)
    root = Path(out)
    write_sample_files(
        {
            root / "rig3.toml": example_system_text("rig3.toml", stages=3),
            root / "proof-sweep.toml": sweep_text(sweep_table(draw_designs(designs, seed), seed), base="rig3.toml"),
        }
    )
    return finished_or_run(root / "proof-sweep.toml", root / "store", 4 * designs, jobs)
