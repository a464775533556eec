"""The reproduction report: the paper's §4.1 figures and verdict table as HTML and Markdown.

The names load on first use, so that a figure of one run (``dathc plot``) never loads the report's
builder, the paper's rigs or the compiled model.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dathc.report.builder import FIGURE_RUNS, FIGURES, RunRecord, build_report, record

__all__ = ["FIGURES", "FIGURE_RUNS", "RunRecord", "build_report", "record"]


def __getattr__(name: str) -> Any:
    if name in __all__:
        from dathc.report import builder

        value = getattr(builder, name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
