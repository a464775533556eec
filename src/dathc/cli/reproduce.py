"""``dathc reproduce``: the paper's 48 runs (Table 3 x Table 4), saved, tabulated and reported."""

from __future__ import annotations

import argparse
import math
import os
import signal
import sys
from pathlib import Path
from typing import Any

from dathc.cli import exitcodes
from dathc.cli.progress import interrupted_status, make_progress

EXAMPLE = """examples:
  dathc reproduce --out study                      all 48 runs, report in study/report.html
  dathc reproduce --out short --cases 3,8 --loads F1 --t-end 70
  dathc reproduce --out study                      again: resumes, runs only what is missing
  dathc reproduce --out study --t-end 60 --force   replace the study by one with other settings
""" + exitcodes.for_command("done (the runs' verdicts are in the table and the report)", failed="runs failed")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "reproduce",
        help="run the paper's study: 12 designs x 4 loads, with a report",
        description="Simulate Table 3's twelve designs under Table 4's four loads with one parameter set; "
        "write DIR/<case>-<load>.csv (or .parquet), DIR/summary.json, the report DIR/report.html "
        "(self-contained) and DIR/report.md with DIR/figures/*.png, and print a table. "
        "A rerun into the same DIR resumes: finished runs are kept, the rest are run. Ctrl-C (or SIGTERM) "
        "stops and keeps the finished runs. DIR must be new, empty or a study of dathc; another study's "
        "settings are replaced only with --force, and only by a complete study.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--out", type=str, required=True, metavar="DIR", help="study directory")
    p.add_argument("--jobs", type=int, default=None, help="parallel processes (default: all cores)")
    p.add_argument("--cases", default=None, help="subset of cases, e.g. 1,3,8 (default: all twelve)")
    p.add_argument("--loads", default=None, help="subset of loads, e.g. F1,F3 (default: all four)")
    p.add_argument("--t-end", type=float, default=None, help="stop time [s] (default: the whole 100 s profile)")
    p.add_argument("--format", choices=("csv", "parquet"), default="csv", help="time-series files (default: csv)")
    p.add_argument("--force", action="store_true", help="replace a study made with other settings")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no table (for scripts)")
    p.add_argument("--no-report", action="store_true", help="skip report.html, report.md and the figures")
    p.set_defaults(func=run)


def _cases(text: str | None) -> list[int] | None:
    from dathc.model.tables import case as table_case

    if text is None:
        return None
    parts = [v.strip() for v in text.split(",")]
    if not any(parts):
        raise ValueError("--cases: the list is empty; give case numbers such as 1,3,8, or leave --cases out for all")
    try:
        out = [int(v) for v in parts if v]
    except ValueError:
        raise ValueError(f"--cases: expected comma-separated case numbers (1-12), got {text!r}") from None
    for c in out:
        table_case(c)
    return list(dict.fromkeys(out))


def _loads(text: str | None) -> list[str] | None:
    from dathc.model.tables import LOAD_NAMES

    if text is None:
        return None
    parts = [v.strip() for v in text.split(",") if v.strip()]
    if not parts:
        raise ValueError("--loads: the list is empty; give loads such as F1,F3, or leave --loads out for all")
    out = []
    for v in parts:
        name = next((n for n in LOAD_NAMES if n.lower() == v.lower()), None)
        if name is None:
            raise ValueError(f"--loads: {v!r} is not a load of Table 4 (choose from {', '.join(LOAD_NAMES)})")
        out.append(name)
    return list(dict.fromkeys(out))


def _t_end(value: float | None) -> float | None:
    from dathc.solvers.tolerances import DEFAULT_DT_OUT, MAX_SAMPLES

    if value is None:
        return None
    longest = MAX_SAMPLES * DEFAULT_DT_OUT
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"--t-end: {value:g} s must be a finite time greater than zero")
    if value > longest:
        raise ValueError(f"--t-end: {value:g} s is longer than the longest run, {longest:g} s")
    return value


def _execute(
    todo: list[tuple[int, str]],
    jobs: int,
    t_end: float | None,
    fmt: str,
    directory: Path,
    quiet: bool,
    frames_for: set[tuple[int, str]],
) -> tuple[dict[str, Any], dict[str, Any], dict[str, str], bool]:
    """Run ``todo`` with a progress bar (:func:`dathc.paper.reproduce.run_study`: the one batch engine,
    each run journalled as it finishes). Returns (summaries, frames, failures, interrupted)."""
    from dathc.paper.reproduce import run_study

    progress = make_progress("runs", quiet)
    with progress:
        task = progress.add_task("runs", total=len(todo), failed=0)
        out = run_study(
            todo,
            jobs,
            directory,
            t_end=t_end,
            fmt=fmt,
            frames_for=frames_for,
            on_done=lambda runs: progress.update(task, advance=1, failed=len(runs.failures)),
        )
    return out.summaries, out.frames, out.failures, out.interrupted


