"""The figures as an engineer reads them: readable scales, marked verdicts, titles from the runs drawn."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import dathc.report.plotting as plotting
from dathc.paper import run
from dathc.report.builder import cases_title, figure_titles, short_list
from dathc.report.plotting import frame_time, plot_family, plot_run, plot_stages
from dathc.simulation.result import SimulationResult


@pytest.fixture(scope="module")
def runs() -> dict[tuple[int, str], SimulationResult]:
    return {k: run(*k) for k in ((3, "F1"), (3, "F2"), (8, "F1"))}


def _labels(ax: Any) -> list[str]:
    return [str(line.get_label()) for line in ax.lines if not str(line.get_label()).startswith("_")]


def test_frames_of_either_shape_give_the_same_time(runs: dict[tuple[int, str], SimulationResult]) -> None:
    indexed = runs[(8, "F1")].to_frame()
    column = indexed.reset_index()  # the shape of a CSV read with pandas.read_csv
    assert np.array_equal(frame_time(indexed), frame_time(column))
    a = plot_run(indexed, runs[(8, "F1")].summary)
    b = plot_run(column, runs[(8, "F1")].summary)
    assert np.array_equal(a.axes[0].lines[0].get_xdata(), b.axes[0].lines[0].get_xdata())
    with pytest.raises(KeyError, match="no time"):
        frame_time(indexed.reset_index(drop=True))


def test_verdict_text_is_gone_the_headline_titles_the_figures(runs: dict[tuple[int, str], SimulationResult]) -> None:
    assert not hasattr(plotting, "verdict_text")
    res = runs[(3, "F2")]
    fig = plot_run(res.to_frame(), res.summary)
    assert "not erected: stage 2 stalled" in fig.get_suptitle()
    fig = plot_stages(res.to_frame(), res.summary, "Case 3, load F2")
    assert "not erected" in fig.get_suptitle() and "no overspeed descent" not in fig.get_suptitle()


def test_margin_panel_shows_its_sign_change(runs: dict[tuple[int, str], SimulationResult]) -> None:
    res = runs[(3, "F1")]
    m = res["margin4"] / 1e3
    assert m.max() > 1000 and (m < 0).any() and abs(m[m < 0]).min() < 5  # MN spikes, kN sign changes
    ax = plot_run(res.to_frame(), res.summary).axes[4]
    assert ax.get_yscale() == "symlog"
    lin = ax.yaxis.get_transform().linthresh
    assert 0 < lin <= 10  # a few kN are on the linear, readable part of the axis
    assert any(np.allclose(line.get_ydata(), 0.0) for line in ax.lines)  # the zero line


def test_relief_setting_is_drawn_when_the_summary_has_it(runs: dict[tuple[int, str], SimulationResult]) -> None:
    res = runs[(8, "F1")]
    ax = plot_run(res.to_frame(), {**res.summary, "relief_pressure": 21e6}).axes[2]
    line = next(ln for ln in ax.lines if ln.get_label() == "relief setting")
    assert np.allclose(line.get_ydata(), 21.0) and line.get_linestyle() == "--"
    ax = plot_run(res.to_frame(), {k: v for k, v in res.summary.items() if k != "relief_pressure"}).axes[2]
    assert "relief setting" not in _labels(ax)


def test_family_panels_are_readable_and_mark_every_verdict(runs: dict[tuple[int, str], SimulationResult]) -> None:
    frames = {f"load {k[1]}": runs[k].to_frame() for k in ((3, "F1"), (3, "F2"))}
    summaries = {f"load {k[1]}": runs[k].summary for k in ((3, "F1"), (3, "F2"))}
    fig = plot_family(frames, "Case 3 under loads F1, F2", summaries=summaries)
    x2, x1, v2 = fig.axes[:3]
    assert x1.get_ylabel() == "stage 1, x1 [mm]" and x2.get_ylabel() == "stage 2, x2 [mm]"
    assert _labels(x2) == ["load F1 (OVERSPEED)", "load F2 (not erected)"]
    styles = {str(line.get_label()): line.get_linestyle() for line in x2.lines}
    assert styles["load F1 (OVERSPEED)"] == "--" and styles["load F2 (not erected)"] == ":"
    # the velocity panel shows the retraction only, at a scale that is not set by the runaway's ringing
    lo, hi = v2.get_xlim()
    assert lo > 45.0 and hi == pytest.approx(100.0)
    peak = np.abs(runs[(3, "F1")]["v2"]).max() * 1e3
    y0, y1 = v2.get_ylim()
    assert peak > 900 and max(-y0, y1) < 0.8 * peak
    assert any("clipped" in t.get_text() for t in v2.texts)
    assert "dotted: not erected" in fig.get_suptitle()


def test_family_of_safe_runs_is_not_clipped(runs: dict[tuple[int, str], SimulationResult]) -> None:
    res = runs[(8, "F1")]
    fig = plot_family({"case 8": res.to_frame()}, "Case 8 under load F1", summaries={"case 8": res.summary})
    v2 = fig.axes[2]
    y0, y1 = v2.get_ylim()
    window = res["t"] >= 49.0
    assert y0 <= res["v2"][window].min() * 1e3 and y1 >= res["v2"][window].max() * 1e3
    assert not any("clipped" in t.get_text() for t in v2.texts)


def test_titles_follow_the_runs_drawn() -> None:
    assert short_list([1, 3, 4, 5, 6]) == "1, 3-6"
    assert short_list(["F1", "F2", "F3", "F4"]) == "F1-F4" and short_list(["F3", "F1"]) == "F1, F3"
    assert cases_title([(c, "F1") for c in (1, 3, 4, 5, 6)]) == "Cases 1, 3-6 under load F1"
    titles = figure_titles({(1, "F1"): None, (3, "F1"): None, (3, "F4"): None, (9, "F1"): None})
    assert titles["fig07_cases_1-6"].startswith("Cases 1, 3 (lambda > -1) under load F1")
    assert titles["fig08_cases_7-12"].startswith("Case 9 (lambda < -1) under load F1")
    assert titles["fig12_case3_loads"].startswith("Case 3 under loads F1, F4")
    assert "fig13_case8_loads" not in titles


def test_the_title_names_the_rig_and_lambda() -> None:
    from dathc.simulation.plot_run import _title_of

    base = {"erected": True, "overspeed_descent": False, "max_angle": 1.5}
    assert _title_of({**base, "system": "rig.toml", "lambda": -1.2474}).startswith("rig.toml, λ = -1.25: ")
    paper = _title_of({**base, "system": "case 3 under F1", "case": 3, "load": "F1", "lambda": 0.12})
    assert paper.startswith("case 3, load F1, λ = 0.12: ")  # a paper run by its case and load alone
    assert ", λ" not in _title_of({**base, "case": 5, "load": "F2"}) and _title_of(base) == _title_of(dict(base))
