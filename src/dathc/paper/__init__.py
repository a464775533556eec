"""The paper's study (§4.1): Table 3's twelve designs under Table 4's four loads.

One parameter set for all 48 runs: every value not in Tables 1-4 takes its documented default
(``docs/parameters.md``).
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from dathc.model.components.beam import BeamParameters
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.components.supply import SupplyParameters
from dathc.model.system import CommandProfile, SystemParameters
from dathc.model.tables import LOAD_NAMES, THREE_STAGE, case, cases, load_geometry
from dathc.simulation.result import SimulationResult
from dathc.simulation.run import simulate


def system(case_number: int, load: str) -> SystemParameters:
    """The paper's rig with Table 3's design ``case_number`` and Table 4's load ``load``."""
    c = case(case_number)
    return SystemParameters(
        cylinder=CylinderParameters.two_stage(c.d1, c.d2, c.d3, c.d4),
        beam=BeamParameters(**load_geometry(load)),
    )


def run(case_number: int, load: str, *, rtol: float | None = None, t_end: float | None = None) -> SimulationResult:
    """Simulate Table 3's case ``case_number`` (1-12) under load ``"F1"``-``"F4"``."""
    sp = system(case_number, load)
    res = simulate(sp, rtol=rtol, t_end=t_end, meta={"case": case_number, "load": load})
    res.summary = {"case": case_number, "load": load, **res.summary}
    return res


def simulate_design(
    d1: float, d2: float, d3: float, d4: float, beam: BeamParameters, *, relief_pressure: float | None = None
) -> SimulationResult:
    """Simulate any design [m] on the paper's rig with the given beam and relief pressure [Pa].

    Everything else is the paper's rig (strokes, pump, command). ``dathc design --verify`` does not
    use this: it simulates the rig its requirements describe (:func:`dathc.design.verify.rig`).
    """
    supply = SupplyParameters() if relief_pressure is None else SupplyParameters(p_k3=relief_pressure)
    sp = SystemParameters(cylinder=CylinderParameters.two_stage(d1, d2, d3, d4), beam=beam, supply=supply)
    return simulate(sp)


def three_stage_system(diameters: tuple[float, ...] | None = None) -> SystemParameters:
    """The three-stage verification rig (:data:`dathc.model.tables.THREE_STAGE`), optionally with
    other diameters [m] (six, outer to inner); everything else is the paper's rig."""
    rig = THREE_STAGE
    times, values = rig.command()
    return SystemParameters(
        cylinder=CylinderParameters(diameters=diameters or rig.diameters, strokes=rig.strokes, masses=rig.masses),
        beam=BeamParameters(**rig.beam_geometry()),
        command=CommandProfile(times=times, values=values),
    )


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
    n = jobs or os.cpu_count() or 1
    if n <= 1:
        return [_job(a) for a in todo]
    from dathc.children import kill_workers, pool_args, signals_held, worker_init

    # the workers leave Ctrl-C to this process, which stops them, and die with it (kill -9 included)
    ex = ProcessPoolExecutor(max_workers=n, initializer=worker_init, initargs=pool_args())
    try:
        with signals_held():  # the workers are forked here; a Ctrl-C meanwhile is raised after
            futures = [ex.submit(_job, a) for a in todo]
        return [f.result() for f in futures]
    except BaseException:
        kill_workers(ex)
        raise
    finally:
        with signals_held():
            ex.shutdown(wait=True, cancel_futures=True)


def summary_row(res: SimulationResult) -> dict[str, Any]:
    """The summary without bulky fields."""
    return {k: v for k, v in res.summary.items() if k != "intervals"}
