"""The one-line verdict of a run, shared by the result, its figures, the CLI and the report."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any


def headline(summary: Mapping[str, Any]) -> str:
    """One-line verdict of a run, the same in ``simulate``, ``explain``, figures and the report.

    ``OVERSPEED DESCENT at 60.91 s``, ``no overspeed descent``, or for a run whose beam never
    reached the upright stop ``not erected: <reason>`` (such a run never lowers from the top, so
    it has no overspeed verdict).
    """
    if summary.get("erected") is False:
        reason = summary.get("not_erected_reason")
        return "not erected" + (f": {reason}" if reason else "")
    if summary.get("overspeed_descent"):
        onset = summary.get("onset_time")
        return "OVERSPEED DESCENT" + (f" at {onset:.2f} s" if isinstance(onset, int | float) else "")
    return "no overspeed descent"
