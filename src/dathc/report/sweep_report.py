"""The report of a sweep: ``report.html``, self-contained, its figures embedded as base64 PNG.

It shows what ``dathc sweep summarize`` prints (the fault probability with its 95 % Wilson interval,
by a factor, the factors' rank correlations, a saltelli sweep's Sobol' indices) and two figures: a
fault-probability map over the two factors with the largest |rank correlation| (a binned grid, colour
= probability, each cell's faults and runs written in it, the axes named in words) and the histogram
of the peak retraction speed of the ok runs.

Figures are :class:`matplotlib.figure.Figure` objects built directly (never pyplot, the backend is
left as it is). Values are SI inside and shown in engineering units (kN, mm, mm/s).
"""

from __future__ import annotations

import base64
import html as _html
import io
import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from dathc.sweep.summary import (
    SPEED,
    Estimate,
    FaultMap,
    Group,
    Influence,
    by_factor,
    display,
    estimate,
    fault_map,
    influences,
)

_CSS = (
    "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.2em .6em;text-align:right}"
    "th{background:#f3f3f3}td.k{text-align:left}img{max-width:100%}"
)


def _png(fig: Any) -> str:
    """A figure as a base64 PNG."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _axis_label(key: str, edges: np.ndarray) -> list[str]:
    return [display(key, float(v), 3) for v in edges]


def factor_words(key: str) -> str:
    """A factor in words for an axis: its meaning and its key, ``"weight of beam plus load (beam.G)"``
    (the key alone where its meaning is long or unknown); the ticks carry the unit."""
    from dathc.sweep.keys import parse_key

    try:
        meaning = parse_key(key).spec.doc.split(";")[0]
    except Exception:  # a column that is not a system-file key
        return key
    meaning = re.sub(r"\s*\((Eqs?\.|Table)[^)]*\)", "", meaning).strip()  # the source is for the docs
    return f"{meaning} ({key})" if meaning and len(meaning) <= 64 else key


def map_figure(fmap: FaultMap) -> Any:
    """The fault-probability map: a grid of ``fmap``'s bins, colour = probability, ``faults/runs`` in each cell."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 5.2), layout="constrained")
    ax = fig.add_subplot()
    prob = np.ma.masked_invalid(fmap.probability)
    mesh = ax.pcolormesh(
        np.arange(len(fmap.x_edges)), np.arange(len(fmap.y_edges)), prob, cmap="RdYlGn_r", vmin=0, vmax=1
    )
    fig.colorbar(mesh, ax=ax, label="fault probability (overspeed descent)")
    for (i, j), n in np.ndenumerate(fmap.runs):
        if n:
            ax.text(j + 0.5, i + 0.5, f"{fmap.faults[i, j]}/{n}", ha="center", va="center", fontsize=8)
    ax.set_xticks(np.arange(len(fmap.x_edges)), _axis_label(fmap.x_key, fmap.x_edges), rotation=30, fontsize=8)
    ax.set_yticks(np.arange(len(fmap.y_edges)), _axis_label(fmap.y_key, fmap.y_edges), fontsize=8)
    ax.set_xlabel(factor_words(fmap.x_key))
    ax.set_ylabel(factor_words(fmap.y_key))
    ax.set_title("fault probability (faults / erected ok runs in each cell)")
    return fig


