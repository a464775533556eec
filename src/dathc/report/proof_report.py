"""The envelope's proof report: confusion matrices of lambda < -1 and of the envelope against the
simulation, the counterexamples, and the safety maps (``dathc assess --proof``).

Figures are :class:`matplotlib.figure.Figure` objects built directly (never pyplot). The page is
written as ``proof.md`` (figures beside it as PNG) and ``proof.html`` (self-contained).
"""

from __future__ import annotations

import html as _html
import math
from pathlib import Path
from typing import Any

import numpy as np

from dathc.assess.proof import Confusion, compare
from dathc.errors import OutputError
from dathc.report.sweep_report import _png
from dathc.safefile import owned, write_file

_CSS = (
    "body{font-family:sans-serif;max-width:60em;margin:2em auto;padding:0 1em}"
    "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.2em .6em;text-align:right}"
    "th{background:#f3f3f3}img{max-width:100%}"
)


def _erected(frame: Any) -> Any:
    ok = frame[frame["status"] == "ok"]
    return ok[ok["erected"].astype(bool) & ok["envelope_margin"].notna()]


def safety_map(frame: Any) -> Any:
    """The simulated verdict against lambda and the envelope margin: each erected run a point."""
    from matplotlib.figure import Figure

    e = _erected(frame)
    fault = e["overspeed_descent"].astype(bool).to_numpy()
    lam, margin = e["lambda"].to_numpy(), e["envelope_margin"].to_numpy() / 1e3
    fig = Figure(figsize=(7.5, 5.0), layout="constrained")
    ax = fig.add_subplot()
    ax.scatter(lam[~fault], margin[~fault], s=6, c="#2a7", alpha=0.5, label="simulation: safe", lw=0)
    ax.scatter(lam[fault], margin[fault], s=6, c="#c33", alpha=0.5, label="simulation: overspeed descent", lw=0)
    ax.axvline(-1.0, color="k", lw=0.8, ls="--")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_yscale("symlog", linthresh=10.0)
    ax.set_xlabel("lambda (Eq. 9): the constraint holds left of -1")
    ax.set_ylabel("envelope margin [kN]: cannot float above 0")
    ax.set_title("The safety map: every erected run of the sample")
    ax.legend(loc="lower left", markerscale=3)
    return fig


def fault_rate_figure(frame: Any, width: float = 0.25) -> Any:
    """Share of erected runs with an overspeed descent in bins of lambda, and the envelope's calls."""
    from matplotlib.figure import Figure

    e = _erected(frame)
    lam = e["lambda"].to_numpy()
    fault = e["overspeed_descent"].astype(bool).to_numpy()
    unsafe = (e["envelope_margin"] <= 0).to_numpy()
    edges = np.arange(math.floor(lam.min() / width) * width, lam.max() + width, width)
    idx = np.clip(np.digitize(lam, edges) - 1, 0, len(edges) - 2)
    centres = 0.5 * (edges[:-1] + edges[1:])
    n = np.bincount(idx, minlength=len(centres)).astype(float)
    with np.errstate(invalid="ignore"):
        sim = np.bincount(idx, weights=fault, minlength=len(centres)) / n
        env = np.bincount(idx, weights=unsafe, minlength=len(centres)) / n
    fig = Figure(figsize=(7.5, 4.0), layout="constrained")
    ax = fig.add_subplot()
    ax.bar(centres, sim, width=0.9 * width, color="#c33", alpha=0.6, label="simulation: share that ran away")
    ax.plot(centres, env, "ko-", ms=3, lw=1, label="envelope: share called 'can float'")
    ax.axvline(-1.0, color="k", lw=0.8, ls="--")
    ax.set_xlabel("lambda (Eq. 9)")
    ax.set_ylabel("share of the erected runs")
    ax.set_ylim(0, 1.05)
    ax.legend(loc="upper left")
    return fig


def _table(name: str, c: Confusion) -> list[str]:
    return [
        f"| {name} | {c.safe_safe} | {c.safe_fault} | {c.unsafe_safe} | {c.unsafe_fault} | {c.total} |",
    ]


MAX_LISTED = 25
"""False 'safe' runs listed per sample, the largest margins first."""

HEAD = (
    "| criterion | safe, simulation safe | safe, simulation runs away (false safe) | unsafe, simulation safe "
    "(false unsafe) | unsafe, simulation runs away | runs |"
)


