"""The reproduction report on a short form: every figure is a valid PNG and both documents reference it;
verdicts are the runs' headlines, not-erected runs have no peak speed, warnings are listed."""

from __future__ import annotations

import base64
import re
from pathlib import Path

import pytest

from dathc.paper import run
from dathc.report import FIGURES, build_report, record

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> dict:  # type: ignore[type-arg]
    runs = {k: record(run(*k, t_end=65.0)) for k in ((3, "F1"), (8, "F1"), (3, "F2"))}
    runs[(3, "F1")].summary["warnings"] = ["p1 peaked at 69.5 MPa, 3.3x the highest valve setting"]
    out = tmp_path_factory.mktemp("report")
    built = build_report(out, runs, failures={(1, "F1"): "integrator failed at t = 3 s"}, settings={"t_end": "65 s"})
    return {**built, "runs": runs}


def test_every_figure_is_a_valid_png(report: dict) -> None:  # type: ignore[type-arg]
    figs = report["figures"]
    assert set(figs) == {f.stem for f in FIGURES} | {"fig21_three_stage"}  # cases 3 and 8 under F1 feed every figure
    for path in figs.values():
        data = Path(path).read_bytes()
        assert data.startswith(PNG) and len(data) > 5000


def test_markdown_and_html_reference_every_figure(report: dict) -> None:  # type: ignore[type-arg]
    md = Path(report["md"]).read_text()
    page = Path(report["html"]).read_text()
    for stem, path in report["figures"].items():
        assert f"](figures/{stem}.png)" in md
        assert f'data-file="figures/{stem}.png"' in page
        assert base64.b64encode(Path(path).read_bytes()).decode()[:200] in page  # embedded, self-contained
    assert not re.search(r'src="(?!data:)', page)  # no external resources


def test_table_and_explanations_show_the_verdicts(report: dict) -> None:  # type: ignore[type-arg]
    md = Path(report["md"]).read_text()
    row3 = next(line for line in md.splitlines() if line.startswith("| 3 | F1"))
    row8 = next(line for line in md.splitlines() if line.startswith("| 8 | F1"))
    assert "**violates**" in row3 and "| **OVERSPEED DESCENT at 60.87 s** |" in row3
    assert "meets" in row8 and "| no overspeed descent |" in row8
    assert "### Case 3, load F1" in md and "### Case 8, load F1" not in md
    assert "retract command came" in md and "margin of inequality (4) changed sign" in md
    assert "run failed" in md and "integrator failed at t = 3 s" in md
    page = Path(report["html"]).read_text()
    assert '<td class="bad">OVERSPEED DESCENT at 60.87 s</td>' in page and '<td class="ok">meets</td>' in page


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def test_not_erected_runs_are_headlined_and_have_no_peak_speed(report: dict) -> None:  # type: ignore[type-arg]
    md = Path(report["md"]).read_text()
    head = _cells(next(line for line in md.splitlines() if line.startswith("| case |")))
    line = next(line for line in md.splitlines() if line.startswith("| 3 | F2"))
    row = dict(zip(head, _cells(line), strict=True))
    assert row["simulation"].startswith("**not erected: stage 2 stalled at 39")
    assert row["erected"] == "NO" and row["peak speed [mm/s]"] == "" and row["onset [s]"] == ""
    page = Path(report["html"]).read_text()
    html_row = next(r for r in page.split("<tr>") if r.startswith("<td>3</td><td>F2</td>"))
    tds = re.findall(r"<td[^>]*>(.*?)</td>", html_row)
    assert tds[8].startswith("not erected: stage 2 stalled") and tds[12] == ""
    assert row["level"] == "does not erect"  # never erected: its descent was not tested
    assert '<td class="fail">not erected: ' in html_row


def test_levels_and_the_disagreements_are_named(tmp_path: Path) -> None:
    """The verdict column shows each run's level; every erected run where the constraint and the simulation
    disagree is named with the envelope's reason (case 6: lambda = -0.94 fails, yet it is safe on this rig)."""
    runs = {k: record(run(*k, t_end=65.0)) for k in ((3, "F1"), (8, "F1"), (6, "F1"))}
    md = Path(build_report(tmp_path, runs, failures={})["md"]).read_text()
    head = _cells(next(line for line in md.splitlines() if line.startswith("| case |")))
    table = md.split("## Verdicts", 1)[1].split("\n## ", 1)[0]
    lines = [line for line in table.splitlines() if line.startswith("| ") and not line.startswith("| case |")]
    rows = [dict(zip(head, _cells(line), strict=True)) for line in lines]
    levels = {(r["case"], r["load"]): r["level"] for r in rows}
    # the report has no Monte Carlo: case 6 is safe on the nominal run only (issue 21)
    assert levels[("6", "F1")] == "not confirmed" and levels[("8", "F1")] == "safe by design"
    assert levels[("3", "F1")] == "runs away"
    section = md.split("## Where the constraint and the simulation disagree", 1)[1].split("\n## ", 1)[0]
    named = re.findall(r"- case (\d+), load (F\d)", section)
    assert ("6", "F1") in named and all(c == "6" for c, _ in named), named
    assert "envelope margin" in section and "stage 2 starts first" in section