def run(args: argparse.Namespace) -> int:
    from dathc._version import __version__
    from dathc.io.outputs import prepare_dir
    from dathc.io.studydir import check_finished, run_key
    from dathc.model.tables import LOAD_NAMES, cases
    from dathc.report import FIGURE_RUNS
    from dathc.solvers.tolerances import DEFAULT_RTOL

    if args.jobs is not None:
        from dathc.batch.executor import check_workers

        check_workers(args.jobs, "--jobs")  # 1 to 4 per core: more only floods the machine
    t_end = _t_end(args.t_end)
    wanted = [(c, ld) for c in (_cases(args.cases) or sorted(cases())) for ld in (_loads(args.loads) or LOAD_NAMES)]
    settings = {"t_end": t_end, "format": args.format, "rtol": DEFAULT_RTOL, "dathc": __version__}
    out = prepare_dir(args.out, kind="study", force=args.force, settings=settings, in_place=True)
    try:
        kept, broken = check_finished(out.path) if out.mode == "resume" else ({}, {})
        todo = [k for k in wanted if run_key(*k) not in kept]
        _tell_broken(broken, {run_key(*k) for k in wanted})
        if kept and not args.quiet:
            print(f"resuming the study in {args.out}: {len(kept)} runs had finished, {len(todo)} to run")
        cores = max(1, args.jobs or os.cpu_count() or 1)
        frames_for = set() if args.no_report else set(todo) & FIGURE_RUNS
        summaries, frames, failures, interrupted = _execute(
            todo, min(cores, max(1, len(todo))), t_end, args.format, out.path, args.quiet or not todo, frames_for
        )
        study = _Study(wanted, {**kept, **summaries}, failures)
        stopped = _write_summary(out.path, study, interrupted)
        report = None
        if not stopped and not args.no_report and (todo or not (out.path / "report.html").exists()):
            report = _report(out.path, study, frames, t_end, args.quiet, cores)
            if report is None:  # interrupted while building it: no half-built report, and a note
                stopped = _write_summary(out.path, study, interrupted=True)
        if out.staged and (stopped or failures):
            out.abandon()  # a replacement that did not complete: the previous study stays as it was
        else:
            out.commit()
    except BaseException:
        out.abandon()
        raise
    return _tell(args, study, out.staged, stopped, report, not todo)


def _tell_broken(broken: dict[str, str], wanted: set[str]) -> None:
    """One line for the finished runs whose files are missing or changed since dathc wrote them: those
    of this command are run again (their files rewritten), the others are named and left."""
    from dathc.io.journal import redo_line, some

    redo = [why for k, why in sorted(broken.items()) if k in wanted]
    left = sorted(k for k in broken if k not in wanted)
    parts = []
    if redo:
        parts.append(redo_line("run", redo))
    if left:
        parts.append(f"{len(left)} such run(s) outside --cases/--loads, left as they are: {some(left, ', ')}")
    if parts:
        print("warning: " + "; ".join(parts))


class _Study:
    """The runs of a study in the paper's order: summaries of the finished ones, the failures."""

    def __init__(self, wanted: list[tuple[int, str]], runs: dict[str, Any], failures: dict[str, str]) -> None:
        from dathc.io.studydir import parse_key, run_key
        from dathc.model.tables import LOAD_NAMES

        self.wanted, self.runs, self.failures = wanted, runs, failures
        self.keys = sorted(runs, key=lambda k: (parse_key(k)[0], LOAD_NAMES.index(parse_key(k)[1])))
        self.rows = [{k: v for k, v in runs[key].items() if k != "events"} for key in self.keys]
        self.missing = [run_key(*k) for k in wanted if run_key(*k) not in runs and run_key(*k) not in failures]


def _write_summary(directory: Path, study: _Study, interrupted: bool) -> bool:
    """``summary.json``, ``failures.txt`` and, when stopped, ``INTERRUPTED``; returns whether stopped.

    Ctrl-C and SIGTERM wait until these files are written, so the finished runs are always listed.
    """
    from dathc.io.outputs import atomic_write
    from dathc.io.rundir import to_json

    def put(name: str, text: str | None) -> None:
        p = directory / name
        if text is not None:
            atomic_write(p, lambda tmp: tmp.write_text(text, encoding="utf-8"))
        elif p.is_file() and not p.is_symlink():
            p.unlink()  # dathc's own file of an earlier attempt of this study

    deferred = _deferred_signals()
    with deferred:
        put("summary.json", to_json(study.rows))
        put("failures.txt", "".join(f"run {k}: {m}\n" for k, m in sorted(study.failures.items())) or None)
        stopped = interrupted or bool(deferred.got)
        note = (
            f"interrupted: {len(study.runs)} of {len(study.wanted)} runs finished, no report; not run: "
            f"{', '.join(study.missing) or 'none'}. Run the same command again to finish the study.\n"
        )
        put("INTERRUPTED", note if stopped else None)
    if deferred.got and not stopped:  # the signal came after the note was decided: say so now
        put("INTERRUPTED", note)
        stopped = True
    return stopped


