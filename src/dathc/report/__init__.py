"""The reproduction report: the paper's §4.1 figures and verdict table as HTML and Markdown."""

from __future__ import annotations

from dathc.report.builder import FIGURE_RUNS, FIGURES, RunRecord, build_report, record

__all__ = ["FIGURES", "FIGURE_RUNS", "RunRecord", "build_report", "record"]
