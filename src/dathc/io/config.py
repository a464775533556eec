"""System files: a whole erecting system described in TOML, in engineering units.

A system file has one table per component (``fluid``, ``pump``, ``supply``, ``pdcv``,
``counterbalance``, ``pilot_check``, ``cylinder``, ``beam``), the choice of load-holding valve
(``load_holding``), the PDCV ``command`` profile, the ``solver`` settings and a ``dathc`` table (the
version that wrote the file; for a resolved file, the paper's ``case`` and ``load`` it came from).

Both load-holding valves are of one kind, ``[load_holding] valve = "counterbalance"`` (the paper's
valve, the default: a file without ``[load_holding]`` is the paper's rig as ever) or
``"pilot_check"`` (pilot-operated check valves). Each kind has its table of the same name; the
chosen kind's table is used, the other's is read and checked but takes no part in the model (so
switching is one line).

Every value follows one rule (:func:`dathc.units.read_value`, shared with the requirements file):
exactly ``<number> [<unit>]`` (``d1 = "220 mm"``, ``p_k3 = "21 MPa"``, ``speed = "1500 rpm"``,
``displacement = "45 mL"``), a decimal point and no comma, at most 64 characters, a unit of the
key's kind, a value inside the key's physical range (:data:`dathc.io.config_keys.SECTIONS`). A
dimensional key needs its unit: a bare number is refused with an example. Dimensionless keys
(``eps``, ``kappa``, ``volumetric_efficiency`` (also ``"95 %"``), ``rtol``) take bare numbers, and
so do the ``[command] points``, documented as ``[time in s, command]`` pairs (a command may also be
``"-20 %"``). The file's structure is validated with pydantic (unknown keys are refused, with the
nearest valid name).

The ``[cylinder]`` of N = 2..6 stages takes list keys (:data:`dathc.io.config_keys.STAGE_LISTS`):
``diameters = ["250 mm", "240 mm", ...]`` (2N values, outer to inner; N follows from them),
``strokes``, ``masses``, ``coulomb_friction``, ``viscous_friction``, ``stop_stiffness`` and
``stop_damping`` (N values each), every element read by the rule of the two-stage key it generalises
(``diameters`` like ``d1``, ``strokes`` like ``x1max``). A two-stage cylinder may also be given by the
paper's keys (``d1``-``d4``, ``x1max``, ``x12max``, ``m1``, ...), but a list and its own two-stage keys
not both, and a cylinder of other than two stages takes no two-stage key (nor a ``[dathc] case``).

Every field not given takes the documented default of the paper's rig; the cylinder defaults to
Table 3's case 8 (or the ``[dathc] case``) and the beam to Table 4's load F1 (or the
``[dathc] load``). For N != 2 the strokes and masses have no default; the other lists default per
stage. Derived defaults (:data:`dathc.io.config_keys.DERIVED`: the pump's rated pressure
is the relief setting, the counterbalance opening range is kappa x 0.7 MPa, the supply valves'
gradients follow the pump flow, the beam's J is the slender-beam value) follow their sources
unless given.

Errors raise :class:`dathc.errors.ConfigError` with one line naming the key path and the rule.
"""

from __future__ import annotations

import difflib
import re
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from dathc.errors import ConfigError, DesignError
from dathc.io.config_keys import (
    _CLASSES,
    COMMAND_TIME,
    COMMAND_VALUE,
    DERIVED,
    EXAMPLE_CASE,
    EXAMPLE_LOAD,
    LOAD_HOLDING_DEFAULT,
    SECTIONS,
    SOLVER,
    STAGE_LISTS,
    VALVES,
    Spec,
    case_defaults,
    class_defaults,
    load_defaults,
    slender_beam_inertia,
)
from dathc.io.config_keys import all_fields_covered as all_fields_covered  # re-exported
from dathc.io.config_schema import validate_structure
from dathc.io.config_write import example_system_text, resolved_toml  # re-exported: writing system files
from dathc.io.tomlfile import one_line, read_toml
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.nstage import STAGES_MAX, STAGES_MIN, WALL_MIN, thin_walls, validate_diameters
from dathc.model.system import CommandProfile, SystemParameters
from dathc.solvers.tolerances import DEFAULT_DT_OUT, DEFAULT_RTOL, RTOL_MAX, RTOL_MIN
from dathc.units import check_range, read_value, show

