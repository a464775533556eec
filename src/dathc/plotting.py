"""Figures of simulated runs (matplotlib). Holds no physics: it only reads columns.

Every axis is labelled with its quantity and its engineering unit (mm, mm/s, MPa, deg, kN); the
time series themselves are SI (see :data:`dathc.result.COLUMNS`).

The figures are :class:`matplotlib.figure.Figure` objects built directly, never through pyplot, and
this module never selects a backend: a notebook's inline figures and a user's GUI keep working.
``Figure.savefig`` writes PNG, SVG or PDF without pyplot.

Every function takes a frame in either shape: time as a column ``"t"``, or time as the index named
``"t"`` (what :meth:`dathc.result.SimulationResult.to_frame` returns).
"""

from __future__ import annotations

import io
import math
import textwrap
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from .explain import headline

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes

FORMATS: tuple[str, ...] = ("png", "svg", "pdf")
"""File formats a figure can be written in, chosen by the file's suffix."""

PANELS: tuple[str, ...] = ("displacement", "velocity", "pressure", "angle", "margin")
"""The panels of :func:`plot_run`, in their default order."""

_DPI = 110


class NotebookFigure(Figure):
    """A pyplot-free :class:`~matplotlib.figure.Figure` that shows itself in Jupyter.

    A figure built without pyplot has no display hook unless the inline backend happens to be
    loaded; ``_repr_png_`` gives IPython the picture either way (where the inline backend is
    active, its own hook takes precedence).
    """

    def _repr_png_(self) -> bytes:
        buf = io.BytesIO()
        self.savefig(buf, format="png", dpi=_DPI)
        return buf.getvalue()


# --------------------------------------------------------------------------- frames


def frame_time(frame: pd.DataFrame) -> NDArray[np.float64]:
    """The time [s] of a frame: its index if the index is named ``"t"``, else its column ``"t"``.

    Raises
    ------
    KeyError
        When the frame has neither.
    """
    if frame.index.name == "t":
        return np.asarray(frame.index, dtype=float)
    if "t" in frame.columns:
        return np.asarray(frame["t"], dtype=float)
    raise KeyError("the frame has no time: neither an index named 't' nor a column 't'")


def _col(frame: pd.DataFrame, name: str) -> NDArray[np.float64]:
    return np.asarray(frame[name], dtype=float)


def _retract_start(frame: pd.DataFrame) -> float | None:
    """Time [s] of the first negative (retract) command, None when there is none."""
    if "u" not in frame.columns:
        return None
    t, u = frame_time(frame), _col(frame, "u")
    r = np.flatnonzero(u < 0)
    return float(t[r[0]]) if r.size else None


# --------------------------------------------------------------------------- figures and files


def _check_path(path: str | Path | None) -> Path | None:
    """The path as a Path, or a one-line ValueError when its suffix is not one of :data:`FORMATS`."""
    if path is None:
        return None
    p = Path(path)
    fmt = p.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        allowed = ", ".join(f".{f}" for f in FORMATS)
        raise ValueError(f"path: {p} must end in one of {allowed}")
    return p