def _tell(
    args: argparse.Namespace, study: _Study, staged: bool, stopped: bool, report: dict[str, Any] | None, idle: bool
) -> int:
    """Print the table and the outcome; the exit status."""
    if not args.quiet and study.rows:
        _print_table(study.rows)
    if stopped:
        what = "kept" if not staged else "discarded (the previous study is unchanged):"
        print(
            f"dathc: interrupted: {what} {len(study.runs)} finished runs in {args.out}; run again to resume",
            file=sys.stderr,
        )
        return exitcodes.INTERRUPTED if interrupted_status() == signal.SIGINT else exitcodes.TERMINATED
    if idle and not args.quiet:
        print(f"nothing to run: all {len(study.wanted)} runs had finished in {args.out}")
    print(f"{len(study.runs)} runs in {args.out}")
    if report is not None:
        print(f"report: {Path(args.out) / 'report.html'} (and report.md, {len(report['figures'])} figures)")
    if study.failures:
        first = sorted(study.failures.items())[0]
        kept_note = "; the previous study is unchanged" if staged else ""
        print(
            f"dathc: error: {len(study.failures)} of {len(study.wanted)} runs failed (run {first[0]}: {first[1]}); "
            f"see {Path(args.out) / 'failures.txt'}{kept_note}",
            file=sys.stderr,
        )
        return exitcodes.FAILED
    return exitcodes.OK


def _report(
    directory: Path, study: _Study, frames: dict[str, Any], t_end: float | None, quiet: bool, cores: int
) -> dict[str, Any] | None:
    """Build the report; None when it was interrupted (it is then left out)."""
    from dathc.io.outputs import remove_report
    from dathc.io.rundir import read_frame
    from dathc.io.studydir import parse_key
    from dathc.report import FIGURE_RUNS, RunRecord, build_report

    try:
        with _status("building the report", quiet):
            recs = {}
            for k in study.keys:
                frame = frames.get(k)
                if frame is None and parse_key(k) in FIGURE_RUNS:
                    found = [directory / f"{k}{s}" for s in (".parquet", ".csv")]
                    frame = read_frame(next(p for p in found if p.is_file()))
                recs[parse_key(k)] = RunRecord(summary=study.runs[k], frame=frame)
            settings = {"t_end": "end of the command profile" if t_end is None else f"{t_end:g} s"}
            fails = {parse_key(k): v for k, v in study.failures.items()}
            return build_report(directory, recs, failures=fails, settings=settings, jobs=cores)
    except KeyboardInterrupt:
        remove_report(directory)
        return None


class _status:
    """A spinner with a message while a phase without steps runs (nothing with ``quiet``)."""

    def __init__(self, text: str, quiet: bool) -> None:
        self.text, self.quiet = text, quiet
        self.cm: Any = None

    def __enter__(self) -> None:
        if not self.quiet:
            from rich.console import Console

            self.cm = Console(stderr=True).status(self.text)
            self.cm.__enter__()

    def __exit__(self, *exc: Any) -> None:
        if self.cm is not None:
            self.cm.__exit__(*exc)


class _deferred_signals:
    """Hold SIGINT/SIGTERM while a study's files are written; ``got`` lists the signals that came."""

    def __enter__(self) -> _deferred_signals:
        self.got: list[int] = []
        self.previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
        for s in self.previous:
            signal.signal(s, lambda signum, frame: self.got.append(signum))
        return self

    def __exit__(self, *exc: Any) -> None:
        for s, h in self.previous.items():
            signal.signal(s, h)
        if self.got:
            from dathc.cli.progress import note_signal

            note_signal(self.got[0])


def _print_table(rows: list[dict[str, Any]]) -> None:
    from rich.console import Console
    from rich.table import Table

    from dathc.model.constraint import meets_constraint

    t = Table(title="Overspeed descent: the simulation's verdict next to the constraint lambda < -1")
    heads = ("case", "load", "lambda", "constraint", "erected", "max angle", "overspeed", "onset [s]", "peak [mm/s]")
    for col in heads:
        t.add_column(col, justify="right")
    for r in rows:
        erected = bool(r.get("erected"))
        t.add_row(
            str(r["case"]),
            r["load"],
            f"{r['lambda']:.2f}",
            "meets" if meets_constraint(r["lambda"]) else "violates",
            "yes" if erected else "[yellow]no[/]",
            f"{math.degrees(r['max_angle']):.1f}",
            ("[bold red]YES[/]" if r["overspeed_descent"] else "no") if erected else "-",
            "" if r.get("onset_time") is None or not erected else f"{r['onset_time']:.2f}",
            f"{r['peak_retraction_speed'] * 1e3:.0f}" if erected else "-",
        )
    Console(width=130).print(t)
