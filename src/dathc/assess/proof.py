"""The envelope's proof at scale: random standard designs on the paper's rig, simulated by the sweep engine.

A sample is drawn with its own seed: two-stage designs from the standard series (every nesting of
:func:`dathc.design.screen.candidates` that the system file's rules accept, barrel bores from
:data:`D1_RANGE`), weighted so that lambda spreads evenly over :data:`LAMBDA_RANGE` (each bin of
:data:`LAMBDA_BIN` gets the same share; a bin with few designs repeats them with other draws of
the rest), each design under the four loads of Table 4, with friction, stage masses and valve
settings drawn from :data:`RANGES`. The sample is written as a ``method = "list"`` sweep file and
run into a store by :func:`dathc.sweep.run`; every row carries the simulation's verdict and the
envelope's margin (computed from the system alone). :func:`confusion` compares the criteria with
the simulation over the erected runs.

Regenerate (docs/constraint.md section 11)::

    python -m dathc.assess.proof --designs 10000 --seed 1 --out proof-main
    python -m dathc.assess.proof --designs 2500 --seed 2 --out proof-holdout
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.model.tables import LOAD_NAMES, load_geometry

LAMBDA_RANGE = (-3.0, 1.5)
LAMBDA_BIN = 0.25
D1_RANGE = (0.16, 0.28)
"""Barrel bores drawn [m]: below 160 mm the paper's heavier beams cannot be lifted at 19 MPa, above
280 mm the paper's pump cannot extend the cylinder within :data:`EXTEND_TIME`."""
EXTEND_TIME, T_END, RETRACT = 100.0, 220.0, -0.2
"""The rig's command: extend at +100 % for 100 s [s], then retract at -20 % until 220 s. The paper's
50 s extend only the paper's d1 = 200-220 mm designs; twice that lets 160-280 mm bores erect, and
the retraction keeps the paper's -20 %."""

LIFT_SHARE = 0.85
"""Share of the relief setting a stage may need to lift its load (the rest meters the flow)."""
ERECT_TIME = 0.92 * EXTEND_TIME
"""Longest filling time of the stroke at the pump's flow [s], within the command's extension."""

RANGES: dict[str, tuple[float, float, str]] = {
    "cylinder.coulomb_friction[0]": (500.0, 4000.0, "a quarter to twice the default 2 kN of stage 1's seals"),
    "cylinder.coulomb_friction[1]": (400.0, 3000.0, "a quarter to twice the default 1.5 kN of stage 2's seals"),
    "cylinder.masses[0]": (80.0, 160.0, "the paper's 120 kg of stage 1, one third either way"),
    "cylinder.masses[1]": (40.0, 80.0, "the paper's 60 kg of stage 2, one third either way"),
    "counterbalance.p_mk": (19e6, 23e6, "Table 1's 21 MPa setting, 2 MPa either way"),
    "counterbalance.kappa": (2.5, 4.5, "pilot ratios of counterbalance valves for unstable loads, 2.5:1-4.5:1"),
    "supply.p_k3": (19e6, 23e6, "Table 1's 21 MPa relief setting, 2 MPa either way"),
}
"""Each factor drawn uniformly per run: key, low, high [SI] and why."""


def can_erect(d1: Any, d2: Any, d3: Any, d4: Any) -> NDArray[np.bool_]:
    """Designs that can erect every load of Table 4 on the paper's rig within its command: each stage
    lifts its largest push at :data:`LIFT_SHARE` of the lowest relief setting drawn, and the pump's
    flow fills the stroke within :data:`ERECT_TIME` (the command extends for 50 s)."""
    from dathc.design.checks import erecting_time, load_case
    from dathc.model.components.beam import BeamParameters
    from dathc.model.components.cylinder import CylinderParameters
    from dathc.model.components.pump import PumpParameters

    q = math.pi / 4
    d1, d3 = np.asarray(d1, dtype=float), np.asarray(d3, dtype=float)
    p = LIFT_SHARE * RANGES["supply.p_k3"][0]
    ok = np.ones(d1.shape, dtype=bool)
    x1max = CylinderParameters.two_stage(0.22, 0.2, 0.16, 0.1).stage_arrays()["strokes"][0]
    for name in LOAD_NAMES:
        lc = load_case(BeamParameters(**load_geometry(name)), float(x1max))
        ok &= (lc.push1 <= p * q * d1**2) & (lc.push2 <= p * q * d3**2)
        pump = PumpParameters()
        ok &= erecting_time(lc.s1, lc.s2, d1, d3, pump.geometric_flow * pump.volumetric_efficiency) <= ERECT_TIME
    return ok