def speed_figure(frame: Any, bins: int = 30) -> Any:
    """The histogram of the peak retraction speed of the ok runs [mm/s]."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.add_subplot()
    ok = frame[frame["status"] == "ok"] if len(frame) else frame
    v = np.asarray(ok[SPEED], dtype=float) * 1e3 if len(ok) else np.array([])
    v = v[np.isfinite(v)]
    if v.size:
        ax.hist(v, bins=min(bins, max(1, v.size)), color="#4477aa", edgecolor="white")
    ax.set_xlabel("peak retraction speed [mm/s]")
    ax.set_ylabel("runs")
    ax.set_title(f"peak retraction speed of {v.size} ok runs")
    return fig


def _pct(v: float) -> str:
    return "-" if math.isnan(v) else f"{100 * v:.1f} %"


def _estimate_cells(e: Estimate) -> str:
    return f"<td>{e.runs}</td><td>{e.faults}</td><td>{_pct(e.p)}</td><td>{_pct(e.low)} to {_pct(e.high)}</td>"


def _groups_html(key: str, groups: list[Group]) -> list[str]:
    h = _html.escape
    rows = [f"<h2>By {h(key)}</h2><table><tr><th>{h(key)}</th><th>runs</th><th>faults</th>"]
    rows[0] += "<th>probability</th><th>95 % interval</th></tr>"
    for g in groups:
        span = display(key, g.low) if g.low == g.high else f"{display(key, g.low)} to {display(key, g.high)}"
        rows.append(f'<tr><td class="k">{h(span)}</td>{_estimate_cells(g.estimate)}</tr>')
    return [*rows, "</table>"]


def _rho(v: float, p: float) -> str:
    return "-" if math.isnan(v) else f"{v:+.2f} (p = {p:.2g})"


def _influence_html(infl: list[Influence]) -> list[str]:
    h = _html.escape
    rows = ["<h2>The factors that matter most</h2><p>Spearman rank correlation, strongest first.</p><table>"]
    rows.append("<tr><th>factor</th><th>with the fault</th><th>with the peak retraction speed</th></tr>")
    for i in infl:
        rows.append(f'<tr><td class="k">{h(i.key)}</td><td>{_rho(i.rho_fault, i.p_fault)}</td>')
        rows[-1] += f"<td>{_rho(i.rho_speed, i.p_speed)}</td></tr>"
    return [*rows, "</table>"]


_OUTCOME = {"overspeed_descent": "the fault", "peak_retraction_speed": "the peak retraction speed"}


def _sobol_html(frame: Any, resolved: dict[str, Any] | None) -> list[str]:
    """The Sobol' indices of a saltelli sweep (:func:`dathc.sweep.sensitivity.sensitivities`); nothing for
    another method."""
    from dathc.sweep.sensitivity import sensitivities

    found = sensitivities(frame, resolved or {})
    if found is None:
        return []
    h = _html.escape
    rows = [
        "<h2>Sobol' sensitivity indices</h2><p>SALib, from the sweep's Saltelli design: first order S1 (the "
        "factor alone) and total ST (with its interactions), each &plusmn; its 95 % interval, strongest ST first.</p>"
    ]
    for sens in found:
        if sens.reason:
            rows.append(f"<p>With {_OUTCOME[sens.outcome]}: not computed: {h(sens.reason)}.</p>")
            continue
        rows.append(f"<p>With {_OUTCOME[sens.outcome]}:</p><table><tr><th>factor</th><th>S1</th><th>ST</th></tr>")
        for i in sens.indices:
            rows.append(
                f'<tr><td class="k">{h(i.key)}</td><td>{i.first:+.3f} &plusmn; {i.first_conf:.3f}</td>'
                f"<td>{i.total:+.3f} &plusmn; {i.total_conf:.3f}</td></tr>"
            )
        rows.append("</table>")
    return rows


def report_html(
    frame: Any,
    *,
    title: str,
    by: str | None = None,
    bins: int = 5,
    discrete: bool = False,
    resolved: dict[str, Any] | None = None,
) -> str:
    """The text of a sweep's ``report.html``.

    Parameters
    ----------
    frame : DataFrame
        The store's results (:func:`dathc.sweep.load`).
    title : str
        The heading (the store's name).
    by : str, optional
        A factor to show the probability by.
    bins : int
        Bins of a continuous factor (the table and the map).
    discrete : bool
        ``by`` is a discrete factor (grouped by its values).
    resolved : dict, optional
        The store's resolved sweep (:func:`dathc.sweep.store.settings`): a saltelli sweep's page
        shows its Sobol' indices.

    Returns
    -------
    str
        A self-contained HTML page.
    """
    h = _html.escape
    e = estimate(frame)
    infl = influences(frame)
    body = [f"<h1>Sweep {h(title)}</h1>", f"<p>{len(frame)} runs; fault = overspeed descent.</p>"]
    body.append(
        "<table><tr><th>runs (erected, ok)</th><th>faults</th><th>probability</th><th>95 % Wilson interval</th>"
    )
    body.append(f"</tr><tr>{_estimate_cells(e)}</tr></table>")
    if by is not None:
        body += _groups_html(by, by_factor(frame, by, bins, discrete))
    body += _influence_html(infl)
    body += _sobol_html(frame, resolved)
    if len(infl) >= 2:
        fmap = fault_map(frame, infl[0].key, infl[1].key, bins)
        body.append(f"<h2>Fault probability over {h(infl[0].key)} and {h(infl[1].key)}</h2>")
        body.append(f'<img alt="fault-probability map" src="data:image/png;base64,{_png(map_figure(fmap))}">')
    else:
        body.append("<p>No fault-probability map: the sweep has fewer than two factors.</p>")
    body.append("<h2>Peak retraction speed</h2>")
    body.append(f'<img alt="peak retraction speed" src="data:image/png;base64,{_png(speed_figure(frame))}">')
    return (
        '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f"<title>dathc sweep report: {h(title)}</title><style>{_CSS}</style></head><body>"
        + "\n".join(body)
        + "</body></html>\n"
    )


def write_report(path: Path, text: str, *, force: bool = False) -> None:
    """Write ``report.html`` whole or not at all, marked as dathc's; with ``force`` it replaces only a report
    dathc wrote (the caller checked the place: :func:`dathc.io.outputs.check_report_dir`, ``check_file``)."""
    from dathc.io.outputs import write_file

    write_file(path, lambda tmp: tmp.write_text(text, encoding="utf-8"), force=force, option="--report")
