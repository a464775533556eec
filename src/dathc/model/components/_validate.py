"""Shared validation for parameter dataclasses (each field named in the error)."""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

from dathc.errors import DesignError


def require_positive(obj: Any, prefix: str, names: tuple[str, ...] | None = None) -> None:
    """Raise DesignError unless each named float field is finite and > 0."""
    for f in fields(obj):
        if names is not None and f.name not in names:
            continue
        v = getattr(obj, f.name)
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if not math.isfinite(v):
            raise DesignError(f"{prefix}.{f.name} = {v} must be finite")
        if v <= 0:
            raise DesignError(f"{prefix}.{f.name} = {v:g} must be greater than zero")


def require_finite(obj: Any, prefix: str) -> None:
    """Raise DesignError unless every float field is finite."""
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, int | float) and not isinstance(v, bool) and not math.isfinite(v):
            raise DesignError(f"{prefix}.{f.name} = {v} must be finite")
