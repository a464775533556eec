"""Build ``report.md`` (with PNGs in ``figures/``) and a self-contained ``report.html``.

Mirrors the paper's §4.1: displacement and velocity of cases 1-6 and 7-12 under load F1
(cf. Figs. 7, 8, 10, 11), case 3 and case 8 under the four loads (Figs. 12, 13), stage 1 against
stage 2 in case 3 (Fig. 17), the load F against the beam angle (Fig. 4), a verdict table with each
run's headline (:func:`dathc.report.explain.headline`), the plausibility warnings of the simulation and a
sequence of events for every run that fails. Figure titles name the cases and loads actually
drawn. Holds no physics: it reads columns and summaries; the F-phi curve comes from
:func:`dathc.model.components.beam.load_force`. Never selects a matplotlib backend.
"""

from __future__ import annotations

import dataclasses
import re
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from dathc.io.rundir import atomic_write
from dathc.model.constraint import meets_constraint
from dathc.model.tables import LOAD_NAMES
from dathc.report.pages import Page, _warnings, html, markdown

if TYPE_CHECKING:
    import pandas as pd

    from dathc.simulation.result import SimulationResult


@dataclass
class RunRecord:
    """One run as the report needs it: its summary (with ``events``) and its time series (None for a
    run that no figure draws, see :data:`FIGURE_RUNS`)."""

    summary: dict[str, Any]
    frame: pd.DataFrame | None


@dataclass(frozen=True)
class Figure:
    """A figure of the report: file stem, generic title, the paper's figure it mirrors.

    The title drawn and printed is built from the runs actually present (see :func:`figure_titles`);
    ``title`` names the figure when it is not drawn.
    """

    stem: str
    title: str
    paper: str


FIGURES: tuple[Figure, ...] = (
    Figure("fig07_cases_1-6", "Cases 1-6 (lambda > -1) under load F1: displacements and velocity", "Figs. 7 and 10"),
    Figure("fig08_cases_7-12", "Cases 7-12 (lambda < -1) under load F1: displacements and velocity", "Figs. 8 and 11"),
    Figure("fig12_case3_loads", "Case 3 under the four loads", "Fig. 12"),
    Figure("fig13_case8_loads", "Case 8 under the four loads", "Fig. 13"),
    Figure("fig17_case3_stages", "Stage 1 against stage 2 in case 3, load F1", "Fig. 17"),
    Figure("fig04_load_angle", "Load F against the beam angle for the four loads", "Fig. 4"),
)
"""Every figure the report can hold, in report order."""


def record(res: SimulationResult) -> RunRecord:
    """A :class:`RunRecord` from an in-memory result."""
    summary = {**res.summary, "events": [e.to_dict() for e in res.events]}
    return RunRecord(summary=summary, frame=res.to_frame())


def _load_curves() -> dict[str, tuple[Any, Any]]:
    from dathc.model.components.beam import BeamParameters, load_force
    from dathc.model.tables import LOAD_NAMES, load_geometry

    curves = {}
    for ld in LOAD_NAMES:
        beam = BeamParameters(**load_geometry(ld))
        phi = np.linspace(0.0, beam.phi_max, 181)
        # the legend in words: what the loads of Table 4 differ in (the weight, the barrel-end hinge)
        label = f"load {ld}: {beam.G / 1e3:.1f} kN, barrel-end hinge at x = {beam.x_o1 * 1e3:.0f} mm"
        curves[label] = (phi, load_force(phi, np.zeros_like(phi), beam))
    return curves