__all__ = [
    "EXAMPLE_CASE",
    "EXAMPLE_LOAD",
    "SECTIONS",
    "LoadedSystem",
    "SolverSettings",
    "SystemValues",
    "all_fields_covered",
    "build_system",
    "example_system_text",
    "load_system",
    "load_system_file",
    "quantity",
    "read_values",
    "resolved_toml",
    "system_file_from_dict",
    "system_from_dict",
]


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
class LoadedSystem:
    """A system file as read.

    Attributes
    ----------
    system : SystemParameters
        The erecting system, SI.
    settings : SolverSettings
        The ``[solver]`` table.
    origin : dict
        The paper run the file came from, from its ``[dathc]`` table: ``{"case": 3, "load": "F1"}``
        (either or both, or empty).
    derived : tuple of str
        The derived defaults that followed their sources (``"pump.rated_pressure"``), in file order.
    """

    system: SystemParameters
    settings: SolverSettings
    origin: dict[str, Any] = field(default_factory=dict)
    derived: tuple[str, ...] = ()


# --------------------------------------------------------------------------- values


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


def _design_message(section: str, exc: DesignError) -> str:
    """``d4 = 150 mm must be ...`` -> ``cylinder.d4: 150 mm must be ...``; a list key's message keeps
    its key (``cylinder.strokes: give 3 values ...``, ``cylinder.masses[1]: 0 must be ...``)."""
    msg = one_line(str(exc).splitlines()[0])
    m = re.match(rf"^(?:{section}\.)?(\w+) = (.+)$", msg)
    if m and m.group(1) in SECTIONS.get(section, {}):
        return f"{section}.{m.group(1)}: {m.group(2)}"
    m = re.match(rf"^{section}\.(\w+)(\[\d+\])?(?:: | = )(.+)$", msg)
    if section == "cylinder" and m and m.group(1) in STAGE_LISTS:
        return f"{section}.{m.group(1)}{m.group(2) or ''}: {m.group(3)}"
    m = re.match(rf"^{section}[.:]\s*(.*)$", msg)
    return f"{section}: {m.group(1) if m else msg}"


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


def _defaults(section: str, origin: dict[str, Any] | None = None) -> dict[str, Any]:
    """Per-case defaults: the cylinder's diameters (Table 3) and the beam (Table 4)."""
    origin = origin or {}
    if section == "cylinder":
        return case_defaults(origin.get("case", EXAMPLE_CASE))
    if section == "beam":
        return load_defaults(origin.get("load", EXAMPLE_LOAD))
    return {}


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


def _check_nesting(lists: dict[str, tuple[float, ...]]) -> None:
    """The diameters of ``cylinder.diameters`` nested (``cylinder.diameters: d5 = 190 mm must be smaller than ...``)."""
    if "diameters" in lists:
        try:
            validate_diameters(lists["diameters"])
        except DesignError as exc:
            raise ConfigError(f"cylinder.diameters: {one_line(str(exc).splitlines()[0])}") from None


def _cylinder(values: dict[str, float], lists: dict[str, tuple[float, ...]], n: int) -> CylinderParameters:
    """The cylinder from its scalar values by key (defaults included) and the list keys given: the
    paper's two-stage keys alone as ever; otherwise each stage tuple from its list, else (N = 2) from
    its two-stage keys, else the class's default for N stages."""
    if not lists:
        return CylinderParameters.two_stage(**values)
    members = {k for stage_list in STAGE_LISTS.values() for k in stage_list.two_stage}
    fields: dict[str, Any] = {k: v for k, v in values.items() if k not in members}
    for name, stage_list in STAGE_LISTS.items():
        if name in lists:
            fields[name] = lists[name]
        elif n == 2:  # a two-stage file may give the stage values by their paper keys (d1, x1max, m1, ...)
            fields[name] = tuple(values[k] for k in stage_list.two_stage)
    return CylinderParameters(**fields)


def _resolved_values(given: dict[str, float], origin: dict[str, Any]) -> tuple[dict[str, float], list[str]]:
    """Every value, SI, by key path: the defaults (per case and load), the given values over them,
    then the derived defaults not given; returns the values and the derived keys used."""
    flat: dict[str, float] = {}
    for section in SECTIONS:
        for k, v in {**class_defaults(section), **_defaults(section, origin)}.items():
            flat[f"{section}.{k}"] = v
    flat.update(given)
    derived: list[str] = []
    for key, d in DERIVED.items():
        if key not in given:
            section, name = key.split(".")
            flat[key] = d.rule(flat)
            check_range(flat[key], SECTIONS[section][name], f"{key} (derived: {d.text})")
            derived.append(key)
    return flat, derived