def valid_designs() -> NDArray[np.float64]:
    """Every two-stage standard design the system file accepts, with d1 in :data:`D1_RANGE`, lambda in
    :data:`LAMBDA_RANGE` and able to erect (:func:`can_erect`): shape ``(n, 4)`` [m]."""
    from dathc.design.screen import candidates
    from dathc.model.components.cylinder import CylinderParameters

    d1, d2, d3, d4 = candidates()
    lam = lambdas(d1, d2, d3, d4)
    keep = (d1 >= D1_RANGE[0] - 1e-9) & (d1 <= D1_RANGE[1] + 1e-9) & (lam > LAMBDA_RANGE[0]) & (lam < LAMBDA_RANGE[1])
    keep &= can_erect(d1, d2, d3, d4)
    rows = []
    for row in np.column_stack([d1, d2, d3, d4])[keep]:
        try:
            CylinderParameters.two_stage(*(float(v) for v in row))
        except ValueError:
            continue
        rows.append(row)
    return np.array(rows)


def draw_designs(n: int, seed: int) -> NDArray[np.float64]:
    """``n`` designs [m], shape ``(n, 4)``, lambda spread evenly over its bins (module docstring)."""
    pool = valid_designs()
    lam = lambdas(*pool.T)
    bins = np.floor((lam - LAMBDA_RANGE[0]) / LAMBDA_BIN).astype(int)
    counts = np.bincount(bins)
    weight = 1.0 / counts[bins]
    rng = np.random.default_rng(seed)
    return pool[rng.choice(pool.shape[0], size=n, p=weight / weight.sum())]


def sweep_table(designs: NDArray[np.float64], seed: int) -> dict[str, list[float]]:
    """The factors' values [SI], one per run: each design under each load of Table 4, with the
    factors of :data:`RANGES` drawn per run."""
    rng = np.random.default_rng([seed, 1])
    loads = list(LOAD_NAMES)
    n = designs.shape[0] * len(loads)
    table: dict[str, list[float]] = {}
    for i, key in enumerate(("cylinder.d1", "cylinder.d2", "cylinder.d3", "cylinder.d4")):
        table[key] = np.repeat(designs[:, i], len(loads)).tolist()
    geometry = [load_geometry(name) for name in loads]
    for name in geometry[0]:
        table[f"beam.{name}"] = [geometry[r % len(loads)][name] for r in range(n)]
    for key, (low, high, _) in RANGES.items():
        table[key] = rng.uniform(low, high, n).tolist()
    return table


def sweep_text(table: dict[str, list[float]], base: str | None = None) -> str:
    """A ``method = "list"`` sweep file with these values: of the paper's rig with the doubled command, or
    of the system file ``base`` (relative to the sweep file) with its own command."""
    from dathc.sweep.keys import parse_key
    from dathc.units import format_value

    lines = ["# The envelope's proof sample (dathc.assess.proof): one run per row of the lists."]
    if base is not None:
        lines.append(f'base = "{base}"')
    lines += ['method = "list"', ""]
    if base is None:
        lines += [
            "[scenario]",
            f't_end = "{T_END:g} s"',
            f"command = [[0, 1.0], [{EXTEND_TIME:g}, 1.0], [{EXTEND_TIME:g}, {RETRACT:g}], [{T_END:g}, {RETRACT:g}]]",
            "",
        ]
    lines.append("[factors]")
    for key, values in table.items():
        spec = parse_key(key).spec
        shown = ", ".join(f'"{format_value(v, spec)}"' for v in values)
        lines.append(f'"{key}" = {{ values = [{shown}] }}')
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class Confusion:
    """A criterion's verdicts against the simulation's, over the erected runs.

    Attributes
    ----------
    safe_safe, safe_fault : int
        Runs the criterion calls safe that the simulation finds safe / with an overspeed descent
        (the latter is a false "safe").
    unsafe_safe, unsafe_fault : int
        Runs it calls unsafe that the simulation finds safe (a false "unsafe") / faulty.
    """

    safe_safe: int
    safe_fault: int
    unsafe_safe: int
    unsafe_fault: int

    @property
    def total(self) -> int:
        """Runs compared."""
        return self.safe_safe + self.safe_fault + self.unsafe_safe + self.unsafe_fault