def short_list(items: Iterable[int | str]) -> str:
    """Numbers or names like ``F2`` in a short form: ``1, 3-6``, ``F1-F4``, ``F1, F3``.

    Three or more consecutive numbers (with the same prefix) become a range; the rest are listed.
    """
    parsed: list[tuple[str, int | None, str]] = []
    for it in items:
        m = re.fullmatch(r"([^\d]*)(\d+)", str(it))
        parsed.append((m.group(1), int(m.group(2)), str(it)) if m else ("", None, str(it)))
    parsed.sort(key=lambda p: (p[0], -1 if p[1] is None else p[1], p[2]))
    out: list[str] = []
    i = 0
    while i < len(parsed):
        prefix, n, text = parsed[i]
        j = i
        while (
            n is not None
            and j + 1 < len(parsed)
            and parsed[j + 1][0] == prefix
            and parsed[j + 1][1] == (parsed[j][1] or 0) + 1
        ):
            j += 1
        if j - i >= 2:
            out.append(f"{text}-{parsed[j][2]}")
        else:
            out += [p[2] for p in parsed[i : j + 1]]
        i = j + 1
    return ", ".join(out)


def _plural(word: str, n: int) -> str:
    return word if n == 1 else word + "s"


def _lambda_note(case_numbers: list[int]) -> str:
    from dathc.model.constraint import structural_parameter
    from dathc.model.tables import case as table_case

    meets = set()
    for n in case_numbers:
        c = table_case(n)
        meets.add(meets_constraint(structural_parameter(c.d1, c.d2, c.d3, c.d4)))
    if meets == {False}:
        return " (lambda > -1)"
    if meets == {True}:
        return " (lambda < -1)"
    return ""


def cases_title(keys: Iterable[tuple[int, str]]) -> str:
    """``Cases 1, 3-6 under load F1`` for the (case, load) keys present."""
    keys = list(keys)
    cs = sorted({c for c, _ in keys})
    lds = sorted({ld for _, ld in keys})
    return f"{_plural('Case', len(cs))} {short_list(cs)} under {_plural('load', len(lds))} {short_list(lds)}"


def figure_titles(runs: Mapping[tuple[int, str], Any]) -> dict[str, str]:
    """The title of every figure that has data, built from the runs present (stem -> title)."""
    titles: dict[str, str] = {}
    for stem, keys, what in _FAMILIES:
        have = [k for k in keys if k in runs]
        if not have:
            continue
        lam = _lambda_note(sorted({c for c, _ in have})) if stem in ("fig07_cases_1-6", "fig08_cases_7-12") else ""
        base = cases_title(have)
        if lam:
            base = base.replace(" under", f"{lam} under", 1)
        titles[stem] = f"{base}: {what}"
    if (3, "F1") in runs:
        titles["fig17_case3_stages"] = "Stage 1 against stage 2 in case 3, load F1"
    titles["fig04_load_angle"] = f"Load F against the beam angle for loads {short_list(LOAD_NAMES)}"
    return titles


_FAMILIES: tuple[tuple[str, list[tuple[int, str]], str], ...] = (
    ("fig07_cases_1-6", [(c, "F1") for c in range(1, 7)], "displacements and velocity"),
    ("fig08_cases_7-12", [(c, "F1") for c in range(7, 13)], "displacements and velocity"),
    ("fig12_case3_loads", [(3, ld) for ld in LOAD_NAMES], "displacements and velocity"),
    ("fig13_case8_loads", [(8, ld) for ld in LOAD_NAMES], "displacements and velocity"),
)


FIGURE_RUNS: frozenset[tuple[int, str]] = frozenset({k for _, keys, _ in _FAMILIES for k in keys} | {(3, "F1")})
"""The runs whose time series the figures draw; the report needs only the summaries of the others."""


_Job = tuple[str, str, tuple[Any, ...], dict[str, Any]]


