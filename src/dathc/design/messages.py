"""One-line messages for the validation errors of a requirements file (:mod:`dathc.design.requirements`)."""

from __future__ import annotations

import difflib
from typing import Any

from pydantic import BaseModel, ValidationError

from dathc.io.tomlfile import key_path, one_line
from dathc.units import show


def _model_at(loc: tuple[Any, ...], root: type[BaseModel]) -> type[BaseModel] | None:
    model: type[BaseModel] = root
    for part in loc:
        field = model.model_fields.get(str(part))
        ann = field.annotation if field else None
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return None
        model = ann
    return model


def validation_message(exc: ValidationError, root: type[BaseModel]) -> str:
    """The first error of a validation of ``root`` as one line ``key.path: rule`` (unknown keys first,
    with the nearest valid name), and how many more there are."""
    errors = sorted(exc.errors(), key=lambda e: e["type"] != "extra_forbidden")
    err = errors[0]
    loc = tuple(err["loc"])
    path = key_path(loc) or "(top level)"
    kind = err["type"]
    if kind == "missing":
        msg = f"{path}: required key is missing"
    elif kind == "extra_forbidden":
        parent = _model_at(loc[:-1], root)
        valid = sorted(parent.model_fields) if parent is not None else []
        close = difflib.get_close_matches(str(loc[-1])[:64], valid, n=1, cutoff=0.5)
        near = ".".join((*(str(x) for x in loc[:-1]), close[0])) if close else ""
        hint = f"did you mean {near!r}?" if close else f"valid keys: {', '.join(valid)}"
        msg = f"{path}: unknown key; {hint}"
    elif kind == "value_error":
        msg = f"{path}: {one_line(str(err['msg']).removeprefix('Value error, '))}"
    elif kind == "model_type":
        msg = f"{path}: expected a table [{path}], got {show(err.get('input'))}"
    elif kind == "literal_error":
        msg = f"{path}: {one_line(err['msg'].lower())}, got {show(err.get('input'))}"
    else:
        msg = f"{path}: {one_line(err['msg'])}"
    n = len(errors)
    return msg + (f" (and {n - 1} more error{'s' if n > 2 else ''})" if n > 1 else "")
