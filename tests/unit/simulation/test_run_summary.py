"""The typed run summary: one declaration from which summary.json's schema and the store's columns
are generated; summaries and stores written by an older dathc still read."""

from __future__ import annotations

import json
import math
import pickle
from dataclasses import FrozenInstanceError, dataclass
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from dathc.errors import ConfigError
from dathc.io.rundir import to_json
from dathc.io.summary_schema import is_summary, schema_model, validate_summary
from dathc.simulation.detect import detect
from dathc.simulation.summary import (
    FIELDS,
    STORE_COLUMNS,
    RunSummary,
    _f,
    fields_of,
    store_columns,
    upgrade,
)
from dathc.sweep.store import STORE_FORMAT, open_store, read_results
from dathc.sweep.worker import SUMMARY_COLUMNS, results_schema, summary_fields

FULL = RunSummary(
    case=3,
    load="F1",
    lam=-0.42,
    erected=True,
    max_angle=math.radians(89.9),
    overspeed_descent=True,
    onset_time=61.2,
    reversal_stage=1,
    reversal_distances=(0.19,),
    stage_reversal=True,
    reversal_distance=0.19,
    reversal_start=60.9,
    flow_excess=False,
    peak_retraction_speed=0.31,
    steady_retraction_speed=0.05,
    peak_retraction_time=63.0,
    retract_start=60.0,
    intervals=((61.2, 64.0),),
    relief_pressure=2.0e7,
    peak_pressures={"p1": 1.9e7, "p2": 2.5e7, "p_supply": 2.0e7, "p_A": 1.9e7, "p_B": 2.5e7},
    rebound=1e-4,
    warnings=("p2 peaked at 25 MPa",),
    plausible=False,
)


def test_round_trip_through_summary_json() -> None:
    text = to_json(FULL.to_dict())
    back = RunSummary.from_dict(json.loads(text))
    assert back == FULL and back.to_dict() == FULL.to_dict()
    assert back.intervals == ((61.2, 64.0),) and back.warnings == ("p2 peaked at 25 MPa",)  # tuples again
    assert json.loads(text)["lambda"] == -0.42 and "lam" not in json.loads(text)  # the JSON key is the paper's
    assert "meets_condition" not in FULL and "not_erected_reason" not in FULL  # None of an omitted key: absent
    assert FULL["max_angle"] == pytest.approx(math.radians(89.9)) and FULL.get("onset_time") == 61.2
    assert pickle.loads(pickle.dumps(FULL)) == FULL  # it travels to and from worker processes
    with pytest.raises(FrozenInstanceError):
        FULL.erected = False  # type: ignore[misc]


def test_strict_refuses_an_undeclared_key() -> None:
    with pytest.raises(KeyError, match="'margin9' is not a field"):
        RunSummary.from_dict({**FULL.to_dict(), "margin9": 1.0}, strict=True)
    assert "margin9" not in RunSummary.from_dict({**FULL.to_dict(), "margin9": 1.0})  # a file's extra keys


def test_every_field_is_declared_with_unit_and_meaning() -> None:
    assert FIELDS["max_angle"].unit == "rad" and FIELDS["reversal_distances"].stages == "1..N-1"
    for f in FIELDS.values():
        assert f.unit and f.doc, f.name
    assert not any("deg" in f.key or "stage1" in f.key for f in FIELDS.values())  # SI, stage-k names


def test_schema_and_store_columns_are_generated_from_the_fields() -> None:
    keys = set(schema_model(FIELDS).model_fields)
    assert {f.key for f in FIELDS.values()} <= keys
    assert [c for c, _, _ in SUMMARY_COLUMNS[: len(STORE_COLUMNS)]] == [c for c, _, _ in STORE_COLUMNS]
    names = results_schema(("beam.G",)).names
    assert all(c in names for c, _, _ in STORE_COLUMNS) and "stage_reversal" in names
    row = summary_fields(FULL)
    assert list(row) == [c for c, _, _ in STORE_COLUMNS]
    assert row["max_angle"] == pytest.approx(math.radians(89.9)) and row["peak_p2"] == 2.5e7
    assert row["meets_condition"] is False  # lambda -0.42 does not meet lambda < -1 (Eq. 8)


def test_adding_a_field_adds_a_schema_key_and_a_store_column() -> None:
    @dataclass(frozen=True, eq=False, kw_only=True)
    class Extended(RunSummary):
        spool_peak: float = _f("m", "largest spool travel", store=True, default=0.0)

    fields = fields_of(Extended)
    assert "spool_peak" in schema_model(fields).model_fields
    assert ("spool_peak", "float64", "largest spool travel [m]") in store_columns(fields)
    run = Extended.from_dict({**FULL.to_dict(), "spool_peak": 0.01}, strict=True)
    assert run.to_dict()["spool_peak"] == 0.01 and run.store_row()["spool_peak"] == 0.01
    with pytest.raises(ValidationError, match="spool_peak"):
        schema_model(fields).model_validate({**FULL.to_dict(), "spool_peak": "x"})


def _old_summary() -> dict[str, object]:
    """A summary.json of dathc before the typed summary: degrees, the stage-1 names."""
    new = FULL.to_dict()
    old = {k: v for k, v in new.items() if k not in ("max_angle", "stage_reversal", "reversal_distance")}
    old.pop("reversal_start")
    old.update(max_angle_deg=89.9, stage1_reversal=True, stage1_reversal_distance=0.19, stage1_reversal_start=60.9)
    return old


