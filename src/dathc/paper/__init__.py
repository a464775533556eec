"""The paper's study (§4.1): Table 3's twelve designs under Table 4's four loads.

One parameter set for all 48 runs: every value not in Tables 1-4 takes its documented default
(``docs/parameters.md``). The rigs are built by :mod:`dathc.model.rigs`, the runs go through the one
batch engine (:mod:`dathc.batch`); :mod:`dathc.paper.reproduce` is the resumable study of
``dathc reproduce``.
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any

from dathc.batch import pool_map
from dathc.model.components.beam import BeamParameters
from dathc.model.components.supply import SupplyParameters
from dathc.model.rigs import paper_rig, paper_system, three_stage_rig
from dathc.model.system import SystemParameters
from dathc.model.tables import LOAD_NAMES, cases
from dathc.simulation.result import SimulationResult
from dathc.simulation.run import simulate


def system(case_number: int, load: str) -> SystemParameters:
    """The paper's rig with Table 3's design ``case_number`` and Table 4's load ``load``
    (:func:`dathc.model.rigs.paper_system`)."""
    return paper_system(case_number, load)


def run(case_number: int, load: str, *, rtol: float | None = None, t_end: float | None = None) -> SimulationResult:
    """Simulate Table 3's case ``case_number`` (1-12) under load ``"F1"``-``"F4"``."""
    sp = system(case_number, load)
    return simulate(sp, rtol=rtol, t_end=t_end, meta={"case": case_number, "load": load})  # case, load: in its summary


def simulate_design(
    d1: float, d2: float, d3: float, d4: float, beam: BeamParameters, *, relief_pressure: float | None = None
) -> SimulationResult:
    """Simulate any design [m] on the paper's rig with the given beam and relief pressure [Pa].

    Everything else is the paper's rig (strokes, pump, command). ``dathc design --verify`` does not
    use this: it simulates the rig its requirements describe (:func:`dathc.design.verify.rig`).
    """
    supply = SupplyParameters() if relief_pressure is None else SupplyParameters(p_k3=relief_pressure)
    return simulate(replace(paper_rig((d1, d2, d3, d4), "F1"), beam=beam, supply=supply))


def three_stage_system(diameters: tuple[float, ...] | None = None) -> SystemParameters:
    """The three-stage verification rig (:data:`dathc.model.tables.THREE_STAGE`), optionally with
    other diameters [m] (six, outer to inner); everything else is the paper's rig
    (:func:`dathc.model.rigs.three_stage_rig`)."""
    return three_stage_rig(diameters)


def _job(args: tuple[int, str, float | None, float | None]) -> SimulationResult:
    return run(args[0], args[1], rtol=args[2], t_end=args[3])


def study(
    jobs: int | None = None,
    *,
    cases_: list[int] | None = None,
    loads: list[str] | None = None,
    rtol: float | None = None,
    t_end: float | None = None,
) -> list[SimulationResult]:
    """All 48 runs (or a subset), in parallel over ``jobs`` processes (default: all cores)."""
    todo = [(c, ld, rtol, t_end) for c in (cases_ or sorted(cases())) for ld in (loads or list(LOAD_NAMES))]
    # the one executor: the workers leave Ctrl-C to this process, which stops them, and die with it
    return pool_map(_job, [(a,) for a in todo], jobs or os.cpu_count() or 1)


def summary_row(res: SimulationResult) -> dict[str, Any]:
    """The summary without bulky fields."""
    return {k: v for k, v in res.summary.items() if k != "intervals"}
