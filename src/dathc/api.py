"""The Python API: a rig from its system file, one value changed by its key, simulated, checked and assessed.

Everything here is a thin entry to the engines the commands use (the system file's reader
:mod:`dathc.io.config`, the simulation :func:`dathc.simulation.run.simulate`, the N-stage check
:func:`dathc.model.nstage.check_stages`, the assessment :mod:`dathc.assess`, the design screen
:mod:`dathc.design`, the sweep engine :mod:`dathc.sweep`), with the values of a system file.

Values: one rule, the system file's
-----------------------------------
Every value given to this API is read as a system file reads it (:func:`dathc.units.read_value`):
a string with its unit, ``"110 mm"``, ``"21 MPa"``, ``"65 s"``. A bare number -- ``220`` or
``"220"`` -- is refused for any quantity with a dimension, with the system file's one-line message
(``d1: give a unit, for example "220 mm"``); only dimensionless values (``solver.rtol``,
``counterbalance.kappa``, ``fluid.eps``) take bare numbers. So ``check(220, 180, 140, 125)`` is
refused rather than read as metres (or guessed as millimetres), and no value can be off by a factor
of 1000 without a unit on the page. (The command line is text typed at a prompt: there, and on the
web page's diameter fields, a bare diameter is millimetres, as their help says.) Below this API the
library is SI throughout: :func:`dathc.simulation.run.simulate` and the parameter classes take SI
numbers.

``dathc.System``, ``dathc.simulate`` and ``dathc.check`` are this module's; ``dathc.assess``,
``dathc.design`` and ``dathc.sweep`` are the packages of those engines, and calling one calls the
entry here of the same name (``dathc.assess("rig.toml")`` is :func:`assess`).
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from dathc.errors import ConfigError

if TYPE_CHECKING:
    import pandas as pd

    from dathc.assess.verdict import Assessment
    from dathc.design.screening import DesignVerdict, Screen
    from dathc.design.verify import Verification
    from dathc.io.config import LoadedSystem, SolverSettings, SystemValues
    from dathc.model.constraint import CheckResult
    from dathc.model.nstage import NStageResult
    from dathc.model.system import SystemParameters
    from dathc.simulation.result import SimulationResult

__all__ = ["Designs", "System", "assess", "check", "design", "simulate", "sweep"]

PathLike = str | os.PathLike[str]

_FILE_TABLES = ("solver", "load_holding")
"""Tables whose keys :meth:`System.with_` sets in the file's text and reads back with the file's
rules (they are not physical values of a component): ``solver.rtol``, ``solver.dt_out``,
``solver.t_end``, ``load_holding.valve``."""


@dataclass(frozen=True, eq=False)
class System:
    """An erecting system as a system file gives it: its parameters, its solver settings, its origin.

    Make one with :meth:`from_file` (or :meth:`paper`, :meth:`from_dict`); change values with
    :meth:`with_`, which returns a new System checked by the system file's rules. Immutable.

    Attributes
    ----------
    raw : dict
        The system file as parsed, with every change of :meth:`with_` written in.
    values : SystemValues
        The file's values [SI], the route every change takes (no text in between).
    loaded : LoadedSystem
        The system as built: parameters, settings, origin, derived defaults.
    name : str
        Where it came from (the file's path, ``"case 3 under F1"``) for reprs and titles.
    changes : tuple of (str, Any)
        The values set by :meth:`with_`, as given, in order.
    """

    raw: dict[str, Any]
    values: SystemValues
    loaded: LoadedSystem
    name: str = "system"
    changes: tuple[tuple[str, Any], ...] = field(default=())

    # ------------------------------------------------------------------ making one

    @classmethod
    def from_file(cls, path: PathLike) -> System:
        """Read a system file (``dathc init rig.toml`` writes one).

        Raises
        ------
        ConfigError
            Missing file, malformed TOML (with line and column) or an invalid value (naming the key).
        """
        from dathc.io.tomlfile import read_toml

        data = read_toml(path, "system file", f"dathc init {os.fspath(path)}")
        return cls.from_dict(data, name=os.fspath(path))

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, name: str = "system") -> System:
        """A system from a parsed system file (the TOML as a dict), validated as a file is.

        Raises
        ------
        ConfigError
            One line naming the key path and the rule.
        """
        from dathc.io.config import build_system, read_values

        raw = copy.deepcopy(data)
        values = read_values(raw)
        return cls(raw, values, build_system(values), name)

    @classmethod
    def paper(cls, case: int, load: str) -> System:
        """The paper's rig with Table 3's design ``case`` (1-12) under Table 4's ``load`` (F1-F4).

        Raises
        ------
        ConfigError, ValueError
            A case or load the paper does not have.
        """
        from dathc.assess.uncertainty import case_system
        from dathc.model.tables import canonical_load
        from dathc.model.tables import case as table3

        table3(case)  # refuses a case outside 1-12 with its one line
        load = canonical_load(load)
        data = case_system(case, load)
        data["dathc"] = {"case": case, "load": load}
        return cls.from_dict(data, name=f"case {case} under {load}")

    # ------------------------------------------------------------------ reading

    @property
    def parameters(self) -> SystemParameters:
        """The system's parameter objects, SI (:class:`dathc.model.system.SystemParameters`)."""
        return self.loaded.system

    @property
    def settings(self) -> SolverSettings:
        """The file's ``[solver]`` settings (rtol, dt_out [s], t_end [s] or None)."""
        return self.loaded.settings

    @property
    def origin(self) -> dict[str, Any]:
        """The paper run the file names in ``[dathc]`` (``{"case": 3, "load": "F1"}``), or empty."""
        return dict(self.loaded.origin)

    @property
    def n_stages(self) -> int:
        """Number of stages of the cylinder."""
        return int(self.parameters.cylinder.n_stages)

    def get(self, key: str) -> Any:
        """One value of the built system by its system-file key, SI: ``get("cylinder.d4")`` [m],
        ``get("cylinder.masses")`` (a tuple), ``get("pump.speed")`` [rev/s].

        Raises
        ------
        ConfigError
            Not a key of a system file (with the nearest name), or an index beyond a list.
        """
        from dataclasses import fields

        from dathc.sweep.keys import Base, slots

        target = _target(key)
        part = getattr(self.parameters, target.section)
        try:
            found = slots(target, Base(self.raw, self.loaded, self.values))
        except ConfigError as exc:
            raise ConfigError(_unprefixed(str(exc))) from None
        out = []
        for first, second in found:
            if isinstance(second, int):  # a list element
                out.append(getattr(part, first)[second])
            elif second in {f.name for f in fields(part)}:
                out.append(getattr(part, second))
            else:  # pragma: no cover - every scalar key of a component is its field
                raise ConfigError(f"{key}: not a value of the built system")
        if target.is_list and target.index is None:
            return tuple(out)
        return out[0]

    def to_toml(self) -> str:
        """The system as a resolved system file: every value, defaults included, in its display unit
        (:func:`dathc.io.config.resolved_toml`); reading it back gives the same parameters."""
        from dathc.io.config import resolved_toml

        return resolved_toml(self.parameters, self.settings, source=self.name, origin=self.origin)

    def __repr__(self) -> str:
        changed = ", ".join(f"{k} = {v!s}" for k, v in self.changes)
        parts = [repr(self.name), f"{self.n_stages} stages", self.parameters.holding]
        return f"System({', '.join(parts)}{'; ' + changed if changed else ''})"

    # ------------------------------------------------------------------ changing

    def with_(self, **changes: Any) -> System:
        """A copy with values changed, each named by its system-file key and read by the file's rule.

        ``rig.with_(**{"cylinder.d4": "110 mm", "beam.G": "60 kN"})``. A key is ``table.key`` as in
        the file (``cylinder.d4``, ``cylinder.m1``, ``counterbalance.p_mk``), a list element
        (``cylinder.diameters[3]``) or a whole list key (``cylinder.coulomb_friction``: one value for
        every stage, or a list of one value per element); ``solver.rtol``, ``solver.dt_out``,
        ``solver.t_end`` and ``load_holding.valve`` also. A value is a string with its unit; a bare
        number only for a dimensionless key (the module's rule).

        The values go the sweep's route (:func:`dathc.sweep.keys.apply_values`: SI values on the
        file's values read once) and the system is built by the file's rules
        (:func:`dathc.io.config.build_system`): ranges, the diameters' nesting, the walls, the
        derived defaults (a changed ``supply.p_k3`` moves ``pump.rated_pressure`` unless the file
        gives it).

        Raises
        ------
        ConfigError
            One line naming the key and the rule: an unknown key (with the nearest name), a bare
            number for a dimensional key, a value out of range, diameters that do not nest.
        """
        from dathc.io.config import build_system
        from dathc.sweep.keys import Base

        base = Base(self.raw, self.loaded, self.values)
        try:
            raw, values = self._changed(base, changes)
        except ConfigError as exc:
            raise ConfigError(_unprefixed(str(exc))) from None
        done = self.changes + tuple(changes.items())
        return System(raw, values, build_system(values), self.name, done)

    @staticmethod
    def _changed(base: Any, changes: dict[str, Any]) -> tuple[dict[str, Any], SystemValues]:
        """The raw file and the values [SI] of :meth:`with_`'s changes on ``base``."""
        from dathc.io.config import read_values
        from dathc.sweep.keys import apply, apply_values
        from dathc.units import read_value

        targets: dict[Any, float] = {}
        in_text: dict[str, Any] = {}
        for key, value in changes.items():
            section = key.split(".", 1)[0]
            if section in _FILE_TABLES:
                in_text[key] = value
                continue
            target = _target(key)
            if target.is_list and target.index is None and isinstance(value, list | tuple):
                count = base.list_count(target.name)
                if len(value) != count:
                    raise ConfigError(f"{key}: expected {count} values for this cylinder, got {len(value)}")
                for i, element in enumerate(value):
                    item = _target(f"{key}[{i}]")
                    targets[item] = read_value(element, item.spec, item.key)
                continue
            targets[target] = read_value(value, target.spec, key)
        raw = apply(base, targets)
        if in_text:
            for key, value in in_text.items():
                section, _, name = key.partition(".")
                raw.setdefault(section, {})[name] = value
            values = read_values(raw)  # the file's own rules for its solver and valve tables
        else:
            values = apply_values(base, targets)
        return raw, values


def _target(key: str) -> Any:
    """The sweep's target of a system-file key, its message naming the key alone
    (``cylinder.d44: not a key of [cylinder] in a system file; did you mean "cylinder.d4"?``)."""
    from dathc.sweep.keys import parse_key

    try:
        return parse_key(key, _WHERE)
    except ConfigError as exc:
        raise ConfigError(_unprefixed(str(exc))) from None


_WHERE = "system"


def _unprefixed(message: str) -> str:
    """``system."cylinder.d1": ...`` or ``factors."cylinder.d1": ...`` (the sweep's forms, naming its table
    of factors) -> ``cylinder.d1: ...``."""
    import re

    return re.sub(rf'^(?:{_WHERE}|factors)\."((?:[^"\\]|\\.)*)"', r"\1", message)


def _system(system: System | PathLike) -> System:
    if isinstance(system, System):
        return system
    if isinstance(system, str | os.PathLike):
        return System.from_file(system)
    raise TypeError(f"expected a dathc.System or the path of a system file, got {type(system).__name__}")


def simulate(
    system: System | PathLike,
    *,
    rtol: Any = None,
    dt_out: Any = None,
    t_end: Any = None,
    max_wall_time: float | None = None,
) -> SimulationResult:
    """Simulate a rig with its file's ``[solver]`` settings (Eqs. 10-35).

    Parameters
    ----------
    system : System or path
        The rig, or the path of its system file.
    rtol, dt_out, t_end : optional
        In place of the file's ``solver.rtol`` (a number), ``solver.dt_out`` and ``solver.t_end``
        (strings with a unit, ``t_end="65 s"``), read and checked as the file's keys are.
    max_wall_time : float, optional
        Give up after this many seconds of computing [s].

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
    from dathc.simulation.run import simulate as run

    rig = _system(system)
    given = {"solver.rtol": rtol, "solver.dt_out": dt_out, "solver.t_end": t_end}
    override = {k: v for k, v in given.items() if v is not None}
    if override:
        rig = rig.with_(**override)
    s = rig.settings
    meta = {**rig.origin, "rig": rig.name}
    return run(rig.parameters, rtol=s.rtol, dt_out=s.dt_out, t_end=s.t_end, meta=meta, max_wall_time=max_wall_time)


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
    rig = _system(system)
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


def design(
    requirements: PathLike, *, objective: str | None = None, top: int | None = None, verify: int = 0
) -> Designs:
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

    req = load_requirements(requirements)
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
