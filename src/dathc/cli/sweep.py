"""``dathc sweep``: many runs of one system from a sweep file, on local cores or a Dask cluster."""

from __future__ import annotations

import argparse
import signal
import sys
import time
from typing import Any

from dathc.cli.progress import interrupted_status

EXAMPLE = """examples:
  dathc sweep sweep.toml --out store                      all local cores
  dathc sweep sweep.toml --out store                      again: resumes, runs only what is missing
  dathc sweep sweep.toml --out store --scheduler local:4  a Dask LocalCluster of 4 workers
  dathc sweep sweep.toml --out store --scheduler tcp://head:8786   a running Dask cluster
then: python -c "import pandas; print(pandas.read_parquet('store/results'))\""""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "sweep",
        help="run a parameter study or Monte Carlo sweep into a resumable store",
        description="Run every run a sweep file plans (docs/sweep.md: a base system, grid/random/lhs/sobol, "
        "the factors) and write STORE/results/ (a Parquet dataset, one row per run, SI), STORE/sweep.toml "
        "(the resolved sweep). The same command again resumes: finished runs are kept, the rest are run. "
        "Ctrl-C (or SIGTERM) stops and keeps what finished. STORE must be new, empty or a store of the same sweep.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("sweep_file", metavar="SWEEP.toml", help="the sweep file")
    p.add_argument("--out", required=True, metavar="STORE", help="the store's directory")
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="WHERE",
        help="local:N (a Dask LocalCluster of N workers) or tcp://HOST:PORT (a running Dask scheduler); "
        "default: local processes",
    )
    p.add_argument("--jobs", type=int, default=None, help="local processes without --scheduler (default: all cores)")
    p.add_argument("--batch", type=int, default=None, help="runs per batch (default: about 8 batches per worker)")
    p.add_argument("--quiet", action="store_true", help="no progress bar (for scripts)")
    p.set_defaults(func=run)


def _progress(quiet: bool) -> Any:
    """A progress bar: runs done of those to run, rejected and failed, rate, elapsed and time left."""
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(
        TextColumn("[bold]runs"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[rejected]} rejected, {task.fields[failed]} failed"),
        TextColumn("{task.fields[rate]}"),
        TimeElapsedColumn(),
        TextColumn("left"),
        TimeRemainingColumn(),
        disable=quiet,
        transient=False,
        console=Console(stderr=True),
    )


class _Bar:
    """The bar and its counters, fed by the engine's callbacks."""

    def __init__(self, quiet: bool, out: str) -> None:
        self.quiet, self.out = quiet, out
        self.bar = _progress(quiet)
        self.task: Any = None
        self.start = time.monotonic()
        self.counts = {"rejected": 0, "failed": 0}
        self.state: Any = None
        self.running = False

    def started(self, state: Any) -> None:
        self.state = state
        if state.kept and state.todo and not self.quiet:
            print(
                f"resuming the sweep in {self.out}: {state.kept} of {state.planned} runs had finished, "
                f"{state.todo} to run"
            )
        if state.todo:
            self.bar.start()
            self.running = True
        self.task = self.bar.add_task("runs", total=state.todo, rejected=0, failed=0, rate="")
        self.start = time.monotonic()

    def rows(self, rows: list[dict[str, Any]]) -> None:
        for r in rows:
            if r["status"] in self.counts:
                self.counts[r["status"]] += 1
        done = self.state.ran if self.state is not None else 0
        rate = done / max(time.monotonic() - self.start, 1e-9)
        self.bar.update(self.task, advance=len(rows), rate=f"{rate:.1f} runs/s", **self.counts)

    def stop(self) -> None:
        if self.running:
            self.bar.stop()
            self.running = False


def run(args: argparse.Namespace) -> int:
    from dathc.sweep.study import run_sweep

    bar = _Bar(args.quiet, args.out)
    try:
        state = run_sweep(
            args.sweep_file,
            args.out,
            scheduler=args.scheduler,
            jobs=args.jobs,
            batch=args.batch,
            on_start=bar.started,
            on_rows=bar.rows,
        )
    except KeyboardInterrupt:
        bar.stop()
        st = bar.state
        if st is None:
            raise
        print(
            f"dathc: interrupted: kept {st.kept + st.ran} of {st.planned} runs in {args.out}; "
            "run the same command again to finish the sweep",
            file=sys.stderr,
        )
        return 130 if interrupted_status() == signal.SIGINT else 143
    finally:
        bar.stop()
    return _tell(args.out, state, time.monotonic() - bar.start)


def _tell(out: str, state: Any, elapsed: float) -> int:
    """Print what the store holds; the exit status (2 when batches were given up)."""
    from dathc.sweep.store import load

    frame = load(out)
    status = frame["status"].value_counts().to_dict() if len(frame) else {}
    ok = frame[frame["status"] == "ok"] if len(frame) else frame
    faults = int(ok["overspeed_descent"].sum()) if len(ok) else 0
    if state.todo == 0:
        print(f"nothing to run: all {state.planned} runs had finished in {out}")
    elif state.ran:
        print(f"ran {state.ran} runs in {elapsed:.1f} s ({state.ran / max(elapsed, 1e-9):.1f} runs/s)")
    print(
        f"{len(frame)} of {state.planned} runs in {out}: {status.get('ok', 0)} ok, {status.get('rejected', 0)} "
        f"rejected, {status.get('failed', 0)} failed; overspeed descent in {faults} of {len(ok)} ok runs"
    )
    print(f"results: pandas.read_parquet('{out}/results')")
    if state.outcome.lost:
        print(
            f"dathc: error: {len(state.outcome.lost)} runs did not finish ({state.outcome.problems[0]}); "
            "run the same command again to finish them",
            file=sys.stderr,
        )
        return 2
    return 0