def _figure_jobs(runs: Mapping[tuple[int, str], RunRecord], fig_dir: Path) -> list[_Job]:
    """``(stem, plotting function, args, kwargs)`` for every figure that has data."""
    titles = figure_titles(runs)
    jobs: list[_Job] = []
    for stem, keys, _ in _FAMILIES:
        have = [k for k in keys if k in runs and runs[k].frame is not None]
        if not have:
            continue
        by_load = stem.endswith("_loads")
        label = (lambda k: f"load {k[1]}") if by_load else (lambda k: f"case {k[0]}")
        frames = {label(k): runs[k].frame for k in have}
        summaries = {label(k): runs[k].summary for k in have}
        # a fixed color per case (per load): a curve keeps its color whichever runs are present
        colors = {label(k): f"C{(LOAD_NAMES.index(k[1]) if by_load else k[0] - 1) % 10}" for k in have}
        kw = {"path": fig_dir / f"{stem}.png", "summaries": summaries, "colors": colors}
        jobs.append((stem, "plot_family", (frames, titles[stem]), kw))
    if (3, "F1") in runs and runs[(3, "F1")].frame is not None:
        r = runs[(3, "F1")]
        path = fig_dir / "fig17_case3_stages.png"
        jobs.append(("fig17_case3_stages", "plot_stages", (r.frame, r.summary, "Case 3, load F1"), {"path": path}))
    jobs.append(("fig04_load_angle", "plot_load_angle", (_load_curves(),), {"path": fig_dir / "fig04_load_angle.png"}))
    return jobs


def _draw(fn: str, args: tuple[Any, ...], kwargs: dict[str, Any]) -> None:
    from dathc.report import plotting

    getattr(plotting, fn)(*args, **kwargs)


def _figures(
    runs: Mapping[tuple[int, str], RunRecord], fig_dir: Path, jobs: int = 1
) -> tuple[dict[str, Path], dict[str, str]]:
    """Draw every figure that has data, over ``jobs`` processes; returns stem -> PNG path and stem -> title."""
    todo = _figure_jobs(runs, fig_dir)
    if jobs > 1 and len(todo) > 1:
        from dathc.batch import pool_map

        # largest first: the family figures take most of the time; the one executor's workers leave
        # Ctrl-C to this process, which stops them, and die with it
        order = sorted(todo, key=lambda j: j[1] != "plot_family")
        pool_map(_draw, [(fn, a, kw) for _, fn, a, kw in order], min(jobs, len(todo)))
    else:
        for _, fn, a, kw in todo:
            _draw(fn, a, kw)
    return {stem: kw["path"] for stem, _, _, kw in todo}, figure_titles(runs)


def _rows(runs: Mapping[tuple[int, str], RunRecord], failures: Mapping[tuple[int, str], str]) -> list[dict[str, Any]]:
    from dathc.model.tables import case as table_case

    rows = []
    for key in sorted(set(runs) | set(failures)):
        c = table_case(key[0])
        row: dict[str, Any] = {"case": key[0], "load": key[1], "d": [c.d1, c.d2, c.d3, c.d4]}
        if key in runs:
            row["summary"] = runs[key].summary
            row["assessment"] = _assessment(key, runs[key].summary)
        else:
            row["error"] = failures[key]
        rows.append(row)
    return rows


def _assessment(key: tuple[int, str], summary: Mapping[str, Any]) -> Any:
    """The run's level (no Monte Carlo): constraint, envelope and the run itself (:mod:`dathc.assess`)."""
    from dathc.assess.verdict import assess
    from dathc.paper import system

    return assess(system(*key), dict(summary))


