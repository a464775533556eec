"""Documentation that must not drift from the code."""

from __future__ import annotations

from pathlib import Path

from dathc.report.paramdoc import missing_docs, parameter_table_markdown

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_every_parameter_is_documented_with_its_source() -> None:
    assert missing_docs() == []
    table = parameter_table_markdown()
    for line in table.splitlines():
        if line.startswith("| `"):
            assert any(mark in line for mark in ("Table", "Assumed", "assumed", "§4.1", "Chosen")), line


def test_parameter_page_is_up_to_date() -> None:
    assert (DOCS / "parameters.md").read_text(encoding="utf-8").strip() == parameter_table_markdown().strip()


def test_nomenclature_states_are_generated_from_the_layout() -> None:
    from dathc.model.layout import nomenclature_markdown

    text = (DOCS / "nomenclature.md").read_text(encoding="utf-8")
    start = text.index("<!-- generated: dathc.model.layout.nomenclature_markdown(2) -->")
    end = text.index("<!-- end generated -->")
    assert text[start:end].split("\n", 1)[1].strip() == nomenclature_markdown(2).strip()


def test_no_slot_is_numbered_by_hand() -> None:
    """Slots come from the declarations: no module assigns a bare integer to a slot name."""
    import re

    src = Path(__file__).resolve().parents[2] / "src" / "dathc"
    pattern = re.compile(r"^(X\d|V\d|P_?[A-Z0-9]+|CHI\d|XS|K_[A-Z0-9_]+|N_STATES|N_PARAMS)\s*(,.*)?=\s*\d", re.M)
    bad = [f"{p.name}: {m.group(0)}" for p in src.rglob("*.py") for m in pattern.finditer(p.read_text())]
    assert not bad, bad
    # nor indexes a packed block, the valve block or the CVODE user data by a bare integer, nor picks a
    # valve kind by its number (tests/unit/model/test_declared_once.py: the blocks are named)
    indexed = re.compile(r"\b(p\[(K_)?HOLD(ING)?\s*\+\s*\d|blk\[\d|user\[\d|data\[\d|kind\s*==\s*\d)")
    bad = [f"{p.name}: {m.group(0)}" for p in src.rglob("*.py") for m in indexed.finditer(p.read_text())]
    assert not bad, bad


def test_api_page_is_up_to_date() -> None:
    """docs/api.md is generated from the API's docstrings (``python -m dathc.api.doc > docs/api.md``)."""
    from dathc.api.doc import api_reference_markdown

    page = api_reference_markdown()
    assert (DOCS / "api.md").read_text(encoding="utf-8") == page
    for name in ("dathc.System.from_file", "System.with_", "dathc.simulate", "dathc.check", "dathc.assess"):
        assert f"### `{name}(" in page, name
    assert "**Values: one rule, the system file's**" in page and "`SimulationResult.to_xarray(extra=False)`" in page
