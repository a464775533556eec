"""The entries of the Python API: simulate, check, assess, design, sweep, each a thin call of its engine.

Part of :mod:`dathc.api` (the module's docstring gives the rule for values).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from dathc.api.system import PathLike, System, as_system
from dathc.errors import ConfigError

if TYPE_CHECKING:
    import pandas as pd

    from dathc.assess.verdict import Assessment
    from dathc.design.screening import DesignVerdict, Screen
    from dathc.design.verify import Verification
    from dathc.model.constraint import CheckResult
    from dathc.model.nstage import NStageResult
    from dathc.simulation.result import SimulationResult

__all__ = ["Designs", "assess", "check", "design", "simulate", "sweep"]


def simulate(
    system: System | PathLike,
    *,
    rtol: Any = None,
    dt_out: Any = None,
    t_end: Any = None,
    max_wall_time: Any = None,
) -> SimulationResult:
    """Simulate a rig with its file's ``[solver]`` settings (Eqs. 10-35).

    Parameters
    ----------
    system : System or path
        The rig, or the path of its system file.
    rtol, dt_out, t_end : optional
        In place of the file's ``solver.rtol`` (a number), ``solver.dt_out`` and ``solver.t_end``
        (strings with a unit, ``t_end="65 s"``), read and checked as the file's keys are.
    max_wall_time : str, optional
        Give up after this much computing time, with its unit (``"2 min"``).

    Returns
    -------
    SimulationResult
        ``.to_frame()``, ``.to_xarray()``, ``.plot(ax=ax)``, ``.summary``, ``.events``.

    Raises
    ------
    ConfigError
        A bad system file or setting (one line naming the key).
    SimulationError
        The integration failed.
    """
    from dathc.io.config_keys import SOLVER
    from dathc.simulation.run import simulate as run
    from dathc.units import read_value

    budget = None if max_wall_time is None else read_value(max_wall_time, SOLVER["t_end"], "max_wall_time")
    rig = as_system(system)
    given = {"solver.rtol": rtol, "solver.dt_out": dt_out, "solver.t_end": t_end}
    override = {k: v for k, v in given.items() if v is not None}
    if override:
        rig = rig.with_(**override)
    s = rig.settings
    meta = {**rig.origin, "system": rig.name}  # as `dathc simulate` names its system file
    return run(rig.parameters, rtol=s.rtol, dt_out=s.dt_out, t_end=s.t_end, meta=meta, max_wall_time=budget)


def check(*diameters: Any) -> CheckResult | NStageResult:
    """Check a cylinder's 2N diameters (N = 2..6) against the overspeed-descent constraint.

    ``dathc.check("220 mm", "180 mm", "140 mm", "125 mm")``: four diameters give the paper's check
    (lambda < -1, Eq. 8; S1-S4, lambda by Eq. 9), six to twelve the N-stage check
    ``C1 < C2 < ... < CN`` (:func:`dathc.model.nstage.check_stages`, docs/constraint.md); one
    :class:`System` checks its own cylinder. As ``dathc check`` does.

    Parameters
    ----------
    *diameters : str or System
        d1 .. d2N, outer to inner (barrel bore, then each stage's outer diameter and bore, the last
        rod), each a string with its unit (``"220 mm"``, ``"0.22 m"``): a bare number is refused
        (the module's rule).

    Returns
    -------
    CheckResult or NStageResult
        For four diameters the paper's :class:`~dathc.model.constraint.CheckResult` (``.lam``,
        ``.areas``, ``.meets_constraint``, ``.reason``, ``.warnings``); for more the
        :class:`~dathc.model.nstage.NStageResult` (``.terms``, ``.meets_constraint``, ``.reason``).

    Raises
    ------
    ConfigError
        A count other than 4 to 12 even, or a value that is not a length with its unit (naming ``d1`` ...).
    DesignError
        Diameters that do not nest (d1 > d2 > ... > d2N > 0) or lie outside the diameters' range.
    """
    from dathc.io.config_keys import STAGE_LISTS
    from dathc.model.nstage import STAGES_MAX, STAGES_MIN, check_stages, diameter_names
    from dathc.units import read_value

    if len(diameters) == 1 and isinstance(diameters[0], System):
        d = [float(x) for x in diameters[0].parameters.cylinder.diameters]
    else:
        count = len(diameters)
        if count % 2 or not 2 * STAGES_MIN <= count <= 2 * STAGES_MAX:
            raise ConfigError(
                f"check: expected four diameters d1 d2 d3 d4, or 2N for N = {STAGES_MIN} to {STAGES_MAX} stages "
                f"(an even number from {2 * STAGES_MIN} to {2 * STAGES_MAX}), got {count}"
            )
        spec = STAGE_LISTS["diameters"].spec
        names = diameter_names(count // 2)
        d = [read_value(v, spec, name, check=False) for name, v in zip(names, diameters, strict=True)]
    result = check_stages(d)
    return result.paper if result.n_stages == 2 else result  # the paper's view of its two stages (Eq. 9)


def assess(
    system: System | PathLike,
    *,
    uncertainty: PathLike | None = None,
    samples: int | None = None,
    jobs: int | None = None,
) -> Assessment:
    """One safety verdict for a rig with its evidence, as ``dathc assess`` gives it (docs/assess.md).

    The constraint, the envelope criterion, the nominal simulation (the file's ``[solver]``) and a
    Monte Carlo over what is not known.

    Parameters
    ----------
    system : System or path
        The rig.
    uncertainty : path, optional
        An uncertainty file (``dathc init --uncertainty u.toml --rig rig.toml``); default: the
        default ranges around the rig.
    samples : int, optional
        Monte Carlo runs in place of the file's (default 64); 0: none.
    jobs : int, optional
        Local processes for the Monte Carlo (default: all cores).

    Returns
    -------
    Assessment
        ``.level`` (``"safe by design"``, ``"safe for this rig"``, ``"at risk"``, ``"runs away"``),
        ``.why``, ``.safe``, ``.constraint``, ``.envelope``, ``.nominal``, ``.monte_carlo``.

    Raises
    ------
    ConfigError
        A bad system or uncertainty file, ``samples`` below 0.
    """
    from dathc.assess.uncertainty import monte_carlo, read_uncertainty
    from dathc.assess.verdict import assess as verdict

    if jobs is not None and jobs < 1:
        raise ConfigError(f"jobs: {jobs} must be at least 1")
    rig = as_system(system)
    table = read_uncertainty(uncertainty, rig.loaded, samples, system=rig.raw)  # checked before any run
    res = simulate(rig)
    mc = monte_carlo(rig.raw, table, jobs=jobs) if table["samples"] > 0 else None
    return verdict(rig.parameters, res.summary, mc)


@dataclass(frozen=True)
class Designs:
    """What :func:`design` found.

    Attributes
    ----------
    screen : Screen
        Every candidate with every margin (``.to_frame()``).
    best : list of DesignVerdict
        The ``top`` feasible designs, best first by the objective (empty when none is feasible).
    closest : list of DesignVerdict
        When none is feasible, the ``top`` closest designs and the checks they fail.
    verified : list of Verification or None
        The full simulations of the first ``verify`` designs shown (None when not asked for).
    objective : str
        What they are ranked by.
    """

    screen: Screen
    best: list[DesignVerdict]
    closest: list[DesignVerdict]
    verified: list[Verification] | None
    objective: str

    def to_frame(self) -> pd.DataFrame:
        """Every candidate with every margin, as ``dathc design --out`` writes it."""
        return self.screen.to_frame()


def design(requirements: PathLike, *, objective: str | None = None, top: int | None = None, verify: int = 0) -> Designs:
    """The standard-diameter cylinders that meet a requirements file, best first (``dathc design``).

    Parameters
    ----------
    requirements : path
        A requirements file (``dathc init --design req.toml``).
    objective : str, optional
        What to rank by (default the file's ``objective.rank_by``; :data:`dathc.design.OBJECTIVES`).
    top : int, optional
        How many designs (default the file's ``objective.top``).
    verify : int
        Simulate the first ``verify`` designs shown on the requirements' rig (0: none).

    Raises
    ------
    ConfigError
        A bad requirements file, an unknown objective, ``top`` below 1 or ``verify`` below 0.
    """
    from dathc.design import OBJECTIVES, load_requirements, screen
    from dathc.design.verify import verify as simulate_designs

    req = load_requirements(os.fspath(requirements))
    rank_by = objective or req.objective.rank_by
    if rank_by not in OBJECTIVES:
        raise ConfigError(f"objective: {rank_by!r} is not an objective (choose from {', '.join(sorted(OBJECTIVES))})")
    k = req.objective.top if top is None else top
    if k < 1 or verify < 0:
        raise ConfigError(f"top: {k} must be at least 1" if k < 1 else f"verify: {verify} must not be negative")
    s = screen(req, near=k)
    best = [s.verdict(int(i)) for i in s.ranked(rank_by)[:k]]
    closest = [] if best else [s.verdict(int(i)) for i in s.closest(k)]
    verified = simulate_designs((best or closest)[:verify], req) if verify else None
    return Designs(s, best, closest, verified, rank_by)


def sweep(
    sweep_file: PathLike,
    out: PathLike,
    *,
    scheduler: str | None = None,
    jobs: int | None = None,
    allow_large: bool = False,
) -> pd.DataFrame:
    """Run a sweep file into the store ``out`` (resuming it) and return one row per run
    (``dathc sweep``; docs/sweep.md, :func:`dathc.sweep.run`).

    Parameters
    ----------
    sweep_file : path
        The sweep file (``dathc init --sweep sweep.toml``).
    out : path
        The store (a directory; a killed sweep resumes there).
    scheduler : str, optional
        None (local processes), ``"local:N"`` (a Dask LocalCluster) or ``"tcp://HOST:PORT"``.
    jobs : int, optional
        Local processes (default: all cores).
    allow_large : bool
        Run a sweep past the size budget.

    Returns
    -------
    pandas.DataFrame
        Its id, every factor in SI, the status and the verdict with its numbers.
    """
    from dathc.sweep import run

    return run(sweep_file, out, scheduler=scheduler, jobs=jobs, allow_large=allow_large)
