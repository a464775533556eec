"""The report's two pages from its content: ``report.md`` (Markdown) and ``report.html`` (figures embedded).

Both pages hold the same sections in the same order: the introduction and the agreement of the
constraint with the simulation, the verdict table, the plausibility warnings, the figures, the
figures not drawn, the sequence of events of every failing run and the runs that failed. Holds no
physics: the table's cells come from the summaries (lambda from
:func:`dathc.model.constraint.structural_parameter`, the headline from :func:`dathc.report.explain.headline`).
Used by :func:`dathc.report.build_report`.
"""

from __future__ import annotations

import base64
import html as _html
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from dathc.model.constraint import meets_constraint
from dathc.report.three_stage import HEAD as THREE_HEAD
from dathc.report.three_stage import KEYS as THREE_KEYS
from dathc.report.three_stage import ThreeStageSection
from dathc.simulation.summary import RunSummary
from dathc.simulation.verdict import headline


@dataclass(frozen=True)
class Page:
    """What the report shows, shared by the Markdown and the HTML page.

    Attributes
    ----------
    intro : str
        The opening paragraph (version, date, counts, settings).
    rows : list of dict
        One row per run in (case, load) order: ``case``, ``load``, ``d`` (d1-d4 [m]) and either
        ``summary`` or ``error``.
    warned : list of dict
        The rows whose run carries plausibility warnings.
    n_agree, n_erected : int
        Erected runs where the constraint's verdict and the simulation's agree, and all erected runs.
    drawn : list of (str, str, str, Path)
        The figures drawn, in report order: file stem, title, the paper's figure, PNG path.
    missing : list of str
        Titles of the figures not drawn (their runs were not in the study).
    explanations : mapping of (case, load) to str
        The sequence of events of every failing run.
    failures : mapping of (case, load) to str
        Runs that failed, with their one-line error.
    """

    intro: str
    rows: list[dict[str, Any]]
    warned: list[dict[str, Any]]
    n_agree: int
    n_erected: int
    drawn: list[tuple[str, str, str, Path]]
    missing: list[str]
    explanations: Mapping[tuple[int, str], str]
    failures: Mapping[tuple[int, str], str]
    three_stage: ThreeStageSection | None = None
    disagreements: Mapping[tuple[int, str], str] = field(default_factory=dict)


_HEAD = (
    "case",
    "load",
    "d1 [mm]",
    "d2 [mm]",
    "d3 [mm]",
    "d4 [mm]",
    "lambda",
    "constraint",
    "simulation",
    "envelope [kN]",
    "level",
    "erected",
    "peak speed [mm/s]",
    "steady speed [mm/s]",
    "onset [s]",
    "peak p1 [MPa]",
    "rebound [mm]",
    "raising osc.",
    "warnings",
)


def _warnings(summary: Mapping[str, Any]) -> list[str]:
    """The simulation's plausibility warnings of a run (one line each)."""
    return [str(w) for w in summary.get("warnings", []) or []]


def _number(v: Any, scale: float, fmt: str) -> str:
    """``fmt`` of ``v * scale``, or an empty cell when ``v`` is not a number (older summaries)."""
    return fmt.format(v * scale) if isinstance(v, int | float) and not isinstance(v, bool) else ""


def _raising(oscillations: Any) -> str:
    """The raising's strongest sustained oscillation, "4.9 Hz +-71 mm/s", or "none" (docs/stability.md)."""
    found = [o for o in oscillations or () if o.get("phase") == "raising"]
    if not found:
        return "none"
    o = max(found, key=lambda x: float(x.get("amplitude", 0.0)))
    return f"{float(o['frequency']):.1f} Hz +-{float(o['amplitude']) * 1e3:.0f} mm/s"


