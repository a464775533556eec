"""One batch of runs on a worker (a local process or a Dask worker): read, simulate, summarise.

Each run's system file is the base with the run's values put in, read by the system file's own
rules: a design the rules refuse (nesting, a wall, a range) is a ``rejected`` row with the reason,
a run the solver cannot finish is ``failed``; nothing is dropped. A row holds only SI numbers,
booleans and text (:data:`SUMMARY_COLUMNS`), so it is cheap to send back.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

from dathc.sweep.keys import Base, Target, apply
from dathc.sweep.plan import Run

SUMMARY_COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("erected", "bool", "the beam reached the upright stop"),
    ("overspeed_descent", "bool", "the detector's verdict (stage reversal or flow excess)"),
    ("reversal_stage", "int64", "the stage that moved against the retract command (1..N), null if none"),
    ("stage1_reversal", "bool", "stage 1 moved outward during the retraction"),
    ("flow_excess", "bool", "the retraction ran faster than the metered flow allows"),
    ("peak_retraction_speed", "float64", "peak retraction speed [m/s]"),
    ("steady_retraction_speed", "float64", "steady retraction speed [m/s]"),
    ("onset_time", "float64", "onset of the overspeed descent [s], null if none"),
    ("reversal_distance", "float64", "largest distance a stage moved against the command [m]"),
    ("max_angle", "float64", "largest beam angle [rad]"),
    ("peak_p1", "float64", "peak cap-side pressure p1 [Pa]"),
    ("peak_p2", "float64", "peak rod-side pressure p2 [Pa]"),
    ("peak_p_supply", "float64", "peak supply pressure [Pa]"),
    ("lambda", "float64", "structural parameter of Eq. 9 (two stages), null otherwise"),
    ("meets_condition", "bool", "meets lambda < -1 (two stages) or the generalised condition (N stages)"),
    ("plausible", "bool", "the run's self-check found nothing implausible"),
    (
        "envelope_margin",
        "float64",
        "the envelope criterion's margin [N] (docs/constraint.md section 11), from the system alone, not the run",
    ),
    ("wall_time", "float64", "wall time of the run on its worker [s]"),
)
"""The summary columns of a store row: name, Arrow type, meaning (units SI)."""


@dataclass(frozen=True)
class BatchJob:
    """What a worker needs for a batch: the base, the factors' targets and the runs.

    Attributes
    ----------
    base : Base
        The base system.
    targets : tuple of Target
        The factors' targets, in the order of each run's values.
    runs : list of Run
        The runs of the batch.
    max_wall_time : float
        Wall-time budget of one run [s].
    keep : str
        Whose time series come back (``"none"``, ``"faults"``, ``"all"``): as Parquet bytes under
        :data:`TIMESERIES`, which the driver takes out of the row and writes into the store.
    """

    base: Base
    targets: tuple[Target, ...]
    runs: list[Run]
    max_wall_time: float = 600.0
    keep: str = "none"


TIMESERIES = "_timeseries"
"""The key of a row holding a kept run's time series (Parquet bytes); never a column of the store."""


def timeseries_bytes(res: Any) -> bytes:
    """A run's time series as the bytes of a Parquet file (:func:`dathc.io.rundir.write_timeseries`)."""
    import tempfile
    from pathlib import Path

    from dathc.io.rundir import write_timeseries

    with tempfile.TemporaryDirectory(prefix="dathc-ts-") as d:
        path = Path(d) / "timeseries.parquet"
        write_timeseries(res, path, "parquet")
        return path.read_bytes()


def run_batch(job: BatchJob) -> list[dict[str, Any]]:
    """Run every run of a batch; one row per run, in order (rejected and failed runs included)."""
    return [_one(job, run) for run in job.runs]


def _row(run: Run, job: BatchJob, status: str, reason: str | None) -> dict[str, Any]:
    row: dict[str, Any] = {"sample": run.sample, "run_id": run.run_id}
    row.update({t.key: v for t, v in zip(job.targets, run.values, strict=True)})
    row.update({"status": status, "reason": reason})
    row.update({name: None for name, _, _ in SUMMARY_COLUMNS})
    return row


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if text else type(exc).__name__


