"""Benchmark: the full standard-diameter design screen, two stages and N (targets: N = 2 under 1 s,
N = 3 under 10 s, N = 4 under 60 s).

Run: ``.venv/bin/python benchmarks/bench_design.py [REQUIREMENTS.toml] [--stages 2,3,4,5] [--unpruned]``
(default: the shipped example for two stages and the three-stage rig's example,
``dathc.design.example_requirements_text(stages=N)``, for N >= 3). Times candidate enumeration
plus every check on every candidate and the ranking, best of several repeats (first call apart),
and for two stages the CSV table. ``--unpruned`` also times the N = 3 checks on every nesting of
standard diameters, the work the candidate tree's pruning saves.
"""

from __future__ import annotations

import io
import sys
import time
import tomllib

from dathc.design import example_requirements_text, load_requirements, requirements_from_dict, screen

TARGETS = {2: 1.0, 3: 10.0, 4: 60.0}
"""Target time of the screen [s] by number of stages."""


def _requirements(path: str | None, stages: int):  # type: ignore[no-untyped-def]
    if path:
        return load_requirements(path)
    return requirements_from_dict(tomllib.loads(example_requirements_text(stages=stages)))


def _time(req, repeats: int) -> tuple[float, float, object]:  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    s = screen(req)
    s.ranked()
    cold = time.perf_counter() - t0
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        s = screen(req)
        s.ranked()
        best = min(best, time.perf_counter() - t0)
    return best, cold, s


def _bench(req, repeats: int) -> None:  # type: ignore[no-untyped-def]
    n = req.n_stages
    best, cold, s = _time(req, repeats)
    space = s.space
    held = f"  (nestings: {space.nestings}, meeting the constraint: {space.meeting})" if space else ""
    print(f"N = {n}: candidates {len(s)}  feasible {int(s.feasible.sum())}" + held)
    print(f"  screen + rank: best {best * 1e3:.1f} ms of {repeats} (first call {cold * 1e3:.1f} ms)")
    if n == 2:
        t0 = time.perf_counter()
        s.to_frame().to_csv(io.StringIO(), index=False)
        print(f"  table of all candidates to CSV: {(time.perf_counter() - t0) * 1e3:.1f} ms")
    if n in TARGETS:
        print(f"  target < {TARGETS[n]:g} s:", "met" if best < TARGETS[n] else "NOT met")


def _unpruned(req) -> None:  # type: ignore[no-untyped-def]
    """Every check on every nesting of standard diameters (no constraint pruning), N = 3."""
    from dathc.design import nscreen, tree
    from dathc.design.stages import stage_loads

    t0 = time.perf_counter()
    grid = tree.stage_grid(req.walls.tube_min)
    cols = tree.chain_diameters(grid, tree.enumerate_chains(grid.nests, req.n_stages))
    loads = stage_loads(req.beam_parameters(), req.strokes)
    nscreen.evaluate(req, loads, cols, req.strokes, req.dead_length)
    dt = time.perf_counter() - t0
    print(f"N = {req.n_stages} without pruning: {cols[0].size} nestings, every check in {dt:.2f} s")


def main(argv: list[str]) -> int:
    args = [a for a in argv if not a.startswith("--")]
    stages = [2, 3, 4, 5]
    if "--stages" in argv:
        stages = [int(x) for x in argv[argv.index("--stages") + 1].split(",")]
        args = [a for a in args if a != argv[argv.index("--stages") + 1]]
    if args:
        req = _requirements(args[0], 2)
        _bench(req, 7)
        return 0
    for n in stages:
        _bench(_requirements(None, n), 7 if n <= 3 else 3)
    if "--unpruned" in argv:
        _unpruned(_requirements(None, 3))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
