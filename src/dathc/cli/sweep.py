"""``dathc sweep``: many runs of one system from a sweep file, on local cores or a Dask cluster."""

from __future__ import annotations

import argparse
import contextlib
import signal
import sys
import time
from collections.abc import Iterator
from typing import Any

from dathc.cli import exitcodes
from dathc.cli.progress import interrupted_status, make_progress

EXAMPLE = """examples:
  dathc sweep sweep.toml --out store                      all local cores
  dathc sweep sweep.toml --out store                      again: resumes, runs only what is missing
  dathc sweep sweep.toml --out store --scheduler local:4  a Dask LocalCluster of 4 workers
  dathc sweep sweep.toml --out store --scheduler tcp://head:8786   a running Dask cluster
  dathc sweep summarize store                          fault probability, what matters most
  dathc sweep summarize store --by beam.G --bins 5 --report summary   by factor, and summary/report.html
then: python -c "import pandas; print(pandas.read_parquet('store/results'))\"
""" + exitcodes.for_command("done (faults are counted, not a finding)", failed="batches given up")
USAGE = """dathc sweep SWEEP.toml --out STORE [--scheduler WHERE] [--jobs N] [--batch N] [--quiet] [--allow-large]
       dathc sweep summarize STORE [--by KEY] [--bins N] [--report DIR [--force]]"""
