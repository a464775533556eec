"""The engine of ``dathc reproduce``: the paper's runs into a resumable study directory.

Each run is simulated on the one batch engine (:func:`dathc.batch.run_pool`), its time series
written into the study as it finishes and recorded in the one journal (:func:`dathc.io.journal.append`,
with the file's size and SHA-256, the same journal a sweep store keeps), so a study stopped at any
moment resumes with nothing lost and nothing run twice (:func:`dathc.io.studydir.check_finished`, by
the journal's rules: :func:`dathc.io.journal.check`). The command line (``dathc.cli.reproduce``)
only reads the options, shows the progress and writes the summary and the report.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


def run_into(
    case: int, load: str, t_end: float | None, fmt: str, directory: str, frame: bool
) -> tuple[dict[str, Any], Any]:
    """One run on a worker: simulate Table 3's ``case`` under ``load`` (:func:`dathc.paper.run`), write
    its time series into the study ``directory`` as ``<case>-<load>.<fmt>``, return its summary (and
    its frame when ``frame``, for the report)."""
    from dathc.io.outputs import atomic_write
    from dathc.io.rundir import run_summary, write_timeseries
    from dathc.io.studydir import run_key
    from dathc.paper import run as run_case

    res = run_case(case, load, t_end=t_end)
    name = f"{run_key(case, load)}.{fmt}"
    atomic_write(Path(directory) / name, lambda p: write_timeseries(res, p, fmt))
    return run_summary(res), res.to_frame() if frame else None


@dataclass
class StudyRuns:
    """What became of the runs of one attempt.

    Attributes
    ----------
    summaries : dict
        Run key (``"3-F1"``) -> summary of each run that finished.
    frames : dict
        Run key -> time series (DataFrame) of the finished runs asked for.
    failures : dict
        Run key -> the one line of each run that failed.
    interrupted : bool
        Whether Ctrl-C or SIGTERM stopped the attempt (the finished runs are journalled).
    """

    summaries: dict[str, Any] = field(default_factory=dict)
    frames: dict[str, Any] = field(default_factory=dict)
    failures: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False


def run_study(
    todo: list[tuple[int, str]],
    jobs: int,
    directory: Path,
    *,
    t_end: float | None = None,
    fmt: str = "csv",
    frames_for: set[tuple[int, str]] | None = None,
    on_done: Callable[[StudyRuns], None] | None = None,
) -> StudyRuns:
    """Run ``todo`` (``(case, load)`` pairs) over ``jobs`` processes into the study ``directory``,
    journalling each run as it finishes.

    Parameters
    ----------
    todo : list of (int, str)
        The runs.
    jobs : int
        Worker processes (one: in this process).
    directory : Path
        The study directory (prepared by :func:`dathc.io.outputs.prepare_dir`).
    t_end : float, optional
        Stop time [s] (default: the whole command profile).
    fmt : str
        ``"csv"`` or ``"parquet"``: the time-series files.
    frames_for : set of (int, str), optional
        The runs whose time series come back in :attr:`StudyRuns.frames`.
    on_done : callable, optional
        Called after each run (finished or failed), for a progress bar.

    Returns
    -------
    StudyRuns
        The finished and failed runs; ``interrupted`` when Ctrl-C or SIGTERM stopped it.
    """
    from concurrent.futures.process import BrokenProcessPool

    import pyarrow.csv
    import pyarrow.parquet  # noqa: F401 - the writers, imported once here and inherited by the workers

    from dathc import paper  # noqa: F401
    from dathc.batch import executor as batch
    from dathc.io.journal import append, file_digest
    from dathc.io.studydir import run_key

    out = StudyRuns()
    want = frames_for or set()

    def done(i: int, get: batch.Getter) -> None:
        key = run_key(*todo[i])
        try:
            summary, frame = get()
            digest = file_digest(directory / f"{key}.{fmt}")  # the file as written, checked on resume
        except BrokenProcessPool:  # a worker died (killed, out of memory): its runs failed, to be rerun
            out.failures[key] = "a worker process died while running it (killed, or out of memory?)"
        except (ValueError, RuntimeError, ArithmeticError, OSError) as exc:
            out.failures[key] = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        else:
            out.summaries[key] = summary
            if frame is not None:
                out.frames[key] = frame
            entry = {"key": key, "status": "ok", "file": f"{key}.{fmt}", **digest, "summary": summary}
            append(directory, [entry])
        if key in out.failures:
            append(directory, [{"key": key, "status": "failed", "error": out.failures[key]}])
        if on_done is not None:
            on_done(out)

    tasks = [(c, ld, t_end, fmt, str(directory), (c, ld) in want) for c, ld in todo]
    try:
        # on Ctrl-C or SIGTERM the workers are killed at once (a run a worker finished meanwhile is not
        # journalled, so it is run again next time) and the interrupt ends the attempt
        batch.run_pool(run_into, tasks, jobs, done)
    except KeyboardInterrupt:
        out.interrupted = True
    return out
