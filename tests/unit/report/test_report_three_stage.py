"""The report's three-stage section: three designs simulated, the table and the runaway's figure."""

from __future__ import annotations

from pathlib import Path

from dathc.report import three_stage
from dathc.report.pages import Page, html, markdown


def test_the_section_shows_what_each_design_does(tmp_path: Path) -> None:
    sec = three_stage.build(tmp_path)
    assert [r["breaks"] for r in sec.rows] == ["none", "1-2", "2-3"]
    assert sec.rows[0]["verdict"] == "no overspeed descent" and float(sec.rows[0]["margin"]) > 0
    assert sec.rows[2]["verdict"].startswith("OVERSPEED DESCENT") and sec.rows[2]["reversal"].startswith("stage 2, ")
    assert sec.figure is not None and sec.figure.name == "fig21_three_stage.png" and sec.figure.stat().st_size > 10_000
    page = Page("intro", [], [], 0, 0, [], [], {}, {}, three_stage=sec)
    md = markdown(page)
    assert "## Three stages: the generalised condition, simulated" in md
    assert "| 250/240/200/160/140/125 | 2-3 |" in md and "figures/fig21_three_stage.png" in md
    assert 'data-file="figures/fig21_three_stage.png"' in html(page)
