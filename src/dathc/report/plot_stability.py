"""The stability figure: the least-damped mode's damping ratio and frequency against the beam angle.

Reads a run's summary only (its ``stability`` points and ``oscillations``,
:mod:`dathc.simulation.stability`, :mod:`dathc.simulation.oscillation`); holds no physics and never
selects a matplotlib backend. Raising and lowering are drawn in their own colours; a negative damping
ratio (a self-excited mode) lies below the zero line, and the angles over which the run oscillated
are shaded.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from dathc.simulation.plot_common import _check_path, _figure, save_figure

COLORS = {"raising": "tab:blue", "lowering": "tab:orange"}
"""Line colour of each phase."""


def plot_stability(summary: Mapping[str, Any], path: str | Path | None = None, *, title: str = "") -> Figure:
    """Damping ratio [-] (top) and frequency [Hz] (bottom) of the least-damped mode against the beam
    angle [deg], raising and lowering.

    Parameters
    ----------
    summary : mapping
        A run's summary (``summary.json`` or :attr:`dathc.simulation.result.SimulationResult.summary`).
    path : str or Path, optional
        File to write: PNG, SVG or PDF after its suffix.
    title : str
        The figure's title (default none).

    Returns
    -------
    Figure
        A pyplot-free figure.
    """
    out = _check_path(path)
    fig, (ax_z, ax_f) = _figure(2, height=2.4, width=7.0)
    points = list(summary.get("stability") or [])
    for o in summary.get("oscillations") or []:
        lo, hi = sorted((math.degrees(o["phi_start"]), math.degrees(o["phi_end"])))
        ax_z.axvspan(lo, hi, color=COLORS.get(o["phase"], "0.5"), alpha=0.12, lw=0)
    for phase, color in COLORS.items():
        mine = sorted((p for p in points if p["phase"] == phase), key=lambda p: p["phi"])
        if not mine:
            continue
        deg = [math.degrees(p["phi"]) for p in mine]
        ax_z.plot(deg, [p["damping"] for p in mine], "o-", ms=3, lw=1.2, color=color, label=phase)
        ax_f.plot(deg, [p["frequency"] for p in mine], "o-", ms=3, lw=1.2, color=color, label=phase)
    ax_z.axhline(0.0, color="0.3", lw=0.8)
    ax_z.set_ylabel("damping ratio [-]")
    ax_f.set_ylabel("frequency [Hz]")
    ax_f.set_xlabel("beam angle [deg]")
    for ax in (ax_z, ax_f):
        ax.grid(True, lw=0.3)
    if points:
        ax_z.legend(loc="best", fontsize="small")
    else:
        ax_z.text(0.5, 0.5, "no stability points in this summary", ha="center", va="center", transform=ax_z.transAxes)
    if title:
        fig.suptitle(title, fontsize="medium")
    if out is not None:
        save_figure(fig, out)
    return fig
