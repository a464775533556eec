"""Benchmark: the envelope criterion and ``dathc assess`` against the nominal simulation they accompany.

Measured in one process after a warm-up, on Table 3's designs under load F1: the median time of
``dathc.model.envelope.envelope`` (61 angles per group and phase) and of one nominal simulation of the
same rig (the baseline), and their ratio; then ``assess`` with the default 64-run Monte Carlo on the
local cores, as a multiple of one simulation.

Run: ``.venv/bin/python benchmarks/bench_assess.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time


def _median(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    from dathc import paper
    from dathc.assess.uncertainty import case_system, monte_carlo, read_uncertainty
    from dathc.io.config import system_file_from_dict
    from dathc.model.envelope import envelope
    from dathc.simulation.run import simulate

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    ratios = []
    for case in (3, 6, 8, 12):
        sp = paper.system(case, "F1")
        envelope(sp), simulate(sp)  # warm-up: compilation caches
        t_env = _median(lambda sp=sp: envelope(sp), args.repeat)
        t_sim = _median(lambda sp=sp: simulate(sp), args.repeat)
        ratios.append(t_env / t_sim)
        print(f"case {case:2d}/F1: envelope {1e3 * t_env:6.1f} ms, simulation {1e3 * t_sim:6.1f} ms, "
              f"ratio {t_env / t_sim:.2f}")  # fmt: skip
    print(f"median envelope / simulation: {statistics.median(ratios):.2f}")
    raw = case_system(6, "F3")
    table = read_uncertainty(None, system_file_from_dict(raw), None)
    t_sim = _median(lambda: simulate(paper.system(6, "F3")), args.repeat)
    t_mc = _median(lambda: monte_carlo(raw, table), max(1, args.repeat // 2))
    n = table["samples"]
    print(f"Monte Carlo of {n} runs (case 6/F3, local cores): {t_mc:.1f} s = {t_mc / t_sim:.0f} simulations")


if __name__ == "__main__":
    main()
