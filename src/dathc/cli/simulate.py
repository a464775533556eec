"""``dathc simulate``: one run of the erecting system, its verdict, and a run directory."""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc simulate rig.toml --out run             then `dathc explain run` and `dathc plot run`
  dathc simulate --case 3 --load F1 --out run3 --format parquet
  dathc simulate run/system.toml --out run2     the resolved file re-runs the same simulation
  dathc simulate rig.toml --out run --force     replace the earlier run in run/
  dathc simulate rig.toml --json                the machine summary (SI) on stdout, no files
""" + exitcodes.for_command(
    "no overspeed descent",
    "OVERSPEED DESCENT, a run outside its validity (its warnings), or a beam not erected when the retract command came",
)


DEFAULT_MAX_TIME = 600.0
"""Wall-time budget of one ``dathc simulate`` run [s]; the paper's runs take well under a second."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from dathc.solvers.tolerances import RTOL_MAX, RTOL_MIN

    p = sub.add_parser(
        "simulate",
        help="simulate a system file, or one of the paper's cases under one load",
        description="Simulate the erecting system (Fig. 5) described in SYSTEM.toml (write an example with "
        "`dathc init`), or Table 3's design --case under Table 4's --load, and print the verdict. With --out, "
        "write DIR/timeseries.csv (or .parquet), DIR/summary.json and DIR/system.toml, the system as resolved "
        "(SI), which re-runs the same simulation. DIR must be new or empty; a previous run directory of dathc "
        "is replaced only with --force, and only when the new run succeeds.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("system", nargs="?", type=Path, default=None, metavar="SYSTEM.toml", help="system file")
    p.add_argument("--case", type=int, default=None, help="Table 3 case, 1-12 (instead of a system file)")
    p.add_argument("--load", default=None, help="Table 4 load: F1, F2, F3 or F4 (with --case)")
    p.add_argument("--out", type=str, metavar="DIR", help="run directory to write (default: none)")
    p.add_argument("--force", action="store_true", help="replace a previous dathc run directory at --out")
    p.add_argument("--format", choices=("csv", "parquet"), default="csv", help="time-series file format (default: csv)")
    p.add_argument(
        "--rtol",
        type=float,
        default=None,
        help=f"relative tolerance of the integrator, {RTOL_MIN:g} to {RTOL_MAX:g} (default: the file's, or 1e-8)",
    )
    p.add_argument("--t-end", type=float, default=None, help="stop time [s] (default: the end of the command)")
    p.add_argument(
        "--max-time",
        type=float,
        default=DEFAULT_MAX_TIME,
        metavar="SECONDS",
        help=f"stop a run that computes longer than this (default: {DEFAULT_MAX_TIME:g} s)",
    )
    p.add_argument("--json", action="store_true", help="print the run's summary as JSON (SI) instead of words")
    p.add_argument(
        "--suggest-fix",
        action="store_true",
        help="when the raising oscillates, try changes on the counterbalance valves (pilot ratio 8 and 10, "
        "setting at 1.3 x the rod-side tension pressure), one run each, and suggest those that remove the "
        "oscillation and keep the lowering verdict",
    )
    p.set_defaults(func=run)


def _load(args: argparse.Namespace) -> tuple[Any, Any, dict[str, Any]]:
    """The system, its solver settings and its origin (case and load, where it is one of the paper's)."""
    from dathc.io.config import SolverSettings, load_system_file
    from dathc.model.tables import canonical_load
    from dathc.paper import system as paper_system

    if args.system is not None:
        if args.case is not None or args.load is not None:
            raise ValueError("simulate: give either SYSTEM.toml or --case and --load, not both")
        loaded = load_system_file(args.system)
        return loaded.system, loaded.settings, dict(loaded.origin)
    if args.case is None or args.load is None:
        raise ValueError("simulate: give a SYSTEM.toml file, or both --case and --load")
    load = canonical_load(args.load)
    return paper_system(args.case, load), SolverSettings(), {"case": args.case, "load": load}


def run(args: argparse.Namespace) -> int:
    import math

    from dathc.io.config import SolverSettings, resolved_toml
    from dathc.io.outputs import prepare_dir
    from dathc.io.rundir import to_json, write_run_files
    from dathc.simulation import simulate

    # refuse a bad --out, and find out that it can be written, before reading or simulating anything
    out = None if args.out is None else prepare_dir(args.out, kind="run", force=args.force, inputs=[args.system])
    try:
        sp, settings, origin = _load(args)
        if args.t_end is not None and not (math.isfinite(args.t_end) and args.t_end > 0):
            raise ValueError(f"--t-end: {args.t_end:g} s must be a finite time greater than zero")
        settings = SolverSettings(
            rtol=settings.rtol if args.rtol is None else args.rtol,
            dt_out=settings.dt_out,
            t_end=settings.t_end if args.t_end is None else args.t_end,
        )
        meta: dict[str, object] = {**origin, **({"system": str(args.system)} if args.system is not None else {})}
        if not (math.isfinite(args.max_time) and args.max_time > 0):
            raise ValueError(f"--max-time: {args.max_time:g} s must be a finite time greater than zero")
        with _RunProgress(quiet=args.json) as progress:
            res = simulate(
                sp,
                rtol=settings.rtol,
                dt_out=settings.dt_out,
                t_end=settings.t_end,
                meta=meta,
                progress=progress,
                max_wall_time=args.max_time,
            )
        if args.suggest_fix:
            res = _with_fixes(sp, res, settings, args.max_time)
        if out is not None:
            source = str(args.system) if args.system else f"case {args.case}, load {origin.get('load')}"
            text = resolved_toml(sp, settings, source=source, origin=origin or None)
            write_run_files(
                res, out.path, fmt=args.format, extra={"system.toml": lambda p: p.write_text(text, encoding="utf-8")}
            )
            out.commit()
    finally:
        if out is not None:
            out.abandon()  # nothing when committed
    s = res.summary
    if args.json:
        print(to_json({k: v for k, v in s.items() if k != "intervals"}))
        return status(s)
    print(_words(s))
    if args.out is not None:
        print(
            f"wrote {args.out}/: timeseries.{args.format}, summary.json, system.toml; "
            f"`dathc explain {args.out}` tells the sequence of events"
        )
    return status(s)


def status(summary: Mapping[str, Any]) -> int:
    """The exit status of a finished run (:mod:`dathc.cli.exitcodes`): 1 for an overspeed descent, a run
    that failed its own plausibility checks (its warnings), or a beam that never erected although the
    run reached the retract command (stalled, relief-limited or too slow); else 0. A run stopped before
    the retract command (``--t-end``) that has not erected yet is no finding: it was cut short."""
    stalled = not summary.get("erected") and summary.get("retract_start") is not None
    finding = summary.get("overspeed_descent") or stalled or summary.get("plausible") is False
    return exitcodes.FINDING if finding else exitcodes.OK


def _with_fixes(sp: Any, res: Any, settings: Any, max_time: float) -> Any:
    """``res`` with its summary's ``fixes``: :func:`dathc.simulation.stability_fix.verify_fixes`, each
    candidate run with the rig's solver settings."""
    import dataclasses

    from dathc.simulation import simulate
    from dathc.simulation.stability_fix import verify_fixes

    def run(changed: Any) -> Any:
        return simulate(
            changed, rtol=settings.rtol, dt_out=settings.dt_out, t_end=settings.t_end, max_wall_time=max_time
        )

    fixes = tuple(f.to_dict() for f in verify_fixes(sp, res, run))
    return dataclasses.replace(res, summary=dataclasses.replace(res.summary, fixes=fixes))


class _RunProgress:
    """A progress bar for one run, shown only once the run has computed for a second."""

    def __init__(self, quiet: bool) -> None:
        import time

        self.quiet, self.start = quiet, time.monotonic()
        self.bar: Any = None
        self.task: Any = None

    def __enter__(self) -> _RunProgress:
        return self

    def __call__(self, t: float, t_end: float) -> None:
        import time

        if self.quiet or (self.bar is None and time.monotonic() - self.start < 1.0):
            return
        if self.bar is None:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(
                TextColumn("[bold]simulating"),
                BarColumn(),
                TextColumn("t = {task.completed:.1f} of {task.total:.1f} s"),
                TimeElapsedColumn(),
                console=Console(stderr=True),
            )
            self.bar.start()
            self.task = self.bar.add_task("run", total=t_end)
        self.bar.update(self.task, completed=t)

    def __exit__(self, *exc: Any) -> None:
        if self.bar is not None:
            self.bar.stop()


def _words(summary: Mapping[str, Any]) -> str:
    """The human verdict: the headline of ``explain``, the constraint and the speeds."""
    import math

    from dathc.model.constraint import meets_constraint
    from dathc.simulation.summary import RunSummary
    from dathc.simulation.verdict import headline

    s = RunSummary.from_dict(summary)
    who = f"Case {s.case} under load {s.load}" if s.case is not None else "This rig"
    lines = [f"{who}: {headline(s)}"]
    if s.lam is not None:
        verdict = "meets" if meets_constraint(s.lam) else "violates"
        lines.append(f"  lambda = {s.lam:.2f}: {verdict} the constraint lambda < -1")
    elif s.meets_condition is not None:
        terms = s.pair_terms or ()
        annuli = ", ".join(f"C{p['inner']} - C{p['outer']} = {p['margin'] * 1e4:+.1f} cm^2" for p in terms)
        failing = [f"{p['outer']}-{p['inner']}" for p in terms if not p.get("meets")]
        verdict = "meets" if s.meets_condition else f"violates (pair {', '.join(failing)})"
        lines.append(f"  {len(terms) + 1} stages, {annuli}: {verdict} the generalised condition")
    if s.reversal_stage:
        lines.append(
            f"  stage {s.reversal_stage} moved against the retract command "
            f"({max(s.reversal_distances, default=0.0) * 1e3:.0f} mm)"
        )
    if s.erected:
        lines.append(
            f"  retraction: peak {s.peak_retraction_speed * 1e3:.0f} mm/s, "
            f"steady {s.steady_retraction_speed * 1e3:.0f} mm/s"
        )
    else:
        lines.append(f"  the beam rose to {math.degrees(s.max_angle):.1f} deg")
    from dathc.simulation.stability_words import stability_lines

    lines += [f"  {line}" for line in stability_lines(summary)]
    lines += [f"  warning: {w}" for w in s.warnings]
    return "\n".join(lines)