def _one(job: BatchJob, run: Run) -> dict[str, Any]:
    from dathc.errors import ConfigError
    from dathc.io.config import system_file_from_dict
    from dathc.simulation.run import simulate

    values = dict(zip(job.targets, run.values, strict=True))
    if any(not math.isfinite(v) for v in run.values):
        return _row(run, job, "rejected", "a factor's value is not finite")
    try:
        loaded = system_file_from_dict(apply(job.base, values))
    except (ConfigError, ValueError) as exc:
        return _row(run, job, "rejected", _first_line(exc))
    margin = _envelope_margin(loaded.system)
    start = time.perf_counter()
    try:
        s = loaded.settings
        res = simulate(loaded.system, rtol=s.rtol, dt_out=s.dt_out, t_end=s.t_end, max_wall_time=job.max_wall_time)
    except Exception as exc:  # a failed run is a row, never a lost batch
        row = _row(run, job, "failed", f"{type(exc).__name__}: {_first_line(exc)}")
        row["wall_time"] = time.perf_counter() - start
        return row
    row = _row(run, job, "ok", None)
    row.update(summary_fields(res.summary))
    row["envelope_margin"] = margin
    row["wall_time"] = time.perf_counter() - start
    if job.keep == "all" or (job.keep == "faults" and row["overspeed_descent"]):
        row[TIMESERIES] = timeseries_bytes(res)
    return row


def _envelope_margin(system: Any) -> float | None:
    """The envelope's margin [N] of a run's system; None where it has no seated contact to judge."""
    from dathc.model.envelope import envelope

    try:
        m = envelope(system).margin
    except (ArithmeticError, ValueError):  # a criterion that cannot be evaluated never costs the run its row
        return None
    return None if math.isnan(m) else m


def summary_fields(summary: dict[str, Any]) -> dict[str, Any]:
    """The store's summary columns from a run's summary (:func:`dathc.simulation.run.simulate`)."""
    from dathc.model.constraint import meets_constraint

    peaks = summary.get("peak_pressures") or {}
    lam = summary.get("lambda")
    meets = meets_constraint(lam) if lam is not None else summary.get("meets_condition")
    distances = summary.get("reversal_distances") or [summary.get("stage1_reversal_distance") or 0.0]
    stage = summary.get("reversal_stage")
    return {
        "erected": bool(summary.get("erected")),
        "overspeed_descent": bool(summary.get("overspeed_descent")),
        "reversal_stage": None if stage is None else int(stage),
        "stage1_reversal": bool(summary.get("stage1_reversal")),
        "flow_excess": bool(summary.get("flow_excess")),
        "peak_retraction_speed": _num(summary.get("peak_retraction_speed")),
        "steady_retraction_speed": _num(summary.get("steady_retraction_speed")),
        "onset_time": _num(summary.get("onset_time")),
        "reversal_distance": max(float(d) for d in distances),
        "max_angle": math.radians(float(summary["max_angle_deg"])) if "max_angle_deg" in summary else None,
        "peak_p1": _num(peaks.get("p1")),
        "peak_p2": _num(peaks.get("p2")),
        "peak_p_supply": _num(peaks.get("p_supply")),
        "lambda": _num(lam),
        "meets_condition": None if meets is None else bool(meets),
        "plausible": bool(summary.get("plausible", True)),
    }


def _num(v: Any) -> float | None:
    return None if v is None else float(v)


def results_schema(keys: tuple[str, ...]) -> Any:
    """The Arrow schema of a store's rows: ``sample``, ``run_id``, the factors [SI], ``status``,
    ``reason`` and :data:`SUMMARY_COLUMNS` (the same for every part, so the dataset reads as one table)."""
    import pyarrow as pa

    types = {"bool": pa.bool_(), "int64": pa.int64(), "float64": pa.float64()}
    fields = [pa.field("sample", pa.int64(), nullable=False), pa.field("run_id", pa.string(), nullable=False)]
    fields += [pa.field(k, pa.float64()) for k in keys]
    fields += [pa.field("status", pa.string(), nullable=False), pa.field("reason", pa.string())]
    fields += [pa.field(name, types[t]) for name, t, _ in SUMMARY_COLUMNS]
    return pa.schema(fields)
