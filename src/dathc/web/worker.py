"""What the server's worker processes run: a simulation and the files of a finished run.

A simulation returns two things: the page's answer, JSON text made here so the server only passes
it on (the time series decimated for plotting, the summary, the events of ``dathc explain`` and
the events told in words), and the run itself for the downloads. The downloads are written by the
CLI's own writers (:func:`dathc.io.rundir.write_timeseries`, :func:`dathc.simulation.plot_common.save_figure`)
into a temporary directory of the worker's, read back and removed: the server writes no other file.
"""

from __future__ import annotations

import json
import math
import os
import signal
import tempfile
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.children import die_with_parent
from dathc.errors import one_line
from dathc.io.config import SolverSettings
from dathc.model.system import SystemParameters

_progress: Any = None
"""The queue that carries ``(job id, t, t_end)`` back to the server (set by :func:`init_worker`)."""

DOWNLOADS = {
    "timeseries.csv": "text/csv",
    "figure.png": "image/png",
    "figure.svg": "image/svg+xml",
}
"""The files a finished run offers besides ``system.toml``, with their media types."""


def init_worker(progress: Any, parent: int | None = None) -> None:
    """Initialise a worker process: it ends when the server ends (even by ``kill -9``), Ctrl-C is
    the server's to handle (it stops the workers), and progress goes to ``progress``, a
    multiprocessing queue.

    Parameters
    ----------
    progress : multiprocessing.Queue or None
        Where ``(job id, t, t_end)`` goes.
    parent : int, optional
        The server's process id, as the server saw it (:func:`dathc.children.die_with_parent`; the
        workers are started from the pool's threads, so the watchdog alone, no kernel signal).
    """
    global _progress
    die_with_parent(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _progress = progress


def worker_main(conn: Connection, progress: Any, parent: int) -> None:
    """A worker process of :class:`dathc.web.pool.SimulationPool`: warm up, then run the tasks that
    arrive on ``conn`` (``(function, args)``) one at a time and send back ``("ok", result)`` or
    ``("error", type name, one line)``, until ``None`` or the pipe closes."""
    init_worker(progress, parent)
    try:
        warm()
    except Exception:  # noqa: BLE001 - a failing warm-up shows in the first task instead
        pass
    while True:
        try:
            task = conn.recv()
        except (EOFError, OSError):
            return
        if task is None:
            return
        fn, args = task
        try:
            out: tuple[Any, ...] = ("ok", fn(*args))
        except Exception as exc:  # noqa: BLE001 - every failure goes back as one line
            text = str(exc).strip()
            out = ("error", type(exc).__name__, one_line(text.splitlines()[0] if text else type(exc).__name__))
        try:
            conn.send(out)
        except (OSError, ValueError):  # the server is gone
            return


def warm() -> int:
    """Load the model's compiled code and the modules a run needs (a 0.2 s run); returns the pid."""
    from dathc.paper import system
    from dathc.report.explain import explain_result
    from dathc.simulation import simulate

    explain_result(simulate(system(8, "F1"), t_end=0.2))
    return os.getpid()


def decimate(data: dict[str, NDArray[np.float64]], points: int) -> NDArray[np.intp]:
    """Indices of about ``points`` evenly spaced samples, plus the first, the last and every
    column's minimum and maximum (so a peak is never lost to the stride)."""
    n = len(data["t"])
    stride = max(1, n // max(points, 2))
    keep = [np.arange(0, n, stride), np.array([n - 1])]
    for name, values in data.items():
        if name != "t" and len(values):
            finite = np.where(np.isfinite(values), values, np.nan)
            if np.isfinite(finite).any():
                keep.append(np.array([np.nanargmin(finite), np.nanargmax(finite)]))
    return np.unique(np.concatenate(keep))


def _finite(values: NDArray[np.float64]) -> list[float | None]:
    return [x if math.isfinite(x) else None for x in values.tolist()]


def run_simulation(
    job_id: str,
    system: SystemParameters,
    settings: SolverSettings,
    origin: dict[str, Any],
    source: str,
    max_wall_time: float,
    points: int,
) -> tuple[bytes, dict[str, Any]]:
    """Simulate one rig as ``dathc simulate`` does; returns the page's answer (JSON) and the run.

    Raises
    ------
    SimulationError
        When the integrator fails or the run computes longer than ``max_wall_time`` [s].
    """
    from dathc.io.config import resolved_toml
    from dathc.simulation import simulate

    def progress(t: float, t_end: float) -> None:
        if _progress is not None:
            _progress.put((job_id, t, t_end))

    progress(0.0, system.command.t_end if settings.t_end is None else settings.t_end)
    res = simulate(
        system,
        rtol=settings.rtol,
        dt_out=settings.dt_out,
        t_end=settings.t_end,
        meta=dict(origin),
        progress=progress,
        max_wall_time=max_wall_time,
    )
    answer = _answer(res, system, points)
    stored = {
        "data": {c["name"]: np.asarray(res.data[c["name"]], dtype=float) for c in answer["columns"]},
        "summary": res.summary,
        "events": [e.to_dict() for e in res.events],
        "meta": res.meta,
        "system_toml": resolved_toml(system, settings, source=source, origin=origin or None),
    }
    return json.dumps(answer, allow_nan=False).encode("utf-8"), stored


def _answer(res: Any, system: SystemParameters, points: int) -> dict[str, Any]:
    """The page's answer for a run: verdict, events, the series decimated to about ``points`` samples."""
    from dathc.assess.verdict import assess
    from dathc.assess.words import level_words
    from dathc.io.rundir import run_summary, to_json
    from dathc.report.explain import explain_result
    from dathc.simulation.result import columns
    from dathc.simulation.verdict import headline
    from dathc.web.views import geometry

    spec = columns(system.cylinder.n_stages)
    data = {name: np.asarray(res.data[name], dtype=float) for name, _, _ in spec if name in res.data}
    idx = decimate(data, points)
    summary = json.loads(to_json(run_summary(res)))
    a = assess(system, res.summary)
    return {
        "headline": headline(res.summary),
        "level": level_words(a),  # the CLI's words for the level (dathc.assess.words, the one source)
        "explain": explain_result(res),
        "summary": summary,
        "events": summary.pop("events"),
        "stages": system.cylinder.n_stages,
        "samples": len(data["t"]),
        "series": {name: _finite(values[idx]) for name, values in data.items()},
        "columns": [{"name": n, "unit": u, "doc": d} for n, u, d in spec if n in data],
        "geometry": geometry(system),
    }


def render(name: str, stored: dict[str, Any]) -> bytes:
    """One download of a finished run, written by the CLI's writer into a temporary directory.

    Parameters
    ----------
    name : str
        ``timeseries.csv``, ``figure.png`` or ``figure.svg`` (:data:`DOWNLOADS`).
    stored : dict
        The run as :func:`run_simulation` returned it.

    Raises
    ------
    ValueError
        For another name.
    """
    from dathc.io.rundir import write_timeseries
    from dathc.simulation.plot_common import save_figure
    from dathc.simulation.result import Event, SimulationResult

    if name not in DOWNLOADS:
        raise ValueError(f"download: {name!r} is not one of {', '.join(DOWNLOADS)}")
    res = SimulationResult(
        data=stored["data"],
        summary=stored["summary"],
        events=[Event(**e) for e in stored["events"]],
        meta=stored["meta"],
    )
    with tempfile.TemporaryDirectory(prefix="dathc-web-") as tmp:
        path = Path(tmp) / name
        if name.endswith(".csv"):
            write_timeseries(res, path, "csv")
        else:
            save_figure(res.plot(), path)
        return path.read_bytes()
