"""Figures of several runs and of the load: families of runs, stage against stage, load and angle.

Holds no physics: it only reads columns (Figs. 4, 7-13 and 17 of the paper). Imported through
:mod:`dathc.report.plotting`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from dathc.simulation.plot_common import (
    _check_path,
    _clip_marks,
    _col,
    _figure,
    _mark_onset,
    _retract_start,
    _shade_retraction,
    _wrap,
    frame_time,
    robust_limits,
    save_figure,
)
from dathc.simulation.verdict import headline

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes


def _style(summary: Mapping[str, Any] | None) -> tuple[str, str]:
    """Legend suffix and line style of a run: overspeed dashed, not erected dotted."""
    if summary is None:
        return "", "-"
    if summary.get("erected") is False:
        return " (not erected)", ":"
    if summary.get("overspeed_descent"):
        return " (OVERSPEED)", "--"
    return "", "-"


_Curve = tuple[NDArray[np.float64], NDArray[np.float64], Any]
"""One curve as :func:`dathc.simulation.plot_common._clip_marks` takes it: time [s], values, color."""


def _retraction_window(frames: Mapping[str, pd.DataFrame]) -> tuple[float, float] | None:
    """The time span [s] of the retraction: from just before the first retract command to the last
    run's end; None when no run has a retract command."""
    starts = [s for s in (_retract_start(f) for f in frames.values()) if s is not None]
    t_end = max((float(frame_time(f)[-1]) for f in frames.values()), default=1.0)
    if not starts:
        return None
    t0 = min(starts)
    return (t0 - 0.02 * (t_end - t0), t_end)


def _family_curves(
    axes: Sequence[Axes],
    frames: Mapping[str, pd.DataFrame],
    window: tuple[float, float] | None,
    summaries: Mapping[str, Mapping[str, Any]],
    colors: Mapping[str, Any],
) -> tuple[list[_Curve], list[NDArray[np.float64]]]:
    """Draw x2, x1 [mm] and v2 [mm/s] of every run into the three axes of :func:`plot_family`.

    Returns the v2 curves (for the clip marks) and the v2 samples inside ``window`` [mm/s] (for
    the robust range).
    """
    pooled = []
    curves: list[_Curve] = []
    for i, (label, f) in enumerate(frames.items()):
        suffix, ls = _style(summaries.get(label))
        color = colors.get(label, f"C{i % 10}")
        t = frame_time(f)
        v2 = _col(f, "v2") * 1e3
        kw: dict[str, Any] = {"label": label + suffix, "lw": 1.0, "ls": ls, "color": color}
        axes[0].plot(t, _col(f, "x2") * 1e3, **kw)
        axes[1].plot(t, _col(f, "x1") * 1e3, **kw)
        axes[2].plot(t, v2, **kw)
        inside = (t >= window[0]) & (t <= window[1]) if window else np.ones(t.size, dtype=bool)
        pooled.append(v2[inside])
        curves.append((t, v2, color))
    return curves, pooled


def _decorate_family(
    axes: Sequence[Axes],
    frames: Mapping[str, pd.DataFrame],
    window: tuple[float, float] | None,
    curves: Sequence[_Curve],
    pooled: Sequence[NDArray[np.float64]],
) -> None:
    """Labels, grids, the retraction window and shading, the v2 panel's robust range and clip
    marks, and the legend of :func:`plot_family`."""
    axes[0].set_ylabel("stage 2, x2 [mm]")
    axes[1].set_ylabel("stage 1, x1 [mm]")
    axes[2].set_ylabel("stage 2, v2 [mm/s]")
    for a in axes:
        a.set_xlabel("time [s]")
        a.grid(True, lw=0.3)
    axes[1].tick_params(labelbottom=False)
    axes[1].set_xlabel("")
    if window is not None:
        axes[1].set_xlim(*window)
        axes[1].set_title("the retraction: stage 1", fontsize=8, loc="left")
        axes[2].set_title("the retraction: stage-2 velocity (robust range)", fontsize=8, loc="left")
    first = next(iter(frames.values()), None)
    if first is not None:
        _shade_retraction(axes[0], first)
        if window is None:  # the lower panels show the whole run
            _shade_retraction(axes[1], first)
            _shade_retraction(axes[2], first)
    if pooled:
        axes[2].axhline(0.0, color="k", lw=0.5)
        axes[2].set_ylim(*robust_limits(pooled))
        _clip_marks(axes[2], curves, "mm/s")
    if frames:
        axes[0].legend(loc="best", fontsize=7, ncol=2)


