"""Reading a system file's values: its structure checked, every value read into SI by its key's rule
and range (:class:`SystemValues`), the number of stages and the cylinder's list keys counted.

Part of :mod:`dathc.io.config` (which re-exports the public names); the components are built from
these values by :mod:`dathc.io.config_build`.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass
from typing import Any

from dathc.errors import ConfigError, DesignError
from dathc.io.config_keys import (
    COMMAND_TIME,
    COMMAND_VALUE,
    LOAD_HOLDING_DEFAULT,
    OPENINGS,
    SECTIONS,
    SOLVER,
    STAGE_LISTS,
    VALVES,
    Spec,
)
from dathc.io.config_schema import validate_structure
from dathc.io.tomlfile import one_line
from dathc.model.nstage import STAGES_MAX, STAGES_MIN
from dathc.model.system import CommandProfile
from dathc.solvers.tolerances import DEFAULT_DT_OUT, DEFAULT_RTOL, RTOL_MAX, RTOL_MIN
from dathc.units import read_value, show


@dataclass(frozen=True)
class SolverSettings:
    """Solver settings of a system file.

    Attributes
    ----------
    rtol : float
        Relative tolerance of the integrator [-], in [RTOL_MIN, RTOL_MAX] (the converged range).
    dt_out : float
        Output sampling [s], in (0, 0.01].
    t_end : float or None
        Stop time [s]; None runs to the end of the command profile.
    """

    rtol: float = DEFAULT_RTOL
    dt_out: float = DEFAULT_DT_OUT
    t_end: float | None = None


@dataclass(frozen=True)
class SystemValues:
    """A system file's values read into SI, before its components are built (:func:`build_system`).

    What a sweep changes run by run (:func:`dathc.sweep.keys.apply_values`): a run sets SI values here
    and is built by the same rules as a file, with no text in between.

    Attributes
    ----------
    given : dict
        The scalar values the file gives [SI], by key path (``"cylinder.d1"``).
    lists : dict
        The ``[cylinder]`` list keys the file gives [SI], by name (``"diameters"``).
    n : int
        Number of stages.
    origin : dict
        The ``[dathc]`` origin (``{"case": 3, "load": "F1"}``).
    holding : str
        The load-holding valve's kind.
    opening : str
        The counterbalance valve's opening law.
    command : CommandProfile
        The PDCV command.
    settings : SolverSettings
        The ``[solver]`` table.
    """

    given: dict[str, float]
    lists: dict[str, tuple[float, ...]]
    n: int
    origin: dict[str, Any]
    holding: str
    opening: str
    command: CommandProfile
    settings: SolverSettings


def quantity(value: Any, spec: Spec, key: str) -> float:
    """One value in SI from a string with a unit (or a bare number for a dimensionless key).

    The rule of every input file (:func:`dathc.units.read_value`), range included.

    Raises
    ------
    ConfigError
        ``cylinder.d4: expected a length, got "21 MPa"``, ``beam.G: give a unit, for example
        "58.4 kN"``, ``fluid.p_tank: 1000 MPa must lie in [-0.1, 1] MPa (gauge)``.
    """
    return read_value(value, spec, key)


def _version_tuple(text: str) -> tuple[int, ...] | None:
    m = re.fullmatch(r"(\d{1,6}(?:\.\d{1,6}){0,3})(?:[.+-]?[A-Za-z][A-Za-z0-9.+-]{0,20})?", text.strip())
    if not m:
        return None
    parts = tuple(int(p) for p in m.group(1).split("."))
    return parts + (0,) * (4 - len(parts))


def _origin(table: Any) -> dict[str, Any]:
    """Check the ``[dathc]`` table; return the run's origin ``{"case": n, "load": "F1"}``."""
    from dathc._version import __version__
    from dathc.model.tables import canonical_load, cases

    origin: dict[str, Any] = {}
    if table is None:
        return origin
    if table.version is not None:
        theirs, ours = _version_tuple(table.version), _version_tuple(__version__)
        if theirs is None:
            raise ConfigError(f'dathc.version: expected a version such as "{__version__}", got {show(table.version)}')
        if ours is not None and theirs > ours:
            raise ConfigError(
                f"dathc.version: this file was written by dathc {table.version.strip()}, newer than this "
                f"dathc {__version__}, which cannot read it reliably; upgrade dathc"
            )
    if table.case is not None:
        if table.case not in cases():
            raise ConfigError(f"dathc.case: {show(table.case)} is not a case of Table 3 (choose 1-12)")
        origin["case"] = table.case
    if table.load is not None:
        try:
            origin["load"] = canonical_load(table.load)
        except ValueError:
            raise ConfigError(
                f"dathc.load: {show(table.load)} is not a load of Table 4 (choose F1, F2, F3 or F4)"
            ) from None
    return origin