def _cells(row: dict[str, Any]) -> tuple[list[str], str, str]:
    """Table cells as text, plus the constraint and simulation verdict classes (ok / bad / fail).

    The simulation cell is the run's headline (:func:`dathc.report.explain.headline`); a run whose beam
    never reached the top has no peak speed (empty cell).
    """
    from dathc.model.constraint import structural_parameter

    d = row["d"]
    lam = structural_parameter(*d)
    meets = meets_constraint(lam)
    base = [str(row["case"]), row["load"], *(f"{v * 1e3:g}" for v in d), f"{lam:.2f}", "meets" if meets else "violates"]
    if "error" in row:
        return [*base, "run failed", "", "", "", "", "", "", "", "", "", ""], "ok" if meets else "bad", "fail"
    s = RunSummary.from_dict(row["summary"])
    onset = s.onset_time
    erected = s.erected
    overspeed = s.overspeed_descent and erected

    def speed(v: float) -> str:
        return f"{v * 1e3:.0f}"

    n_warn = len(s.warnings)
    a = row.get("assessment")
    cells = [
        *base,
        headline(s),
        "" if a is None else f"{a.envelope.margin / 1e3:+.1f}",
        "" if a is None else a.level,
        "yes" if erected else "NO",
        speed(s.peak_retraction_speed) if erected else "",
        speed(s.steady_retraction_speed),
        "" if onset is None or not erected else f"{onset:.2f}",
        _number(s.peak_pressures.get("p1"), 1e-6, "{:.1f}"),
        _number(s.rebound, 1e3, "{:.0f}") if erected else "",
        _raising(s.oscillations),
        str(n_warn) if n_warn else "",
    ]
    sim = "bad" if overspeed else ("ok" if erected else "fail")
    return cells, "ok" if meets else "bad", sim


# the page fits a 1280 px window: the 19 columns of the verdicts take about 1200 px; a table wider
# than the page (long warnings) scrolls in its own box, never the page
_CSS = """
body{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;font-size:0.85em}td,th{border:1px solid #bbb;padding:3px 4px;text-align:right}
.scroll{max-width:100%;overflow-x:auto}
th{background:#eee}.ok{background:#d9f2d9}.bad{background:#f8c9c9;font-weight:bold}.fail{background:#ffe9a8}
img{max-width:100%;border:1px solid #ddd}pre{background:#f6f6f6;padding:0.7em;overflow-x:auto}
"""


def markdown(page: Page) -> str:
    """The text of ``report.md``; the figures are linked as ``figures/<stem>.png``."""
    md = ["# Reproduction of the paper's §4.1", "", page.intro, ""]
    md += [
        f"The constraint's verdict and the simulation's agree in {page.n_agree} of {page.n_erected} erected runs.",
        "",
    ]
    md += ["## Verdicts", "", "| " + " | ".join(_HEAD) + " |", "|" + "---|" * len(_HEAD)]
    for r in page.rows:
        cells, _, _ = _cells(r)
        cells[7] = f"**{cells[7]}**" if cells[7] == "violates" else cells[7]
        cells[8] = f"**{cells[8]}**" if cells[8].startswith(("OVERSPEED", "run failed", "not erected")) else cells[8]
        md.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    md.append("")
    legend = _levels(page.rows)
    if legend:
        md += ["Levels (`dathc assess` without its Monte Carlo; docs/assess.md):", ""]
        md += [f"- **{name}**: {meaning}" for name, meaning in legend] + [""]
    if page.warned:
        md += ["## Warnings", "", "The simulation's plausibility checks flagged these runs:", ""]
        for r in page.warned:
            md += [f"- case {r['case']}, load {r['load']}:"] + [f"  - {w}" for w in _warnings(r["summary"])]
        md.append("")
    for stem, title, paper, _ in page.drawn:
        md += [f"## {title} (cf. {paper})", "", f"![{title}](figures/{stem}.png)", ""]
    if page.missing:
        md += ["Not drawn (their runs were not in this study): " + "; ".join(page.missing) + ".", ""]
    md += _three_stage_md(page.three_stage)
    if page.disagreements:
        md += ["## Where the constraint and the simulation disagree", ""]
        md += [f"- case {c}, load {ld}: {text}" for (c, ld), text in page.disagreements.items()]
        md.append("")
    if page.explanations:
        md += ["## Why the failing runs fail", ""]
        for (c, ld), text in page.explanations.items():
            md += [f"### Case {c}, load {ld}", "", "```", text, "```", ""]
    if page.failures:
        md += ["## Runs that failed", ""]
        md += [f"- case {c}, load {ld}: {msg}" for (c, ld), msg in sorted(page.failures.items())]
        md.append("")
    return "\n".join(md)


def _three_stage_md(sec: ThreeStageSection | None) -> list[str]:
    if sec is None:
        return []
    md = ["## Three stages: the generalised condition, simulated", "", sec.intro, ""]
    md += ["| " + " | ".join(THREE_HEAD) + " |", "|" + "---|" * len(THREE_HEAD)]
    md += ["| " + " | ".join(r[k] for k in THREE_KEYS) + " |" for r in sec.rows]
    md.append("")
    if sec.figure is not None:
        md += [f"![{sec.figure_title}](figures/{sec.figure.name})", "", sec.figure_title, ""]
    return md


