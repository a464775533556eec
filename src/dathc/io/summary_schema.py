"""The shape of a saved run summary, checked when a run is read back (``plot``, ``explain``).

The schema is generated from :class:`dathc.simulation.summary.RunSummary`'s fields (a field added
there is a key checked here). A ``summary.json`` edited by hand (wrong types, missing keys, nulls)
is refused with one line naming the file and the key, instead of failing somewhere inside a figure
or a sentence; one written by an older dathc (``max_angle_deg``, ``stage1_reversal``) is read with
its keys converted (:func:`dathc.simulation.summary.upgrade`).
"""

from __future__ import annotations

import math
import types
import typing
from collections.abc import Mapping
from typing import Annotated, Any

from pydantic import AfterValidator, BaseModel, ConfigDict, StrictBool, StrictFloat, StrictInt, StrictStr, create_model
from pydantic import ValidationError as _ValidationError

from dathc.errors import ConfigError
from dathc.simulation.summary import FIELDS, LEGACY_KEYS, Field, upgrade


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


def _pydantic(tp: Any) -> Any:
    """The strict pydantic type of a :class:`RunSummary` field's annotation (tuples read as lists)."""
    origin, args = typing.get_origin(tp), typing.get_args(tp)
    if origin in (typing.Union, types.UnionType):
        parts = [_pydantic(a) for a in args]
        out = parts[0]
        for p in parts[1:]:
            out = out | p
        return out
    if origin is tuple:
        return list[_pydantic(args[0])]  # type: ignore[misc]
    if origin is dict:
        return dict[_pydantic(args[0]), _pydantic(args[1])]  # type: ignore[misc]
    return _SCALARS.get(tp, tp)


_SCALARS: dict[Any, Any] = {
    bool: StrictBool,
    int: StrictInt,
    float: Real,
    str: StrictStr,
    type(None): type(None),
    Any: Any,
}


def schema_model(fields: Mapping[str, Field]) -> type[BaseModel]:
    """The schema of ``summary.json``: every field of ``fields``
    (:func:`dathc.simulation.summary.fields_of`; the required ones required, the others at their
    default), plus the file's ``events``."""
    spec: dict[str, Any] = {}
    for f in fields.values():
        spec[f.key] = (_pydantic(f.type), ...) if f.required else (_pydantic(f.type), f.default)
    spec["events"] = (list[_Event], [])
    return create_model("_Summary", __config__=ConfigDict(extra="allow"), **spec)


_Summary = schema_model(FIELDS)
_OLD_NAME = {new: old for old, (new, _) in LEGACY_KEYS.items()}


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
    """Check a run summary's keys and types; returns it with the keys of an older dathc converted
    (``max_angle_deg`` [deg] to ``max_angle`` [rad], ...), everything else unchanged.

    Raises
    ------
    ConfigError
        ``FILE: key 'erected' must be true or false, got "yes"`` (the key as the file names it).
    """
    upgraded = upgrade(summary)
    try:
        _Summary.model_validate(upgraded)
    except _ValidationError as exc:
        err = exc.errors()[0]
        loc = [str(p) for p in err["loc"] if str(p) not in ("float", "int", "str", "bool", "none")]
        if loc and loc[0] in _OLD_NAME and loc[0] not in summary:
            loc[0] = _OLD_NAME[loc[0]]
        key = ".".join(loc)
        kind = err["type"]
        if kind == "missing":
            raise ConfigError(f"{where}: key {key!r} is missing (a summary written by dathc has it)") from None
        want = _TYPES.get(kind, str(err["msg"]).lower())
        if "must be finite" in str(err["msg"]):
            want = "finite"
        got = summary.get(loc[0], err.get("input")) if len(loc) == 1 else err.get("input")
        raise ConfigError(f"{where}: key {key!r} must be {want}, got {_short(got)}") from None
    return upgraded


def is_summary(value: Any) -> bool:
    """Whether ``value`` has the shape of a run summary (see :func:`validate_summary`)."""
    if not isinstance(value, dict):
        return False
    try:
        _Summary.model_validate(upgrade(value))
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