SUMMARIZE = "summarize"
"""The first argument that makes ``dathc sweep`` summarize a store (a sweep file so named: ``./summarize``)."""
_SUMMARY_OPTIONS = ("by", "bins", "report", "force")
MAX_BINS = 100
"""The most bins ``--bins`` takes (each one a row of the table and of the report)."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "sweep",
        help="run a parameter study or Monte Carlo sweep into a resumable store",
        description="Run every run a sweep file plans (docs/sweep.md: a base system, "
        "grid/random/lhs/sobol/saltelli/list, the factors) and write STORE/results/ (a Parquet dataset, one row "
        "per run, SI), STORE/sweep.toml "
        "(the resolved sweep). The same command again resumes: finished runs are kept, the rest are run. "
        "Ctrl-C (or SIGTERM) stops and keeps what finished. STORE must be new, empty or a store of the same sweep. "
        "`dathc sweep summarize STORE` prints the fault probability (overspeed descent among erected ok runs, "
        "95 %% Wilson interval), by a factor with --by, the factors that matter most (Spearman rank correlation), "
        "for a saltelli sweep the Sobol' indices (SALib), and with --report DIR writes DIR/report.html.",
        usage=USAGE,
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("sweep_file", metavar="SWEEP.toml", help="the sweep file, or `summarize`")
    p.add_argument("store", nargs="?", default=None, metavar="STORE", help="with summarize: the store to summarize")
    p.add_argument("--out", default=None, metavar="STORE", help="the store's directory (required to run a sweep)")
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
    p.add_argument(
        "--allow-large",
        action="store_true",
        help="run a sweep past the size budget (more than 1,000,000 runs, or a store estimated past 10 GB); "
        "refused without it, with the estimate, before anything is planned",
    )
    p.add_argument("--by", default=None, metavar="KEY", help="summarize: the fault probability by this factor")
    p.add_argument("--bins", type=int, default=None, metavar="N", help="summarize: bins of a continuous factor (5)")
    p.add_argument("--report", default=None, metavar="DIR", help="summarize: write DIR/report.html")
    p.add_argument("--force", action="store_true", help="summarize: replace an existing DIR/report.html")
    p.set_defaults(func=dispatch)


def dispatch(args: argparse.Namespace) -> int:
    """``summarize STORE ...`` or ``SWEEP.toml --out STORE ...``: each with only its own options.

    Raises
    ------
    ValueError
        One line, for an option or argument of the other form, or one that is missing.
    """
    if args.sweep_file == SUMMARIZE:
        if args.store is None:
            raise ValueError("dathc sweep summarize: give the store, e.g. dathc sweep summarize store")
        wrong = [o for o in ("out", "scheduler", "jobs", "batch") if getattr(args, o) is not None]
        if wrong:
            raise ValueError(
                f"dathc sweep summarize: --{wrong[0]} runs a sweep; summarize takes --by, --bins, --report"
            )
        if args.allow_large:
            raise ValueError(
                "dathc sweep summarize: --allow-large runs a sweep; summarize takes --by, --bins, --report"
            )
        return summarize(args.store, by=args.by, bins=args.bins, report=args.report, force=args.force)
    if args.store is not None:
        raise ValueError(f"dathc sweep: unrecognized arguments: {args.store} (the store goes after --out)")
    wrong = [o for o in _SUMMARY_OPTIONS if getattr(args, o) not in (None, False)]
    if wrong:
        raise ValueError(f"dathc sweep: --{wrong[0]} is an option of `dathc sweep summarize STORE`")
    if args.out is None:
        raise ValueError("dathc sweep: the following arguments are required: --out")
    return run(args)


class _Bar:
    """The bar and its counters, fed by the engine's callbacks."""

    def __init__(self, quiet: bool, out: str) -> None:
        self.quiet, self.out = quiet, out
        counts = "{task.fields[rejected]} rejected, {task.fields[failed]} failed"
        self.bar = make_progress("runs", quiet, counts=counts, rate=True)
        self.task: Any = None
        self.start = time.monotonic()
        self.counts = {"rejected": 0, "failed": 0}
        self.state: Any = None
        self.running = False

    def started(self, state: Any) -> None:
        self.state = state
        for w in state.warnings:  # a factor that does not act, a part that repeats another's runs
            print(f"warning: {w}")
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
        with _dask_logs_quiet(args.scheduler is not None):
            state = run_sweep(
                args.sweep_file,
                args.out,
                scheduler=args.scheduler,
                jobs=args.jobs,
                batch=args.batch,
                on_start=bar.started,
                on_rows=bar.rows,
                allow_large=args.allow_large,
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
        return exitcodes.INTERRUPTED if interrupted_status() == signal.SIGINT else exitcodes.TERMINATED
    finally:
        bar.stop()
    return _tell(args.out, state, time.monotonic() - bar.start)


@contextlib.contextmanager
def _dask_logs_quiet(on: bool) -> Iterator[None]:
    """Dask's own log records (tracebacks of a lost scheduler's reconnects) kept off stderr while
    ``on``: the command says what failed in one line; the loggers' levels are put back after."""
    if not on:
        yield
        return
    import logging

    import distributed  # noqa: F401 - its import sets its loggers' levels: set them after it

    logging.getLogger("distributed.client")
    logs = [logging.getLogger(n) for n in list(logging.root.manager.loggerDict) if n.split(".")[0] == "distributed"]
    levels = [log.level for log in logs]
    for log in logs:
        log.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for log, level in zip(logs, levels, strict=True):
            log.setLevel(level)


def _tell(out: str, state: Any, elapsed: float) -> int:
    """Print what the store holds; the exit status (3 when batches were given up)."""
    from dathc.sweep.store import read_results

    frame = read_results(out)  # each run once; a repeating part was said when the sweep began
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
        return exitcodes.FAILED
    return exitcodes.OK


def _factor_key(key: str, keys: list[str]) -> str:
    """``--by``'s key, checked against the store's factors (the nearest name for a typo)."""
    import difflib

    if key in keys:
        return key
    lower = {k.lower(): k for k in keys}
    near = difflib.get_close_matches(key.lower(), list(lower), n=1, cutoff=0.4)
    hint = f'; did you mean "{lower[near[0]]}"?' if near else f" (factors: {', '.join(keys)})"
    raise ValueError(f"--by {key}: not a factor of this sweep{hint}")


def _report_path(report: str, store: str, force: bool) -> Any:
    """``DIR/report.html``, checked before any work: never inside the store, never in a folder holding files
    dathc did not write, never over a previous report without --force."""
    import os
    from pathlib import Path

    from dathc.io.outputs import check_file, check_report_dir

    d = Path(report)
    if d.exists() and not d.is_dir():
        raise ValueError(f"--report {report}: is a file; give a directory name")
    real, home = Path(os.path.realpath(d)), Path(os.path.realpath(store))
    if real == home or home in real.parents:
        raise ValueError(f"--report {report}: is inside the store {store}; give a directory outside it")
    check_report_dir(d, files=("report.html",), force=force, option="--report", inputs=[store])
    return check_file(d / "report.html", force=force, option="--report")


def _print_summary(
    frame: Any,
    store: str,
    by: str | None,
    bins: int,
    discrete: bool,
    planned: int | None = None,
    resolved: dict[str, Any] | None = None,
) -> list[Any]:
    """Print the overall probability, the groups of ``by``, the factors' correlations and, for a
    saltelli sweep (its ``resolved`` settings), the Sobol' indices; returns the correlations."""
    from dathc.sweep.summary import by_factor, display, estimate, influences, runs_text

    e = estimate(frame)
    counts = frame["status"].value_counts().to_dict()
    print(
        f"{store}: {runs_text(len(frame), planned, store)}: {counts.get('ok', 0)} ok, "
        f"{counts.get('rejected', 0)} rejected, {counts.get('failed', 0)} failed, {e.runs} ok and erected"
    )
    print(f"fault probability (overspeed descent): {_estimate_text(e)}")
    if by is not None:
        how = "each value" if discrete else f"{bins} equal-width bins"
        print(f"\nby {by} ({how}):")
        print(f"  {by:<28} {'runs':>6} {'faults':>6} {'p':>7}   95 % interval")
        for g in by_factor(frame, by, bins, discrete):
            span = display(by, g.low) if g.low == g.high else f"{display(by, g.low)} - {display(by, g.high)}"
            x = g.estimate
            print(f"  {span:<28} {x.runs:>6} {x.faults:>6} {_pct(x.p):>7}   {_pct(x.low)} to {_pct(x.high)}")
    infl = influences(frame)
    print("\nfactors that matter most (Spearman rank correlation, strongest first):")
    print(f"  {'factor':<28} {'with the fault':<24} {'with peak retraction speed'}")
    for i in infl:
        print(f"  {i.key:<28} {_rho(i.rho_fault, i.p_fault):<24} {_rho(i.rho_speed, i.p_speed)}")
    _print_sobol(frame, resolved or {})
    return infl


_OUTCOME = {"overspeed_descent": "with the fault", "peak_retraction_speed": "with peak retraction speed"}


def _print_sobol(frame: Any, resolved: dict[str, Any]) -> None:
    """The Sobol' indices of a saltelli sweep, each outcome's table or why it has none."""
    from dathc.sweep.sampling import saltelli_base
    from dathc.sweep.sensitivity import sensitivities

    found = sensitivities(frame, resolved)
    if found is None:
        return
    runs, d = int(resolved["samples"]), len(resolved["factors"])
    design = f"{saltelli_base(runs, d)} x {d + 2} = {runs} runs"
    print(f"\nSobol' indices (SALib; Saltelli design of {design}), strongest first:")
    print("  S1 first order (the factor alone), ST total (with its interactions), each ± its 95 % interval")
    for s in found:
        if s.reason:
            print(f"  {_OUTCOME[s.outcome]}: not computed: {s.reason}")
            continue
        print(f"  {_OUTCOME[s.outcome]}:")
        print(f"    {'factor':<28} {'S1':<17} {'ST'}")
        for i in s.indices:
            print(f"    {i.key:<28} {i.first:+.3f} ± {i.first_conf:.3f}   {i.total:+.3f} ± {i.total_conf:.3f}")


def _pct(v: float) -> str:
    return "-" if v != v else f"{100 * v:.1f} %"


def _rho(v: float, p: float) -> str:
    return "- (constant)" if v != v else f"{v:+.3f} (p = {p:.2g})"


def _estimate_text(e: Any) -> str:
    if e.runs == 0:
        return "no ok erected runs: no estimate"
    return f"{e.faults} of {e.runs} = {_pct(e.p)} (95 % Wilson interval {_pct(e.low)} to {_pct(e.high)})"


def summarize(store: str, *, by: str | None, bins: int | None, report: str | None, force: bool = False) -> int:
    """``dathc sweep summarize STORE``: print the fault probability and what matters; ``--report DIR``.

    Raises
    ------
    ValueError
        One line: a missing store or one that is not a sweep store, an unknown ``--by`` factor,
        ``--bins`` outside 1 to :data:`MAX_BINS`, a report place that may not be written.
    """
    from pathlib import Path

    from dathc.sweep.store import read_checked, settings
    from dathc.sweep.summary import factor_keys

    n_bins = 5 if bins is None else bins
    if n_bins < 1:
        raise ValueError(f"--bins: {n_bins} must be at least 1")
    if n_bins > MAX_BINS:
        raise ValueError(
            f"--bins: {n_bins} is more than {MAX_BINS}; give 1 to {MAX_BINS} (each bin is a row of the table)"
        )
    if not Path(store).exists():
        raise ValueError(f"{store}: no such store (write one with `dathc sweep SWEEP.toml --out {store}`)")
    frame, planned, notes = read_checked(store)  # the parts checked as a resume checks them
    for n in notes:
        print(f"warning: {n}")
    if len(frame) == 0:
        raise ValueError(f"{store}: the store holds no finished run yet (run its sweep again to fill it)")
    keys = factor_keys(frame)
    key = None if by is None else _factor_key(by, keys)
    resolved = settings(store)
    factors = resolved.get("factors", {})
    discrete = key is not None and "values" in (factors.get(key) or {})
    target = _report_path(report, store, force) if report is not None else None
    _print_summary(frame, store, key, n_bins, discrete, planned, resolved)
    if target is not None:
        from dathc.report.sweep_report import report_html, write_report

        write_report(
            target,
            report_html(frame, title=store, by=key, bins=n_bins, discrete=discrete, resolved=resolved),
            force=force,
        )
        print(f"\nreport: {target}")
    return 0
