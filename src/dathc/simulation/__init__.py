"""Simulation: :func:`simulate` (settings, integration, events), the overspeed-descent detector and
the result object with its figure. Uses :mod:`dathc.model` and :mod:`dathc.solvers`.

The names load on first use, so that reading a run (``dathc plot``, ``dathc explain``) never loads the
compiled model or the solver.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from dathc.simulation.result import Event, SimulationResult
    from dathc.simulation.run import simulate

__all__ = ["Event", "SimulationResult", "simulate"]

_LAZY = {"Event": "result", "SimulationResult": "result", "simulate": "run"}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        from importlib import import_module

        value = getattr(import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