def summary_lines(label: str, frame: Any) -> list[str]:
    """The Markdown of one sample: counts, the two confusion matrices and the false-safe runs."""
    r = compare(frame)
    lam, env = r["lambda"], r["envelope"]
    share = env.unsafe_safe / lam.unsafe_safe if lam.unsafe_safe else math.nan
    lines = [
        f"### {label}",
        "",
        f"{r['runs']} runs, {r['ok']} finished, {r['erected']} erected (compared), {r['faults']} of them ran away.",
        "",
        HEAD,
        "|---|---|---|---|---|---|",
        *_table("lambda < -1", lam),
        *_table("envelope margin > 0", env),
        "",
        f"The envelope has {env.safe_fault} false 'safe' ({100 * env.safe_fault / max(env.total, 1):.2f} % of the "
        f"runs) and {env.unsafe_safe} false 'unsafe', {100 * share:.1f} % of lambda's {lam.unsafe_safe}.",
        "",
        *_banded_lines(r.get("banded")),
    ]
    fs = r["false_safe"]
    if len(fs):
        cols = [c for c in fs.columns if c.startswith("cylinder.d") and c[10:].isdigit()]
        cols = cols or [c for c in fs.columns if c.startswith("cylinder.diameters[")]
        lines += ["False 'safe' runs of the envelope:", ""]
        kinds = fs["stage_reversal"].astype(bool) | fs["reversal_stage"].notna()
        onset = fs["onset_time"] - fs["onset_time"].min()
        lines += [
            f"{int(kinds.sum())} of them are a stage moving against the command, {int((~kinds).sum())} the "
            "detector's flow excess alone; their margins [kN]: "
            + ", ".join(f"{q:.0%} below {v / 1e3:.1f}" for q, v in fs["envelope_margin"].quantile([0.5, 0.9]).items())
            + f"; onsets spread over {onset.max():.1f} s.",
            "",
        ]
        if len(fs) > MAX_LISTED:
            lines += [f"The {MAX_LISTED} with the largest margins (all are in the store):", ""]
        lines += [
            "| sample | diameters [mm] | G [kN] | lambda | margin [kN] | onset [s] | reversal [mm] | kind |",
            "|---|---|---|---|---|---|---|---|",
        ]
        shown = fs.sort_values("envelope_margin", ascending=False).head(MAX_LISTED)
        for _, row in shown.iterrows():
            d = "/".join(f"{row[c] * 1e3:g}" for c in cols)
            lam = "" if row["lambda"] != row["lambda"] else f"{row['lambda']:.2f}"
            lines.append(
                f"| {int(row['sample'])} | {d} | {row['beam.G'] / 1e3:.1f} | {lam} | "
                f"{row['envelope_margin'] / 1e3:+.1f} | {row['onset_time']:.2f} | "
                f"{row['reversal_distance'] * 1e3:.1f} | {_kind(row)} |"
            )
        lines.append("")
    return lines


def _banded_lines(b: Any) -> list[str]:
    """The envelope with its margin band (two stages; docs/constraint.md section 11.7)."""
    if b is None:
        return []
    return [
        f"With the margin band {b.band / 1e6:.2f} MPa (dathc.model.envelope_band): "
        f"cannot float {b.safe_safe} safe / {b.safe_fault} ran away (false safe); marginal, decided by "
        f"simulation, {b.marginal_safe} safe / {b.marginal_fault} ran away; may float {b.unsafe_safe} safe "
        f"(false unsafe) / {b.unsafe_fault} ran away.",
        "",
    ]


def _kind(row: Any) -> str:
    stage = row["reversal_stage"]
    if stage == stage and stage is not None:
        return f"stage {int(stage)} against the command"
    return "flow excess alone"


def write_proof_report(out: str | Path, samples: list[tuple[str, Any]]) -> dict[str, Path]:
    """Write ``proof.md``, ``proof.html`` and the figures of the first sample into ``out``.

    ``samples`` are ``(label, results frame)`` pairs, the drawn sample first, then any held out.
    Each file is marked as dathc's (:func:`dathc.safefile.write_file`); a previous report of dathc's
    is replaced, any other file of those names is refused before anything is written.

    Raises
    ------
    OutputError
        A page or figure of that name that dathc did not write (or that changed since).
    """
    from dathc.simulation.plot_common import _DPI  # save_figure's resolution

    root = Path(out)
    pages = {name: root / f"proof.{name}" for name in ("md", "html")}
    names = ("safety-map", "fault-rate")
    for p in [*pages.values(), *(root / f"{n}.png" for n in names)]:
        _owned(p)  # refuses a foreign file before anything is written
    figs = {"safety-map": safety_map(samples[0][1]), "fault-rate": fault_rate_figure(samples[0][1])}
    md = ["# The envelope criterion against the simulation", ""]
    for label, frame in samples:
        md += summary_lines(label, frame)
    paths: dict[str, Path] = {}
    for name, fig in figs.items():
        paths[name] = _write(root / f"{name}.png", lambda p, fig=fig: fig.savefig(p, format="png", dpi=_DPI))
    text = "\n".join(md) + "\n"
    _write(pages["md"], lambda p: p.write_text(text + "".join(f"![{n}]({n}.png)\n" for n in paths), "utf-8"))
    body = [f"<pre>{_html.escape(text)}</pre>"]
    body += [f'<img alt="{n}" src="data:image/png;base64,{_png(f)}">' for n, f in figs.items()]
    page = (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{TITLE}</title><style>{_CSS}</style>"
        "</head><body>" + "\n".join(body) + "</body></html>\n"
    )
    _write(pages["html"], lambda p: p.write_text(page, "utf-8"))
    return {**pages, **paths}


def _write(path: Path, write: Any) -> Path:
    """Write one file of the report, marked as dathc's; it replaces only a file dathc wrote."""
    return write_file(path, write, force=True, option="--proof")


TITLE = "dathc envelope proof"


def _owned(path: Path) -> bool:
    """Whether ``path`` is a file this report wrote (dathc's mark, unchanged); False when absent.

    Raises
    ------
    OutputError
        Any other file of that name: the user's, never replaced.
    """
    if not path.exists() and not path.is_symlink():
        return False
    if not owned(path):
        raise OutputError(f"{path}: exists and was not written by dathc assess --proof; choose another --proof")
    return True