def _figure(
    nrows: int, height: float = 2.2, width: float = 8.0, sharex: bool = True, fixed: bool = False
) -> tuple[Figure, list[Axes]]:
    """A new pyplot-free Figure with ``nrows`` stacked axes.

    ``fixed`` sets the margins once (inches, for two title lines and axis labels) instead of the
    constrained layout, which measures every label and takes a third of the drawing time; the
    report's figures use it.
    """
    total = height * nrows + 0.6
    fig = NotebookFigure(figsize=(width, total), layout=None if fixed else "constrained")
    if fixed:
        fig.subplots_adjust(
            left=0.85 / width, right=1 - 0.2 / width, top=1 - 0.75 / total, bottom=0.5 / total, hspace=0.42
        )
    axes = fig.subplots(nrows, 1, sharex=sharex, squeeze=False)
    return fig, [cast("Axes", a) for a in axes[:, 0]]


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` to ``path`` atomically, as PNG, SVG or PDF after the suffix.

    Raises
    ------
    ValueError
        When the suffix is not ``.png``, ``.svg`` or ``.pdf``.
    """
    from .rundir import atomic_write

    p = _check_path(path)
    assert p is not None
    fmt = p.suffix.lower().lstrip(".")
    atomic_write(p, lambda tmp: fig.savefig(tmp, format=fmt, dpi=_DPI))
    return p


def _root(ax: Axes) -> Figure:
    """The top-level Figure holding ``ax`` (through a SubFigure if need be)."""
    f: Any = ax.figure
    return cast("Figure", getattr(f, "figure", f) or f)


def _title_of(summary: Mapping[str, Any]) -> str:
    who = ""
    if summary.get("case") is not None:
        who = f"case {summary['case']}, load {summary.get('load', '?')}: "
    return who + headline(summary)


def _wrap(text: str, width: int = 105) -> str:
    """Wrap each line of ``text`` to ``width`` characters (a long headline fits a figure title)."""
    return "\n".join("\n".join(textwrap.wrap(line, width)) or line for line in text.split("\n"))


# --------------------------------------------------------------------------- shared decorations


def _shade_retraction(ax: Axes, frame: pd.DataFrame) -> None:
    t0 = _retract_start(frame)
    if t0 is not None:
        ax.axvspan(t0, float(frame_time(frame)[-1]), color="0.93", zorder=0, lw=0)


def _mark_onset(ax: Axes, summary: Mapping[str, Any]) -> None:
    onset = summary.get("onset_time")
    if isinstance(onset, int | float):
        ax.axvline(float(onset), color="tab:red", lw=0.8, ls="--")


def _nice_below(x: float) -> float:
    """The largest 1, 2 or 5 times a power of ten not above ``x`` (> 0)."""
    e = math.floor(math.log10(x))
    for m in (5.0, 2.0, 1.0):
        if m * 10.0**e <= x:
            return m * 10.0**e
    return 10.0**e


def robust_limits(
    values: Iterable[NDArray[np.float64]],
    q: float = 2.5,
    include: Sequence[float] = (0.0,),
    pad: float = 0.15,
    clip_ratio: float = 2.0,
) -> tuple[float, float]:
    """A y-range that shows the bulk of the curves and clips the rare excursions.

    The range runs from the ``q``-th to the ``100 - q``-th percentile of the pooled samples, widened
    to hold ``include`` and padded; when the curves' full range is at most ``clip_ratio`` times
    that span, nothing is clipped and the full range is returned.

    Parameters
    ----------
    values : iterable of ndarray
        The curves' samples (any unit), pooled.
    q : float
        Percentile [%] cut at each end.
    include : sequence of float
        Values the range always contains (the zero line).
    pad : float
        Margin added on each side, as a fraction of the span [-].
    clip_ratio : float
        Clip only excursions that would stretch the axis more than this factor [-].

    Returns
    -------
    (float, float)
        Lower and upper limit, in the unit of ``values``.
    """
    pooled = np.concatenate([np.asarray(v, dtype=float).ravel() for v in values] or [np.zeros(1)])
    pooled = pooled[np.isfinite(pooled)]
    if pooled.size == 0:
        return -1.0, 1.0
    lo, hi = (float(v) for v in np.percentile(pooled, [q, 100.0 - q]))
    lo, hi = min([lo, *include]), max([hi, *include])
    span = hi - lo
    if span <= 0:
        span = max(abs(hi), 1.0)
    lo, hi = lo - pad * span, hi + pad * span
    vmin, vmax = min([float(pooled.min()), *include]), max([float(pooled.max()), *include])
    full = vmax - vmin
    if full <= clip_ratio * (hi - lo):  # no excursion worth clipping: show everything
        margin = 0.05 * (full or 1.0)
        return vmin - margin, vmax + margin
    return lo, hi


def _clip_marks(ax: Axes, curves: Sequence[tuple[NDArray[np.float64], NDArray[np.float64], Any]], unit: str) -> bool:
    """Mark where curves leave the axes' y-range: a triangle at the edge per excursion, and a note.

    Returns True when anything was clipped.
    """
    lo, hi = ax.get_ylim()
    x0, x1 = ax.get_xlim()
    vmin, vmax = math.inf, -math.inf
    for t, y, color in curves:
        inside_x = (t >= min(x0, x1)) & (t <= max(x0, x1))
        for side, mask, marker in ((hi, (y > hi) & inside_x, "^"), (lo, (y < lo) & inside_x, "v")):
            if not mask.any():
                continue
            idx = np.flatnonzero(mask)
            runs = np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)
            tt = [float(t[r[np.argmax(np.abs(y[r]))]]) for r in runs]
            ax.plot(tt, [side] * len(tt), ls="none", marker=marker, ms=4, color=color, clip_on=False, zorder=5)
            vmin, vmax = min(vmin, float(y[idx].min())), max(vmax, float(y[idx].max()))
    if vmin == math.inf:
        return False
    parts = []
    if vmin < lo:
        parts.append(f"down to {vmin:.0f}")
    if vmax > hi:
        parts.append(f"up to {vmax:.0f}")
    ax.text(
        0.995,
        0.03,
        f"clipped (triangles): {' and '.join(parts)} {unit}",
        transform=ax.transAxes,
        ha="right",
        va="bottom",
        fontsize=7,
        bbox={"facecolor": "white", "edgecolor": "0.7", "lw": 0.5, "pad": 1.5},
    )
    return True


# --------------------------------------------------------------------------- one run


def _panel_displacement(ax: Axes, frame: pd.DataFrame, t: NDArray[np.float64], summary: Mapping[str, Any]) -> None:
    ax.plot(t, _col(frame, "x1") * 1e3, label="stage 1, x1")
    ax.plot(t, _col(frame, "x2") * 1e3, label="stage 2, x2")
    ax.set_ylabel("displacement [mm]")


def _panel_velocity(ax: Axes, frame: pd.DataFrame, t: NDArray[np.float64], summary: Mapping[str, Any]) -> None:
    ax.plot(t, _col(frame, "v1") * 1e3, label="stage 1, v1")
    ax.plot(t, _col(frame, "v2") * 1e3, label="stage 2, v2")
    ax.set_ylabel("velocity [mm/s]")


def _panel_pressure(ax: Axes, frame: pd.DataFrame, t: NDArray[np.float64], summary: Mapping[str, Any]) -> None:
    for name, label in (("p_supply", "supply"), ("p1", "cap side p1"), ("p2", "rod side p2")):
        if name in frame.columns:
            ax.plot(t, _col(frame, name) / 1e6, label=label, lw=0.9)
    relief = summary.get("relief_pressure")
    if isinstance(relief, int | float) and math.isfinite(relief):
        ax.axhline(float(relief) / 1e6, color="k", ls="--", lw=0.8, label="relief setting")
    ax.set_ylabel("pressure [MPa]")


def _panel_angle(ax: Axes, frame: pd.DataFrame, t: NDArray[np.float64], summary: Mapping[str, Any]) -> None:
    ax.plot(t, np.degrees(_col(frame, "phi")), color="tab:green", label="beam angle")
    ax.set_ylabel("beam angle [deg]")


def _panel_margin(ax: Axes, frame: pd.DataFrame, t: NDArray[np.float64], summary: Mapping[str, Any]) -> None:
    """Margin of inequality (4) on a symmetric-log axis: the small sign changes and the MN impacts both show."""
    from matplotlib.ticker import FuncFormatter

    m = _col(frame, "margin4") / 1e3  # kN
    finite = np.abs(m[np.isfinite(m)])
    scale = float(np.percentile(finite, 90)) if finite.size else 0.0
    lin = _nice_below(0.01 * scale) if scale > 0 else 1.0
    ax.plot(t, m, color="tab:purple", label="margin of inequality (4)")
    if np.any(m < 0):
        ax.fill_between(t, m, 0.0, where=m < 0, color="tab:red", alpha=0.35, lw=0, label="margin < 0")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_yscale("symlog", linthresh=lin, linscale=1.0)
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _pos: f"{v:g}"))
    ax.set_ylabel(f"margin (4) [kN]\nsymlog, linear within ±{lin:g}", fontsize=9)


_DRAW = {
    "displacement": _panel_displacement,
    "velocity": _panel_velocity,
    "pressure": _panel_pressure,
    "angle": _panel_angle,
    "margin": _panel_margin,
}


def _panel_names(panels: str | Sequence[str] | None) -> tuple[str, ...]:
    names = PANELS if panels is None else ((panels,) if isinstance(panels, str) else tuple(panels))
    bad = [p for p in names if p not in _DRAW]
    if bad or not names:
        raise ValueError(f"panels: {bad[0] if bad else 'none'!r} is not a panel (choose from {', '.join(PANELS)})")
    return names


def _axes_list(ax: Any) -> list[Axes]:
    from matplotlib.axes import Axes as _Axes

    if isinstance(ax, _Axes):
        return [ax]
    axes = list(np.asarray(ax, dtype=object).ravel())
    if not axes or not all(isinstance(a, _Axes) for a in axes):
        raise ValueError("ax: expected a matplotlib Axes or a sequence of Axes")
    return cast("list[Axes]", axes)


def plot_run(
    frame: pd.DataFrame,
    summary: Mapping[str, Any],
    path: str | Path | None = None,
    *,
    panels: str | Sequence[str] | None = None,
    ax: Axes | Sequence[Axes] | None = None,
    fig: Figure | None = None,
) -> Figure:
    """Positions, speeds, pressures, beam angle and margin of inequality (4) of one run.

    Parameters
    ----------
    frame : DataFrame
        The time series (SI columns of :data:`dathc.result.COLUMNS`), time as the index ``"t"`` or
        as a column ``"t"``.
    summary : mapping
        The run's summary (verdict, onset time, case and load if known, ``relief_pressure`` [Pa]
        if known: drawn as a dashed line on the pressure panel).
    path : str or Path, optional
        File to write (atomically): PNG, SVG or PDF after its suffix.
    panels : str or sequence of str, optional
        Which panels, in order, from :data:`PANELS` (default all five).
    ax : Axes or sequence of Axes, optional
        Draw into these axes, one per panel (a single Axes takes a single panel); the caller's
        figure keeps its title.
    fig : Figure, optional
        An empty figure to draw the panels into (e.g. ``plt.figure()`` in a notebook).

    Returns
    -------
    Figure
        The figure drawn into.

    Raises
    ------
    ValueError
        An unknown panel, axes that do not match the panels, both ``ax`` and ``fig``, a figure that
        already holds axes, or a path that does not end in ``.png``, ``.svg`` or ``.pdf``.
    """
    p = _check_path(path)
    names = _panel_names(panels)
    if ax is not None and fig is not None:
        raise ValueError("ax, fig: give one of them, not both")
    own_title = True
    if ax is not None:
        axes = _axes_list(ax)
        if len(axes) != len(names):
            raise ValueError(
                f"ax: {len(axes)} axes for {len(names)} panels; pass panels= naming {len(axes)} of {', '.join(PANELS)}"
            )
        figure = _root(axes[0])
        own_title = False
    elif fig is not None:
        if fig.axes:
            raise ValueError("fig: the figure already holds axes; pass them as ax= instead")
        grid = fig.subplots(len(names), 1, sharex=True, squeeze=False)
        axes = [cast("Axes", a) for a in grid[:, 0]]
        figure = fig
    else:
        figure, axes = _figure(len(names))
    t = frame_time(frame)
    for name, a in zip(names, axes, strict=True):
        _DRAW[name](a, frame, t, summary)
        _shade_retraction(a, frame)
        _mark_onset(a, summary)
        a.grid(True, lw=0.3)
        a.legend(loc="best", fontsize=7)
    axes[-1].set_xlabel("time [s]")
    if own_title:
        figure.suptitle(_wrap(f"{_title_of(summary)} (grey: retract command)"), fontsize=10)
    if p is not None:
        save_figure(figure, p)
    return figure


# --------------------------------------------------------------------------- several runs


def _style(summary: Mapping[str, Any] | None) -> tuple[str, str]:
    """Legend suffix and line style of a run: overspeed dashed, not erected dotted."""
    if summary is None:
        return "", "-"
    if summary.get("erected") is False:
        return " (not erected)", ":"
    if summary.get("overspeed_descent"):
        return " (OVERSPEED)", "--"
    return "", "-"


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
    starts = [s for s in (_retract_start(f) for f in frames.values()) if s is not None]
    t_end = max((float(frame_time(f)[-1]) for f in frames.values()), default=1.0)
    window: tuple[float, float] | None = None
    if starts:
        t0 = min(starts)
        window = (t0 - 0.02 * (t_end - t0), t_end)
    pooled = []
    curves: list[tuple[NDArray[np.float64], NDArray[np.float64], Any]] = []
    for i, (label, f) in enumerate(frames.items()):
        suffix, ls = _style((summaries or {}).get(label))
        color = (colors or {}).get(label, f"C{i % 10}")
        t = frame_time(f)
        v2 = _col(f, "v2") * 1e3
        kw: dict[str, Any] = {"label": label + suffix, "lw": 1.0, "ls": ls, "color": color}
        axes[0].plot(t, _col(f, "x2") * 1e3, **kw)
        axes[1].plot(t, _col(f, "x1") * 1e3, **kw)
        axes[2].plot(t, v2, **kw)
        inside = (t >= window[0]) & (t <= window[1]) if window else np.ones(t.size, dtype=bool)
        pooled.append(v2[inside])
        curves.append((t, v2, color))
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
