"""Simulation: :func:`simulate` (settings, integration, events), the overspeed-descent detector and
the result object with its figure. Uses :mod:`dathc.model` and :mod:`dathc.solvers`."""

from dathc.simulation.result import Event, SimulationResult
from dathc.simulation.run import simulate

__all__ = ["Event", "SimulationResult", "simulate"]