def _components(
    flat: dict[str, float], derived: list[str], lists: dict[str, tuple[float, ...]], n: int
) -> dict[str, Any]:
    """The parameter object of every component from the values by key path and the cylinder's list
    keys (of ``n`` stages); appends ``"beam.J"`` to ``derived`` when the beam's J is the slender-beam value."""
    parts: dict[str, Any] = {}
    for section in SECTIONS:
        prefix = f"{section}."
        values = {k[len(prefix) :]: v for k, v in flat.items() if k.startswith(prefix)}
        try:
            obj: Any = _cylinder(values, lists, n) if section == "cylinder" else _CLASSES[section](**values)
            if section == "beam":
                if obj.J is None:
                    derived.append("beam.J")
                elif obj.J == slender_beam_inertia(obj):
                    obj = replace(obj, J=None)  # the derived value, written out by a resolved file
        except DesignError as exc:
            raise ConfigError(_design_message(section, exc)) from None
        parts[section] = obj
    return parts


def _check_walls(cylinder: CylinderParameters, as_list: bool) -> None:
    """Refuse a radial wall thinner than :data:`~dathc.model.nstage.WALL_MIN` (one line naming both keys).

    Raises
    ------
    ConfigError
        ``cylinder.d1, cylinder.d2: the radial wall (d1 - d2)/2 = 0.05 mm (stage-1 gland and piston
        head) must be at least 5 mm, ...``.
    """
    thin = thin_walls(cylinder.diameters)
    if not thin:
        return
    i, wall = thin[0]
    d = cylinder.diameters
    names = [f"diameters[{i}]", f"diameters[{i + 1}]"] if as_list else [f"d{i + 1}", f"d{i + 2}"]
    k = i // 2 + 1
    what = f"stage-{k} gland and piston head" if i % 2 == 0 else f"stage-{k} tube"
    raise ConfigError(
        f"cylinder.{names[0]}, cylinder.{names[1]}: the radial wall ({names[0]} - {names[1]})/2 = "
        f"{wall * 1e3:.3g} mm ({what}) must be at least {WALL_MIN * 1e3:g} mm, the minimum wall (as the "
        f"design screen's walls.tube_min): make {names[1]} at most {(d[i] - 2 * WALL_MIN) * 1e3:.4g} mm "
        f"or {names[0]} at least {(d[i + 1] + 2 * WALL_MIN) * 1e3:.4g} mm"
    )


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
    command: CommandProfile
    settings: SolverSettings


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
    command = _command(None if doc.command is None else doc.command.points)
    return SystemValues(given, lists, n, origin, holding, command, _solver(doc.solver))


def build_system(values: SystemValues) -> LoadedSystem:
    """The SI parameter objects of a system file's values: the diameters' nesting, the defaults and
    derived defaults, every component's own rules (``__post_init__``) and the cylinder's walls.

    Raises
    ------
    ConfigError
        One line naming the key path and the rule.
    """
    _check_nesting(values.lists)
    flat, derived = _resolved_values(values.given, values.origin)
    parts = _components(flat, derived, values.lists, values.n)
    _check_walls(parts["cylinder"], "diameters" in values.lists)
    order = [f"{s}.{k}" for s, specs in SECTIONS.items() for k in specs]
    return LoadedSystem(
        system=SystemParameters(command=values.command, holding=values.holding, **parts),
        settings=values.settings,
        origin=dict(values.origin),
        derived=tuple(sorted(derived, key=order.index)),
    )


def system_file_from_dict(data: dict[str, Any]) -> LoadedSystem:
    """Validate a parsed system file and build the SI parameter objects (:func:`read_values`, then
    :func:`build_system`).

    Parameters
    ----------
    data : dict
        The parsed TOML document.

    Returns
    -------
    LoadedSystem
        The system, the solver settings, the ``[dathc]`` origin and the derived defaults used.

    Raises
    ------
    ConfigError
        One line naming the key path and the rule.
    """
    return build_system(read_values(data))


def system_from_dict(data: dict[str, Any]) -> tuple[SystemParameters, SolverSettings]:
    """:func:`system_file_from_dict` as ``(system, settings)``.

    Raises
    ------
    ConfigError
        One line naming the key path and the rule.
    """
    loaded = system_file_from_dict(data)
    return loaded.system, loaded.settings


def load_system_file(path: str | Path) -> LoadedSystem:
    """Read a system file: the system, its solver settings, its origin and its derived defaults.

    Raises
    ------
    ConfigError
        Missing file, malformed TOML (with line and column) or an invalid value (naming the key).
    """
    data = read_toml(path, "system file", f"dathc init {path}")
    return system_file_from_dict(data)


def load_system(path: str | Path) -> tuple[SystemParameters, SolverSettings]:
    """Read a system file as ``(system, settings)`` (see :func:`load_system_file`).

    Raises
    ------
    ConfigError
        Missing file, malformed TOML (with line and column) or an invalid value (naming the key).
    """
    loaded = load_system_file(path)
    return loaded.system, loaded.settings