def build_report(
    out: str | Path,
    runs: Mapping[tuple[int, str], RunRecord | SimulationResult],
    *,
    failures: Mapping[tuple[int, str], str] | None = None,
    settings: Mapping[str, Any] | None = None,
    jobs: int = 1,
    three_stage: bool = True,
) -> dict[str, Any]:
    """Write ``out/report.md``, ``out/figures/*.png`` and ``out/report.html``.

    Parameters
    ----------
    out : str or Path
        Directory (created if needed); files are written atomically.
    runs : mapping of (case, load) to RunRecord or SimulationResult
        The runs of the study (any subset of the 48).
    failures : mapping of (case, load) to str, optional
        Runs that failed, with their one-line error.
    settings : mapping, optional
        Solver settings and horizon, printed in the report.
    jobs : int
        Processes that draw the figures (1: in this process).
    three_stage : bool
        Add the three-stage section (:mod:`dathc.report.three_stage`: three designs simulated,
        about 0.3 s).

    Returns
    -------
    dict
        ``html``, ``md`` (paths), ``figures`` (stem -> PNG path), ``seconds`` (build time).
    """
    t0 = time.perf_counter()
    out = Path(out)
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    recs: dict[tuple[int, str], RunRecord] = {
        k: (v if isinstance(v, RunRecord) else record(v)) for k, v in runs.items()
    }
    failures = dict(failures or {})
    figs, titles = _figures(recs, fig_dir, jobs)
    page = _page(recs, failures, settings, figs, titles)
    if three_stage:
        from dathc.report import three_stage as ts

        section = ts.build(fig_dir)
        page = dataclasses.replace(page, three_stage=section)
        if section.figure is not None:
            figs = {**figs, section.figure.stem: section.figure}
    md_path, html_path = out / "report.md", out / "report.html"
    md_text, html_text = markdown(page), html(page)
    atomic_write(md_path, lambda p: p.write_text(md_text, encoding="utf-8"))
    atomic_write(html_path, lambda p: p.write_text(html_text, encoding="utf-8"))
    return {"html": html_path, "md": md_path, "figures": figs, "seconds": time.perf_counter() - t0}


def _page(
    recs: Mapping[tuple[int, str], RunRecord],
    failures: Mapping[tuple[int, str], str],
    settings: Mapping[str, Any] | None,
    figs: Mapping[str, Path],
    titles: Mapping[str, str],
) -> Page:
    """The report's content: the introduction, the verdict rows, the warnings, the agreement of the
    constraint with the simulation, the figures drawn and not drawn, the failing runs' events."""
    from dathc._version import __version__
    from dathc.report.explain import explain_summary

    rows = _rows(recs, failures)
    stamp = time.strftime("%Y-%m-%d %H:%M")
    setting_text = ", ".join(f"{k} = {v}" for k, v in (settings or {}).items())
    intro = (
        f"dathc {__version__}, {stamp}. {len(recs)} runs simulated, {len(failures)} failed."
        + (f" Settings: {setting_text}." if setting_text else "")
        + " Constraint: lambda < -1 (Eq. 8). Simulation: the overspeed-descent detector judges the motion alone."
    )
    failing = [
        r for r in rows if "summary" in r and r["summary"].get("overspeed_descent") and r["summary"].get("erected")
    ]
    warned = [r for r in rows if "summary" in r and _warnings(r["summary"])]
    if warned:
        verb = "carries" if len(warned) == 1 else "carry"
        intro += f" {len(warned)} {_plural('run', len(warned))} {verb} plausibility warnings (see Warnings)."
    agree = [r for r in rows if "summary" in r and r["summary"].get("erected")]  # a run never erected never descends
    n_agree = sum(
        1 for r in agree if meets_constraint(r["summary"]["lambda"]) == (not r["summary"]["overspeed_descent"])
    )
    return Page(
        intro=intro,
        rows=rows,
        warned=warned,
        n_agree=n_agree,
        n_erected=len(agree),
        drawn=[(f.stem, titles.get(f.stem, f.title), f.paper, figs[f.stem]) for f in FIGURES if f.stem in figs],
        missing=[f.title for f in FIGURES if f.stem not in figs],
        explanations={(r["case"], r["load"]): explain_summary(r["summary"]) for r in failing},
        failures=failures,
        disagreements=_disagreements(rows),
    )


def _disagreements(rows: list[dict[str, Any]]) -> dict[tuple[int, str], str]:
    """Every erected run where the constraint and the simulation disagree, with the reason."""
    from dathc.assess.words import disagreement

    out = {}
    for r in rows:
        text = disagreement(r["assessment"]) if "assessment" in r else None
        if text is not None:
            out[(r["case"], r["load"])] = text
    return out


__all__ = [
    "FIGURES",
    "FIGURE_RUNS",
    "RunRecord",
    "build_report",
    "cases_title",
    "figure_titles",
    "record",
    "short_list",
]