def _three_stage_html(sec: ThreeStageSection | None) -> list[str]:
    if sec is None:
        return []
    h = _html.escape
    body = [f"<h2>Three stages: the generalised condition, simulated</h2><p>{h(sec.intro)}</p>"]
    body.append('<div class="scroll"><table><tr>')
    body.append("".join(f"<th>{h(c)}</th>" for c in THREE_HEAD) + "</tr>")
    body += ["<tr>" + "".join(f"<td>{h(r[k])}</td>" for k in THREE_KEYS) + "</tr>" for r in sec.rows]
    body.append("</table></div>")
    if sec.figure is not None:
        data = base64.b64encode(sec.figure.read_bytes()).decode("ascii")
        body.append(
            f'<p>{h(sec.figure_title)}</p><img alt="{h(sec.figure_title)}" '
            f'data-file="figures/{sec.figure.name}" src="data:image/png;base64,{data}">'
        )
    return body


def _html_verdicts(rows: list[dict[str, Any]]) -> list[str]:
    """The verdict table in HTML, each cell classed by its verdict (ok / bad / fail)."""
    h = _html.escape
    body = ['<h2>Verdicts</h2><div class="scroll"><table><tr>' + "".join(f"<th>{h(c)}</th>" for c in _HEAD) + "</tr>"]
    for r in rows:
        cells, ccls, scls = _cells(r)
        tds = []
        for i, c in enumerate(cells):
            warn = i == len(_HEAD) - 1
            cls = ccls if i == 7 else scls if i == 8 else ("bad" if c == "NO" else "fail" if warn and c else "")
            tds.append(f'<td class="{cls}">{h(c)}</td>' if cls else f"<td>{h(c)}</td>")
        body.append("<tr>" + "".join(tds) + "</tr>")
    body.append("</table></div>")
    legend = _levels(rows)
    if legend:
        items = "".join(f"<li><b>{h(name)}</b>: {h(meaning)}</li>" for name, meaning in legend)
        body.append(f"<p>Levels (<code>dathc assess</code> without its Monte Carlo):</p><ul>{items}</ul>")
    return body


def _levels(rows: Any) -> list[tuple[str, str]]:
    """The levels the table shows, each with its meaning (:data:`dathc.assess.levels.MEANING`)."""
    from dathc.assess.levels import MEANING

    shown = {a.level for r in rows if (a := r.get("assessment")) is not None}
    return [(name, MEANING[name]) for name in MEANING if name in shown]


def html(page: Page) -> str:
    """The text of ``report.html``: self-contained, every figure embedded as a base64 PNG."""
    h = _html.escape
    body = [f"<h1>Reproduction of the paper's §4.1</h1><p>{h(page.intro)}</p>"]
    body.append(
        "<p>The constraint's verdict and the simulation's agree in "
        f"<b>{page.n_agree} of {page.n_erected}</b> erected runs.</p>"
    )
    body += _html_verdicts(page.rows)
    if page.warned:
        body.append("<h2>Warnings</h2><p>The simulation's plausibility checks flagged these runs:</p><ul>")
        for r in page.warned:
            items = "".join(f"<li>{h(w)}</li>" for w in _warnings(r["summary"]))
            body.append(f"<li>case {r['case']}, load {h(r['load'])}:<ul>{items}</ul></li>")
        body.append("</ul>")
    for stem, title, paper, path in page.drawn:
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        body.append(
            f"<h2>{h(title)} (cf. {h(paper)})</h2>"
            f'<img alt="{h(title)}" data-file="figures/{stem}.png" src="data:image/png;base64,{data}">'
        )
    if page.missing:
        body.append("<p>Not drawn (their runs were not in this study): " + h("; ".join(page.missing)) + ".</p>")
    body += _three_stage_html(page.three_stage)
    if page.disagreements:
        body.append("<h2>Where the constraint and the simulation disagree</h2><ul>")
        body += [f"<li>case {c}, load {h(ld)}: {h(text)}</li>" for (c, ld), text in page.disagreements.items()]
        body.append("</ul>")
    if page.explanations:
        body.append("<h2>Why the failing runs fail</h2>")
        for (c, ld), text in page.explanations.items():
            body.append(f"<h3>Case {c}, load {h(ld)}</h3><pre>{h(text)}</pre>")
    if page.failures:
        body.append("<h2>Runs that failed</h2><ul>")
        body += [f"<li>case {c}, load {h(ld)}: {h(msg)}</li>" for (c, ld), msg in sorted(page.failures.items())]
        body.append("</ul>")
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>dathc reproduction report</title>'
        f"<style>{_CSS}</style></head><body>" + "\n".join(body) + "</body></html>\n"
    )