def _command(points: list[tuple[Any, Any]] | None) -> CommandProfile:
    if points is None:
        return CommandProfile()
    times = tuple(
        read_value(t, COMMAND_TIME, f"command.points[{i}].time", bare_unit="s") for i, (t, _) in enumerate(points)
    )
    vals = tuple(read_value(u, COMMAND_VALUE, f"command.points[{i}].command") for i, (_, u) in enumerate(points))
    try:
        return CommandProfile(times=times, values=vals)
    except DesignError as exc:
        msg = one_line(str(exc).splitlines()[0])
        msg = re.sub(r"^command\[(\d+)\]", r"command.points[\1]", msg)
        raise ConfigError(msg if msg.startswith("command") else f"command.points: {msg}") from None


def _holding(table: Any) -> str:
    """The kind of both load-holding valves from ``[load_holding] valve`` (the default when not given).

    Raises
    ------
    ConfigError
        ``load_holding.valve: "pilot-check" is not a load-holding valve (choose "counterbalance" or
        "pilot_check"); did you mean "pilot_check"?``
    """
    if table is None or table.valve is None:
        return LOAD_HOLDING_DEFAULT
    if table.valve in VALVES:
        return str(table.valve)
    choose = " or ".join(f'"{v}"' for v in VALVES)
    near = difflib.get_close_matches(table.valve.strip().lower()[:64], VALVES, n=1, cutoff=0.5)
    hint = f'; did you mean "{near[0]}"?' if near else ""
    raise ConfigError(f"load_holding.valve: {show(table.valve)} is not a load-holding valve (choose {choose}){hint}")


def _opening(table: Any, holding: str) -> str:
    """The counterbalance valve's opening law from ``[load_holding] opening`` (``"as_built"`` when not given).

    Raises
    ------
    ConfigError
        ``load_holding.opening: "lag" is not an opening law (choose "as_built" or "lagged"); did you mean
        "lagged"?``, or when a law other than the valve as built is asked of a pilot-operated check valve.
    """
    if table is None or table.opening is None:
        return OPENINGS[0]
    if table.opening not in OPENINGS:
        choose = " or ".join(f'"{v}"' for v in OPENINGS)
        near = difflib.get_close_matches(table.opening.strip().lower()[:64], OPENINGS, n=1, cutoff=0.5)
        hint = f'; did you mean "{near[0]}"?' if near else ""
        raise ConfigError(f"load_holding.opening: {show(table.opening)} is not an opening law (choose {choose}){hint}")
    if table.opening != OPENINGS[0] and holding != "counterbalance":
        only = 'applies to load_holding.valve = "counterbalance" only'
        raise ConfigError(f'load_holding.opening: "{table.opening}" {only}')
    return str(table.opening)


def _solver(table: Any) -> SolverSettings:
    settings = SolverSettings()
    if table is None:
        return settings
    rtol = settings.rtol
    if table.rtol is not None:
        rtol = read_value(table.rtol, SOLVER["rtol"], "solver.rtol")
        if not RTOL_MIN <= rtol <= RTOL_MAX:
            raise ConfigError(
                f"solver.rtol: {rtol:g} must lie in [{RTOL_MIN:g}, {RTOL_MAX:g}], the converged range "
                "(looser tolerances change verdicts; see docs/solver.md)"
            )
    dt_out = settings.dt_out if table.dt_out is None else read_value(table.dt_out, SOLVER["dt_out"], "solver.dt_out")
    t_end = None if table.t_end is None else read_value(table.t_end, SOLVER["t_end"], "solver.t_end")
    return SolverSettings(rtol=rtol, dt_out=dt_out, t_end=t_end)