def test_warnings_are_listed(report: dict) -> None:  # type: ignore[type-arg]
    md = Path(report["md"]).read_text()
    assert "## Warnings" in md and "  - p1 peaked at 69.5 MPa, 3.3x the highest valve setting" in md
    assert "1 run carries plausibility warnings" in md
    row3 = _cells(next(line for line in md.splitlines() if line.startswith("| 3 | F1")))
    assert row3[-1] == "1"
    page = Path(report["html"]).read_text()
    assert "<h2>Warnings</h2>" in page and "<li>p1 peaked at 69.5 MPa, 3.3x the highest valve setting</li>" in page


def test_titles_name_the_runs_drawn(report: dict) -> None:  # type: ignore[type-arg]
    md = Path(report["md"]).read_text()
    assert "## Case 3 (lambda > -1) under load F1: displacements and velocity" in md
    assert "## Case 8 (lambda < -1) under load F1" in md
    assert "## Case 3 under loads F1, F2:" in md and "## Case 8 under load F1:" in md
    assert "Cases 1-6" not in md and "four loads" not in md


def test_the_page_fits_a_1280_px_window(report: dict) -> None:  # type: ignore[type-arg]
    """In Chromium at 1280 x 900 px: the page never scrolls sideways and the verdict table fits whole."""
    from webtools import browser_required, chromium

    try:
        from playwright.sync_api import sync_playwright
    except ImportError:  # pragma: no cover - the test extras install it
        if browser_required():
            raise
        pytest.skip("playwright is not installed (pip install -e '.[test]')")
    if chromium() is None:
        if browser_required():
            pytest.fail("DATHC_REQUIRE_BROWSER=1 but no chromium on PATH (apt-get install chromium)", pytrace=False)
        pytest.skip("no chromium on PATH: apt-get install chromium (CI sets DATHC_REQUIRE_BROWSER=1)")
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=chromium(), headless=True, args=["--no-sandbox"])
        try:
            page = b.new_page(viewport={"width": 1280, "height": 900})
            page.route("**/*", lambda route: route.abort())  # the page is self-contained: nothing to fetch
            page.set_content(Path(report["html"]).read_text(encoding="utf-8"))
            width = page.evaluate("document.documentElement.scrollWidth")
            tables = page.evaluate(
                "[...document.querySelectorAll('table')].map(t => [t.getBoundingClientRect().right, "
                "t.parentElement.scrollWidth, t.parentElement.clientWidth])"
            )
        finally:
            b.close()
    assert width <= 1280
    assert tables and all(right <= 1280 and inner <= box for right, inner, box in tables), tables


def test_the_load_angle_legend_is_in_words() -> None:
    """Fig. 4's legend says what the loads of Table 4 differ in: the weight and the barrel-end hinge."""
    from dathc.model.tables import LOAD_NAMES
    from dathc.report.builder import _load_curves
    from dathc.report.plotting import plot_load_angle

    legend = plot_load_angle(_load_curves()).axes[0].get_legend()
    texts = [t.get_text() for t in legend.get_texts()]
    assert [t.split(":")[0] for t in texts] == [f"load {ld}" for ld in LOAD_NAMES]
    assert all(re.fullmatch(r"load F\d: \d+\.\d kN, barrel-end hinge at x = \d+ mm", t) for t in texts), texts
    assert len(set(texts)) == 4


def test_the_raising_oscillation_is_in_the_table(report: dict) -> None:  # type: ignore[type-arg]
    # the valve as built makes the paper's rig self-excited in the raising (issue 20): 8/F1 says so
    md = Path(report["md"]).read_text()
    head = _cells(next(line for line in md.splitlines() if line.startswith("| case |")))
    row = dict(zip(head, _cells(next(line for line in md.splitlines() if line.startswith("| 8 | F1"))), strict=True))
    osc = [o for o in report["runs"][(8, "F1")].summary["oscillations"] if o["phase"] == "raising"]
    assert osc, "the paper's rig raises self-excited with the valve as built"
    top = max(osc, key=lambda o: o["amplitude"])
    assert row["raising osc."] == f"{top['frequency']:.1f} Hz +-{top['amplitude'] * 1e3:.0f} mm/s"