def confusion(called_safe: Sequence[bool], fault: Sequence[bool]) -> Confusion:
    """The confusion matrix of a criterion's verdicts (``called_safe``) against the simulation's faults."""
    s, f = np.asarray(called_safe, dtype=bool), np.asarray(fault, dtype=bool)
    return Confusion(int(np.sum(s & ~f)), int(np.sum(s & f)), int(np.sum(~s & ~f)), int(np.sum(~s & f)))


def compare(frame: Any) -> dict[str, Any]:
    """Both criteria against the simulation over the erected runs of a store's results.

    Returns
    -------
    dict
        ``runs``, ``erected``, ``faults`` (counts), ``lambda`` and ``envelope`` (:class:`Confusion`),
        and ``false_safe`` (the envelope's false "safe" rows).
    """
    ok = frame[frame["status"] == "ok"]
    erected = ok[ok["erected"].astype(bool) & ok["envelope_margin"].notna()]
    fault = erected["overspeed_descent"].astype(bool).to_numpy()
    lam_safe = erected["meets_condition"].astype(bool).to_numpy()  # lambda < -1; C1 < ... < CN for N stages
    env_safe = (erected["envelope_margin"] > 0.0).to_numpy()
    return {
        "runs": int(len(frame)),
        "ok": int(len(ok)),
        "erected": int(len(erected)),
        "faults": int(fault.sum()),
        "lambda": confusion(lam_safe, fault),
        "envelope": confusion(env_safe, fault),
        "false_safe": erected[env_safe & fault],
    }


def run(designs: int, seed: int, out: str | os.PathLike[str], *, jobs: int | None = None) -> Any:
    """Draw a sample, write its sweep file into ``out`` (a new or resumed directory) and run it into
    ``out/store``; return the store's results."""
    from dathc.safefile import write_new

    root = Path(out)
    root.mkdir(parents=True, exist_ok=True)
    sweep_file = root / "proof-sweep.toml"
    text = sweep_text(sweep_table(draw_designs(designs, seed), seed))
    if sweep_file.exists():
        if sweep_file.read_text(encoding="utf-8") != text:
            raise FileExistsError(f"{sweep_file}: holds another sample; give a new --out")
    else:
        write_new(sweep_file, text)
    return finished_or_run(sweep_file, root / "store", 4 * designs, jobs)


def finished_or_run(sweep_file: Path, store: Path, rows: int, jobs: int | None) -> Any:
    """The store's results when it holds all ``rows`` runs of this sweep file already, else run (resume) it."""
    from dathc.sweep import load
    from dathc.sweep import run as run_sweep

    if (store / "results").is_dir():
        frame = load(store)
        if len(frame) == rows and frame["sample"].nunique() == rows:
            return frame
    return run_sweep(sweep_file, store, jobs=jobs)


def lambdas(d1: Any, d2: Any, d3: Any, d4: Any) -> NDArray[np.float64]:
    """The structural parameter of arrays of designs [-] (Eq. 9, :func:`dathc.model.nstage.pair_lambda`)."""
    from dathc.model.nstage import pair_lambda

    q = math.pi / 4
    d1, d2, d3, d4 = (np.asarray(d, dtype=float) for d in (d1, d2, d3, d4))
    return np.asarray(pair_lambda(q * d1**2, q * d3**2, q * (d1**2 - d2**2), q * (d3**2 - d4**2)), dtype=float)


def _fmt(c: Confusion) -> str:
    return (
        f"safe: {c.safe_safe} right, {c.safe_fault} false safe; unsafe: {c.unsafe_fault} right, "
        f"{c.unsafe_safe} false unsafe (of {c.total})"
    )


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m dathc.assess.proof --designs N --seed S --out DIR``: run and print the comparison."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m dathc.assess.proof", description=__doc__.splitlines()[0])
    ap.add_argument("--designs", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True)
    ap.add_argument("--jobs", type=int, default=None)
    args = ap.parse_args(argv)
    frame = run(args.designs, args.seed, args.out, jobs=args.jobs)
    result = compare(frame)
    print(f"{result['runs']} runs, {result['ok']} ok, {result['erected']} erected, {result['faults']} with a fault")
    print("lambda < -1:", _fmt(result["lambda"]))
    print("envelope:   ", _fmt(result["envelope"]))
    if math.isfinite(len(result["false_safe"])) and len(result["false_safe"]):
        print(result["false_safe"].to_string())
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