def plot_family(
    frames: Mapping[str, pd.DataFrame],
    title: str,
    path: str | Path | None = None,
    summaries: Mapping[str, Mapping[str, Any]] | None = None,
    colors: Mapping[str, Any] | None = None,
) -> Figure:
    """Several runs on shared axes (Figs. 7-13): stage 2 over the whole run, stage 1 and the stage-2
    velocity over the retraction.

    Panels: the stage-2 displacement x2 [mm] over the whole run (grey: the retract command); the
    stage-1 displacement x1 [mm] over the retraction, where the mechanism shows (stage 1 moving out
    against the retract command); the stage-2 velocity v2 [mm/s] over the retraction, its y-range
    set by the 2.5th and 97.5th percentiles of the curves there, the clipped excursions marked by
    triangles and a note of their extremes.

    Parameters
    ----------
    frames : mapping of label to DataFrame
        One time series per curve (time as the index ``"t"`` or as a column).
    title : str
        Figure title.
    path : str or Path, optional
        File to write: PNG, SVG or PDF after its suffix.
    summaries : mapping of label to summary, optional
        Each run's summary: an overspeed run is dashed and labelled "(OVERSPEED)", a run whose beam
        never reached the top is dotted and labelled "(not erected)".
    colors : mapping of label to color, optional
        A fixed color per curve (so that case 3 keeps its color whichever cases are drawn);
        default the color cycle in the order of ``frames``.
    """
    p = _check_path(path)
    fig = _figure(3, height=2.5, sharex=False, fixed=True)[0]
    axes = fig.axes
    axes[2].sharex(axes[1])
    window = _retraction_window(frames)
    curves, pooled = _family_curves(axes, frames, window, summaries or {}, colors or {})
    _decorate_family(axes, frames, window, curves, pooled)
    fig.suptitle(
        _wrap(f"{title}\n(grey: retract command; dashed: overspeed descent; dotted: not erected)", 110), fontsize=10
    )
    if p is not None:
        save_figure(fig, p)
    return fig


def plot_stages(frame: pd.DataFrame, summary: Mapping[str, Any], title: str, path: str | Path | None = None) -> Figure:
    """Stage 1 against stage 2: displacements and velocities of one run (Fig. 17).

    The velocity panel's y-range is set by the 2.5th and 97.5th percentiles of its curves; clipped
    excursions are marked by triangles and a note of their extremes.
    """
    p = _check_path(path)
    fig, axes = _figure(2, height=2.8, fixed=True)
    t = frame_time(frame)
    x1, x2, v1, v2 = (_col(frame, n) for n in ("x1", "x2", "v1", "v2"))
    axes[0].plot(t, x1 * 1e3, label="stage 1, x1")
    axes[0].plot(t, (x2 - x1) * 1e3, label="stage 2 relative to stage 1, x2 - x1")
    rel = (v2 - v1) * 1e3
    axes[1].plot(t, v1 * 1e3, label="stage 1, v1", color="C0")
    axes[1].plot(t, rel, label="stage 2 relative, v2 - v1", color="C1")
    axes[0].set_ylabel("displacement [mm]")
    axes[1].set_ylabel("velocity [mm/s]")
    axes[1].set_xlabel("time [s]")
    for a in axes:
        _shade_retraction(a, frame)
        _mark_onset(a, summary)
        a.grid(True, lw=0.3)
        a.legend(loc="upper left", fontsize=7)
    axes[1].axhline(0.0, color="k", lw=0.5)
    axes[1].set_ylim(*robust_limits([v1 * 1e3, rel]))
    _clip_marks(axes[1], [(t, v1 * 1e3, "C0"), (t, rel, "C1")], "mm/s")
    fig.suptitle(_wrap(f"{title}: {headline(summary)}"), fontsize=10)
    if p is not None:
        save_figure(fig, p)
    return fig


def plot_load_angle(
    curves: Mapping[str, tuple[Sequence[float], Sequence[float]]], path: str | Path | None = None
) -> Figure:
    """The load F against the beam angle (Fig. 4): ``curves[label] = (phi [rad], F [N])``."""
    out = _check_path(path)
    fig, axes = _figure(1, height=3.4)
    ax = axes[0]
    for label, (phi, F) in curves.items():
        ax.plot(np.degrees(np.asarray(phi)), np.asarray(F) / 1e3, label=label)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlabel("beam angle phi [deg]")
    ax.set_ylabel("load F [kN] (positive compresses the cylinder)")
    ax.set_xlim(0, 90 if not curves else max(90.0, max(math.degrees(float(max(p))) for p, _ in curves.values())))
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.suptitle("Static load F against the beam angle (cf. Fig. 4); F < 0 pulls the cylinder", fontsize=10)
    if out is not None:
        save_figure(fig, out)
    return fig
