"""A sweep file's ``envelope`` key: the envelope margin in each row by default, left out on request."""

from __future__ import annotations

import math
import tomllib

import pytest

from dathc.errors import ConfigError
from dathc.model.envelope import envelope
from dathc.sweep.plan import make_plan
from dathc.sweep.spec import resolved_text, sweep_from_dict
from dathc.sweep.worker import BatchJob, run_batch

FACTORS = {"beam.G": {"values": ["50 kN"]}}


def _sweep(**top: object):  # type: ignore[no-untyped-def]
    return sweep_from_dict({"method": "grid", **top, "factors": FACTORS})


def test_the_default_asks_for_the_margin_and_resolves_as_before() -> None:
    sweep = _sweep()
    assert sweep.envelope is True
    assert "envelope" not in sweep.resolved() and "envelope" not in resolved_text(sweep)


def test_envelope_false_resolves_as_written_and_reads_back() -> None:
    sweep = _sweep(envelope=False)
    assert sweep.resolved()["envelope"] is False
    again = sweep_from_dict(tomllib.loads(resolved_text(sweep)))
    assert again.envelope is False and again.resolved() == sweep.resolved()


@pytest.mark.parametrize("value", ["no", 0, 1, "false"])
def test_envelope_takes_only_a_boolean(value: object) -> None:
    with pytest.raises(ConfigError, match=r"^envelope: expected true or false"):
        _sweep(envelope=value)


def test_a_row_has_the_margin_only_when_asked() -> None:
    sweep = _sweep()
    plan = make_plan(sweep)
    targets = tuple(f.target for f in sweep.factors)
    (asked,) = run_batch(BatchJob(sweep.base, targets, plan))
    (skipped,) = run_batch(BatchJob(sweep.base, targets, plan, envelope=False))
    assert asked["status"] == skipped["status"] == "ok"
    from dathc.io.config import build_system
    from dathc.sweep.keys import apply_values

    system = build_system(apply_values(sweep.base, dict(zip(targets, plan[0].values, strict=True)))).system
    assert math.isfinite(asked["envelope_margin"]) and asked["envelope_margin"] == envelope(system).margin
    assert skipped["envelope_margin"] is None and "envelope_margin" in skipped  # the column stays
    same = {k for k in asked if k not in ("envelope_margin", "wall_time")}
    assert {k: asked[k] for k in same} == {k: skipped[k] for k in same}  # the run itself is the same
