"""Figures of simulated runs (matplotlib). Holds no physics: it only reads columns.

Every axis is labelled with its quantity and its engineering unit (mm, mm/s, MPa, deg, kN); the
time series themselves are SI (see :data:`dathc.simulation.result.COLUMNS`).

The figures are :class:`matplotlib.figure.Figure` objects built directly, never through pyplot, and
this module never selects a backend: a notebook's inline figures and a user's GUI keep working.
``Figure.savefig`` writes PNG, SVG or PDF without pyplot.

Every function takes a frame in either shape: time as a column ``"t"``, or time as the index named
``"t"`` (what :meth:`dathc.simulation.result.SimulationResult.to_frame` returns).

This module is the public face of the figures; they are drawn in three modules by concern:
:mod:`dathc.simulation.plot_common` (figure creation, files, time, shared decorations),
:mod:`dathc.simulation.plot_run` (one run's figure) and :mod:`dathc.report.plot_study` (families of runs, stage
against stage, load against angle); :mod:`dathc.report.plot_stability` draws a run's damping ratio against
the beam angle.
"""

from __future__ import annotations

from dathc.report.plot_stability import plot_stability
from dathc.report.plot_study import plot_family, plot_load_angle, plot_stages
from dathc.simulation.plot_common import FORMATS, NotebookFigure, frame_time, robust_limits, save_figure
from dathc.simulation.plot_run import PANELS, plot_run

__all__ = [
    "FORMATS",
    "PANELS",
    "NotebookFigure",
    "frame_time",
    "plot_family",
    "plot_load_angle",
    "plot_run",
    "plot_stability",
    "plot_stages",
    "robust_limits",
    "save_figure",
]