def test_an_old_summary_reads_with_its_keys_converted() -> None:
    old = _old_summary()
    assert is_summary(old)
    got = validate_summary(old, "summary.json")
    assert got["max_angle"] == pytest.approx(math.radians(89.9)) and "max_angle_deg" not in got
    assert RunSummary.from_dict(old) == FULL
    with pytest.raises(ConfigError, match="key 'max_angle_deg' must be a number"):  # named as the file has it
        validate_summary({**old, "max_angle_deg": "90"}, "summary.json")
    assert upgrade({"max_angle": 1.0, "max_angle_deg": 10.0}) == {"max_angle": 1.0}  # the new key wins


def test_an_old_summary_is_explained(tmp_path: Path) -> None:
    from dathc.report.explain import explain_summary

    old = {**_old_summary(), "erected": False, "overspeed_descent": False}
    old["events"] = [{"t": 60.9, "kind": "stage1_reversal", "text": "stage 1 began to move outward"}]
    text = explain_summary(old)
    assert "NOT erected (max 89.9 deg)" in text and "stage 1 began to move outward" in text


def test_detect_names_the_stage_k_reversal() -> None:
    """A three-stage retraction in which stage 2 (not stage 1) moves outward: the summary names it."""
    t = np.arange(0.0, 10.0, 0.01)
    u = np.where(t < 2.0, 1.0, -1.0)
    x1 = np.full_like(t, 0.5)
    x2 = np.where(t < 4.0, 1.0, 1.0 + 0.05 * (t - 4.0))  # outward while the cylinder shortens
    x3 = np.where(t < 2.0, 1.5, 1.5 - 0.05 * (t - 2.0))
    v3 = np.gradient(x3, t)
    data = {"t": t, "x1": x1, "x2": x2, "x3": x3, "v3": v3, "u": u, "q2": np.full_like(t, 1e-3), "phi": 1.5 + 0 * t}
    out = detect(data, [0.01, 0.01, 0.01], phi_max=math.radians(90))
    s = RunSummary.from_dict(out, strict=True)
    assert s.stage_reversal and s.reversal_stage == 2 and s.reversal_distance == pytest.approx(0.3, rel=0.02)
    assert s.reversal_distances[0] == 0.0 and s.reversal_start == pytest.approx(4.0, abs=0.02)
    assert s.max_angle == pytest.approx(1.5)


def _old_part(path: Path, sample: int, new_row: dict[str, object]) -> None:
    """Write a store part in the format-1 layout: ``stage1_reversal`` in the old column order."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    old_order = [
        "erected", "overspeed_descent", "reversal_stage", "stage1_reversal", "flow_excess",
        "peak_retraction_speed", "steady_retraction_speed", "onset_time", "reversal_distance", "max_angle",
        "peak_p1", "peak_p2", "peak_p_supply", "lambda", "meets_condition", "plausible", "envelope_margin",
        "wall_time",
    ]  # fmt: skip
    row = {"sample": sample, "run_id": f"r{sample}", "beam.G": 5e4, "status": "ok", "reason": None}
    row.update({c: new_row.get("stage_reversal" if c == "stage1_reversal" else c) for c in old_order})
    new = results_schema(("beam.G",))
    fields = {f.name: f for f in new}
    fields["stage1_reversal"] = fields["stage_reversal"].with_name("stage1_reversal")
    schema = pa.schema([fields[k] for k in row])
    pq.write_table(pa.Table.from_pylist([row], schema=schema), path)


def test_an_old_store_reads_with_the_current_columns(tmp_path: Path) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    settings = {"method": "grid", "factors": {}}
    with open_store(tmp_path / "store", settings, "") as store:
        marker = json.loads((store.path / ".dathc.json").read_text())
        assert marker["format"] == STORE_FORMAT == 2
        row = {**summary_fields(FULL), "envelope_margin": 1.0, "wall_time": 0.5}
        _old_part(store.results / "part-00000000-0000aaaa.parquet", 0, row)  # written by an older dathc
        new = {"sample": 1, "run_id": "r1", "beam.G": 6e4, "status": "ok", "reason": None, **row}
        table = pa.Table.from_pylist([new], schema=results_schema(("beam.G",)))
        pq.write_table(table, store.results / "part-00000001-0000bbbb.parquet")  # and one by this dathc
    old = read_results(tmp_path / "store")
    assert list(old.columns) == results_schema(("beam.G",)).names
    assert "stage1_reversal" not in old.columns and list(old["stage_reversal"]) == [True, True]
    assert list(old["sample"]) == [0, 1] and old["max_angle"].tolist() == [row["max_angle"]] * 2


def test_a_run_summary_survives_its_run_directory(tmp_path: Path) -> None:
    from dathc.io.rundir import load_run, save_run
    from dathc.paper import run

    res = run(8, "F1", t_end=3.0)
    assert isinstance(res.summary, RunSummary) and res.summary.case == 8 and res.summary.load == "F1"
    save_run(res, tmp_path / "r")
    _, summary = load_run(tmp_path / "r")
    back = RunSummary.from_dict(summary)
    assert back.to_dict() == {**res.summary.to_dict(), "intervals": []}  # the intervals stay in memory
    assert not back.erected and 0.0 < back.max_angle < math.radians(90)  # 3 s: still rising, in radians
