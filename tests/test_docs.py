"""Documentation that must not drift from the code."""

from __future__ import annotations

from pathlib import Path

from dathc.report.paramdoc import missing_docs, parameter_table_markdown

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test_every_parameter_is_documented_with_its_source() -> None:
    assert missing_docs() == []
    table = parameter_table_markdown()
    for line in table.splitlines():
        if line.startswith("| `"):
            assert any(mark in line for mark in ("Table", "Assumed", "assumed", "§4.1", "Chosen")), line


def test_parameter_page_is_up_to_date() -> None:
    assert (DOCS / "parameters.md").read_text(encoding="utf-8").strip() == parameter_table_markdown().strip()


def test_nomenclature_names_real_code() -> None:
    import dathc.model.state as state

    text = (DOCS / "nomenclature.md").read_text(encoding="utf-8")
    for slot in ("X1", "X2", "P1", "P2", "P_A", "P_B"):
        assert f"`{slot}`" in text and hasattr(state, slot)