def _given_values(doc: Any) -> dict[str, float]:
    """The values the file gives, SI, by key path (``"cylinder.d1"``), in file-format order."""
    given: dict[str, float] = {}
    for section, specs in SECTIONS.items():
        table = getattr(doc, section)
        if table is not None:
            for k, v in table.model_dump().items():
                if v is not None and k in specs:  # the cylinder's list keys: _stage_lists
                    given[f"{section}.{k}"] = quantity(v, specs[k], f"{section}.{k}")
    return given


def _raw_lists(doc: Any) -> dict[str, list[Any]]:
    """The list keys the ``[cylinder]`` table gives, as written (an empty list refused)."""
    raw: dict[str, list[Any]] = {}
    table = doc.cylinder
    for name, stage_list in STAGE_LISTS.items():
        values = None if table is None else getattr(table, name)
        if values is None:
            continue
        if not values:
            what = "2N diameters, outer to inner" if stage_list.per_diameter else "one value per stage"
            raise ConfigError(f"cylinder.{name}: an empty list; give {what}, or leave the key out for its default")
        raw[name] = values
    return raw


def _stage_count(raw: dict[str, list[Any]], given: dict[str, float], origin: dict[str, Any]) -> int:
    """N, the number of stages: half the number of ``cylinder.diameters``, else 2. Refuses a two-stage
    key for N != 2, a list given with its own two-stage keys, and a Table 3 case for N != 2."""
    n = 2
    if "diameters" in raw:
        count = len(raw["diameters"])
        if count % 2 or not 2 * STAGES_MIN <= count <= 2 * STAGES_MAX:
            raise ConfigError(
                f"cylinder.diameters: expected an even number of values from {2 * STAGES_MIN} to {2 * STAGES_MAX} "
                f"(2N for N = {STAGES_MIN} to {STAGES_MAX} stages, outer to inner), got {count}"
            )
        n = count // 2
    for name, stage_list in STAGE_LISTS.items():
        for key in (k for k in stage_list.two_stage if f"cylinder.{k}" in given):
            if n != 2:
                use = (
                    "remove it, cylinder.diameters gives every diameter"
                    if name == "diameters"
                    else f"use cylinder.{name}, {stage_list.count_text(n)}"
                )
                raise ConfigError(
                    f"cylinder.{key}: a two-stage key, but this cylinder has {n} stages "
                    f"({2 * n} cylinder.diameters); {use}"
                )
            if name in raw:
                raise ConfigError(
                    f"cylinder.{key} and cylinder.{name}: give the {name.replace('_', ' ')} once, either as the "
                    f"list cylinder.{name} or as {', '.join(stage_list.two_stage)} (two stages), not both"
                )
    if n != 2 and "case" in origin:
        raise ConfigError(
            f"dathc.case: a Table 3 case is a two-stage cylinder, but cylinder.diameters gives {n} stages; "
            "remove case (the diameters are given)"
        )
    return n


def _stage_lists(raw: dict[str, list[Any]], n: int) -> dict[str, tuple[float, ...]]:
    """The cylinder's list keys in SI, each element read by its two-stage key's rule, counted against
    N stages (their nesting: :func:`_check_nesting`)."""
    out: dict[str, tuple[float, ...]] = {}
    for name, values in raw.items():
        stage_list = STAGE_LISTS[name]
        if len(values) != (2 * n if stage_list.per_diameter else n):
            hint = "" if "diameters" in raw else " (two stages unless cylinder.diameters gives 2N diameters)"
            raise ConfigError(f"cylinder.{name}: expected {stage_list.count_text(n)}, got {len(values)}{hint}")
        out[name] = tuple(read_value(v, stage_list.spec, f"cylinder.{name}[{i}]") for i, v in enumerate(values))
    return out


def read_values(data: dict[str, Any]) -> SystemValues:
    """Validate a parsed system file's structure and read every value into SI (each by its key's rule
    and range); the components are built by :func:`build_system`.

    Raises
    ------
    ConfigError
        One line naming the key path and the rule.
    """
    doc = validate_structure(data)
    origin = _origin(doc.dathc)
    given = _given_values(doc)
    raw = _raw_lists(doc)
    n = _stage_count(raw, given, origin)
    lists = _stage_lists(raw, n)
    holding = _holding(doc.load_holding)
    opening = _opening(doc.load_holding, holding)
    command = _command(None if doc.command is None else doc.command.points)
    return SystemValues(given, lists, n, origin, holding, opening, command, _solver(doc.solver))
