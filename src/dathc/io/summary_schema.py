"""The shape of a saved run summary, checked when a run is read back (``plot``, ``explain``).

A ``summary.json`` edited by hand (wrong types, missing keys, nulls) is refused with one line
naming the file and the key, instead of failing somewhere inside a figure or a sentence.
"""

from __future__ import annotations

import math
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, ConfigDict, StrictBool, StrictFloat, StrictInt, StrictStr
from pydantic import ValidationError as _ValidationError

from dathc.errors import ConfigError


def _finite(v: float) -> float:
    if not math.isfinite(v):
        raise ValueError("must be finite")
    return v


Real = Annotated[StrictFloat | StrictInt, AfterValidator(_finite)]


class _Event(BaseModel):
    model_config = ConfigDict(extra="allow")
    t: Real
    kind: StrictStr
    text: StrictStr


class _Summary(BaseModel):
    model_config = ConfigDict(extra="allow")
    erected: StrictBool
    overspeed_descent: StrictBool
    max_angle_deg: Real
    onset_time: Real | None = None
    retract_start: Real | None = None
    peak_retraction_speed: Real = 0.0
    steady_retraction_speed: Real = 0.0
    stage1_reversal: StrictBool = False
    stage1_reversal_distance: Real = 0.0
    stage1_reversal_start: Real | None = None
    reversal_stage: StrictInt | None = None
    reversal_distances: list[Real] = []
    flow_excess: StrictBool = False
    not_erected_reason: StrictStr | None = None
    case: StrictInt | None = None
    load: StrictStr | None = None
    events: list[_Event] = []
    warnings: list[StrictStr] = []


_TYPES = {
    "bool_type": "true or false",
    "float_type": "a number",
    "int_type": "a whole number",
    "string_type": "a string",
    "list_type": "a list",
    "model_type": "an object",
    "dict_type": "an object",
    "missing": "present",
}


def validate_summary(summary: dict[str, Any], where: str) -> dict[str, Any]:
    """Check a run summary's keys and types; returns it unchanged.

    Raises
    ------
    ConfigError
        ``FILE: key 'erected' must be true or false, got "yes"``.
    """
    try:
        _Summary.model_validate(summary)
    except _ValidationError as exc:
        err = exc.errors()[0]
        loc = [str(p) for p in err["loc"] if str(p) not in ("float", "int", "str", "bool")]
        key = ".".join(loc)
        kind = err["type"]
        if kind == "missing":
            raise ConfigError(f"{where}: key {key!r} is missing (a summary written by dathc has it)") from None
        want = _TYPES.get(kind, str(err["msg"]).lower())
        if "must be finite" in str(err["msg"]):
            want = "finite"
        got = err.get("input")
        raise ConfigError(f"{where}: key {key!r} must be {want}, got {_short(got)}") from None
    return summary


def is_summary(value: Any) -> bool:
    """Whether ``value`` has the shape of a run summary (see :func:`validate_summary`)."""
    if not isinstance(value, dict):
        return False
    try:
        _Summary.model_validate(value)
    except _ValidationError:
        return False
    return True


def _short(value: Any) -> str:
    import json

    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."
