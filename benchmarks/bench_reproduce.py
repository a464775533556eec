"""Benchmark: ``dathc reproduce`` (the ``make demo`` job) against ``dathc.paper.study()`` in the same run.

Each is timed as a whole command in a new process (imports and the on-disk compilation cache
included, as a user meets it), medians of ``--repeats`` runs, after one warm-up that fills the
cache. Measured: the 48 simulations alone (``study()``), ``reproduce --no-report`` (simulations
plus the 48 time-series files and the summary; CSV and Parquet) and ``reproduce`` with the report. Goal: reproduce
within 1.5x of the study.

Run: ``.venv/bin/python benchmarks/bench_reproduce.py [--repeats 3] [--jobs N]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time


def _time(argv: list[str], cwd: str) -> float:
    t0 = time.perf_counter()
    subprocess.run(argv, cwd=cwd, check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = ap.parse_args()
    py = sys.executable
    study = [py, "-c", f"import dathc.paper; dathc.paper.study(jobs={args.jobs})"]
    with tempfile.TemporaryDirectory() as tmp:
        _time(study, tmp)  # warm-up: fills numba's cache
        variants = {
            "reproduce --no-report": ["--no-report"],
            "reproduce --format parquet --no-report": ["--format", "parquet", "--no-report"],
            "reproduce": [],
        }
        rows: dict[str, list[float]] = {"study()": [], **{k: [] for k in variants}}
        for i in range(args.repeats):
            rows["study()"].append(_time(study, tmp))
            for k, (label, extra) in enumerate(variants.items()):
                out = f"out{k}-{i}"
                argv = [py, "-m", "dathc", "reproduce", "--out", out, "--quiet", "--jobs", str(args.jobs), *extra]
                rows[label].append(_time(argv, tmp))
    base = statistics.median(rows["study()"])
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
        f"jobs {args.jobs}; medians of {args.repeats} runs, each a new process"
    )
    for label, times in rows.items():
        med = statistics.median(times)
        print(f"  {label:40s} {med:6.2f} s   {med / base:5.2f} x study()")
    ratio = statistics.median(rows["reproduce"]) / base
    print("goal reproduce < 1.5 x study():", "met" if ratio < 1.5 else "NOT met")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
