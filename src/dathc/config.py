"""System files: a whole erecting system described in TOML, in engineering units.

A system file has one table per component (``fluid``, ``pump``, ``supply``, ``pdcv``,
``counterbalance``, ``cylinder``, ``beam``), the PDCV ``command`` profile, the ``solver``
settings and a ``dathc`` table (the version that wrote the file; for a resolved file, the paper's
``case`` and ``load`` it came from).

Every value follows one rule (:func:`dathc.units.read_value`, shared with the requirements file):
exactly ``<number> [<unit>]`` (``d1 = "220 mm"``, ``p_k3 = "21 MPa"``, ``speed = "1500 rpm"``,
``displacement = "45 mL"``), a decimal point and no comma, at most 64 characters, a unit of the
key's kind, a value inside the key's physical range (:data:`dathc.config_keys.SECTIONS`). A
dimensional key needs its unit: a bare number is refused with an example. Dimensionless keys
(``eps``, ``kappa``, ``volumetric_efficiency`` (also ``"95 %"``), ``rtol``) take bare numbers, and
so do the ``[command] points``, documented as ``[time in s, command]`` pairs (a command may also be
``"-20 %"``). The file's structure is validated with pydantic (unknown keys are refused, with the
nearest valid name).

Every field not given takes the documented default of the paper's rig; the cylinder defaults to
Table 3's case 8 (or the ``[dathc] case``) and the beam to Table 4's load F1 (or the
``[dathc] load``). Derived defaults (:data:`dathc.config_keys.DERIVED`: the pump's rated pressure
is the relief setting, the counterbalance opening range is kappa x 0.7 MPa, the supply valves'
gradients follow the pump flow, the beam's J is the slender-beam value) follow their sources
unless given.

Errors raise :class:`dathc.errors.ConfigError` with one line naming the key path and the rule.
"""

from __future__ import annotations

import difflib
import json
import re
import shlex
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, StrictFloat, StrictInt, StrictStr, ValidationError, create_model

from .components.beam import BeamParameters
from .components.cylinder import CylinderParameters
from .config_keys import (
    _CLASSES,
    COMMAND_TIME,
    COMMAND_VALUE,
    DERIVED,
    EXAMPLE_CASE,
    EXAMPLE_LOAD,
    J_RULE,
    MAX_POINTS,
    ORIGIN_KEYS,
    SECTIONS,
    SOLVER,
    SOLVER_KEYS,
    TOP_KEYS,
    Spec,
    case_defaults,
    class_defaults,
    load_defaults,
    slender_beam_inertia,
)
from .config_keys import all_fields_covered as all_fields_covered  # re-exported
from .errors import ConfigError, DesignError
from .solver import DEFAULT_DT_OUT, DEFAULT_RTOL, RTOL_MAX, RTOL_MIN
from .system import CommandProfile, SystemParameters
from .tomlfile import key_path, one_line, read_toml
from .units import check_range, format_value, read_value, show

__all__ = [
    "EXAMPLE_CASE",
    "EXAMPLE_LOAD",
    "SECTIONS",
    "LoadedSystem",
    "SolverSettings",
    "all_fields_covered",
    "example_system_text",
    "load_system",
    "load_system_file",
    "quantity",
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


# --------------------------------------------------------------------------- structure (pydantic)

_Scalar = StrictFloat | StrictInt | StrictStr
_CFG = ConfigDict(extra="forbid")


def _section_model(name: str, keys: tuple[str, ...]) -> type[BaseModel]:
    spec: dict[str, Any] = {k: (_Scalar | None, None) for k in keys}
    return create_model(f"{name.capitalize()}Table", __config__=_CFG, **spec)


_MODELS: dict[str, type[BaseModel]] = {s: _section_model(s, tuple(keys)) for s, keys in SECTIONS.items()}
_Command = create_model(
    "CommandTable", __config__=_CFG, points=(list[tuple[_Scalar, _Scalar]] | None, None)
)  # (time, command) pairs
_Solver = _section_model("solver", SOLVER_KEYS)
_Dathc = create_model(
    "DathcTable",
    __config__=_CFG,
    version=(StrictStr | None, None),
    case=(StrictInt | None, None),
    load=(StrictStr | None, None),
)
_TOP: dict[str, Any] = {
    "dathc": (_Dathc | None, None),
    **{s: (m | None, None) for s, m in _MODELS.items()},
    "command": (_Command | None, None),
    "solver": (_Solver | None, None),
}
_SystemFile = create_model("SystemFile", __config__=_CFG, **_TOP)

_VALID: dict[tuple[str, ...], tuple[str, ...]] = {
    (): TOP_KEYS,
    **{(s,): tuple(k) for s, k in SECTIONS.items()},
    ("command",): ("points",),
    ("solver",): SOLVER_KEYS,
    ("dathc",): ORIGIN_KEYS,
}


def _structure_error(exc: ValidationError) -> ConfigError:
    err = exc.errors()[0]
    loc = tuple(str(p) for p in err["loc"])
    # pydantic appends the union member it tried ("float", "tuple[...]"): keep the key path only
    path: list[str] = []
    for p in loc:
        if p in ("float", "int", "str") or p.startswith(("tuple[", "list[", "function")):
            break
        path.append(p)
    key = key_path([int(p) if p.isdigit() and p.isascii() else p for p in path])
    if err["type"] == "extra_forbidden":
        parent = tuple(path[:-1])
        valid = _VALID.get(parent, ())
        near = difflib.get_close_matches(path[-1][:64], valid, n=1, cutoff=0.5)
        hint = f"; did you mean {'.'.join((*parent, near[0]))!r}?" if near else f"; valid keys: {', '.join(valid)}"
        return ConfigError(f"{key}: unknown key{hint}")
    if len(path) > 1 and path[0] == "command":
        return ConfigError(
            f"{key}: expected a list of [time, command] pairs such as [[0, 1.0], [50, -0.2]], "
            f"got {show(err.get('input'))}"
        )
    if path == ["dathc", "case"]:
        return ConfigError(f"dathc.case: expected a Table 3 case number 1-12, got {show(err.get('input'))}")
    if len(path) == 2 and path[0] == "dathc":
        return ConfigError(f'{key}: expected a string such as "F1" or "0.1.0", got {show(err.get("input"))}')
    if err["type"] in ("model_type", "dict_type"):
        return ConfigError(f"{key}: expected a table, got {show(err.get('input'))}")
    return ConfigError(f"{key}: expected a number or a string with a unit, got {show(err.get('input'))}")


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
    """``d4 = 150 mm must be ...`` -> ``cylinder.d4: 150 mm must be ...``."""
    msg = one_line(str(exc).splitlines()[0])
    m = re.match(rf"^(?:{section}\.)?(\w+) = (.+)$", msg)
    if m and m.group(1) in SECTIONS.get(section, {}):
        return f"{section}.{m.group(1)}: {m.group(2)}"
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
    from . import __version__
    from .tables import canonical_load, cases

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


def _precheck(data: Any) -> None:
    """Refuse a command profile too long to validate quickly, before pydantic sees it."""
    command = data.get("command") if isinstance(data, dict) else None
    points = command.get("points") if isinstance(command, dict) else None
    if isinstance(points, list) and len(points) > MAX_POINTS:
        raise ConfigError(
            f"command.points: {len(points)} points, at most {MAX_POINTS}; the profile is piecewise linear, "
            "so give only its corners"
        )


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


def system_file_from_dict(data: dict[str, Any]) -> LoadedSystem:
    """Validate a parsed system file and build the SI parameter objects.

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
    _precheck(data)
    try:
        doc = _SystemFile.model_validate(data)
    except ValidationError as exc:
        raise _structure_error(exc) from None
    origin = _origin(doc.dathc)
    given: dict[str, float] = {}
    for section, specs in SECTIONS.items():
        table = getattr(doc, section)
        if table is not None:
            for k, v in table.model_dump().items():
                if v is not None:
                    given[f"{section}.{k}"] = quantity(v, specs[k], f"{section}.{k}")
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
    parts: dict[str, Any] = {}
    for section in SECTIONS:
        prefix = f"{section}."
        values = {k[len(prefix) :]: v for k, v in flat.items() if k.startswith(prefix)}
        try:
            obj = _CLASSES[section](**values)
            if section == "beam":
                if obj.J is None:
                    derived.append("beam.J")
                elif obj.J == slender_beam_inertia(obj):
                    obj = replace(obj, J=None)  # the derived value, written out by a resolved file
        except DesignError as exc:
            raise ConfigError(_design_message(section, exc)) from None
        parts[section] = obj
    command = _command(None if doc.command is None else doc.command.points)
    settings = _solver(doc.solver)
    order = [f"{s}.{k}" for s, specs in SECTIONS.items() for k in specs]
    return LoadedSystem(
        system=SystemParameters(command=command, **parts),
        settings=settings,
        origin=origin,
        derived=tuple(sorted(derived, key=order.index)),
    )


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


# --------------------------------------------------------------------------- writing


def _value(sp: SystemParameters, section: str, key: str) -> float:
    obj = getattr(sp, section)
    if section == "beam" and key == "J":
        return float(obj.inertia)
    return float(getattr(obj, key))


def _derivations(sp: SystemParameters) -> dict[str, str]:
    """``{"pump.rated_pressure": "= supply.p_k3", ...}``: the keys of ``sp`` whose value is derived."""
    flat = {f"{s}.{k}": _value(sp, s, k) for s, specs in SECTIONS.items() for k in specs}
    out = {key: d.text for key, d in DERIVED.items() if flat[key] == d.rule(flat)}
    if sp.beam.J is None or sp.beam.J == slender_beam_inertia(sp.beam):
        out["beam.J"] = J_RULE
    return out


def _quoted(text: str) -> str:
    """``text`` JSON-quoted with every character that is not printable escaped: one line, always."""
    return one_line(json.dumps(text, ensure_ascii=False))


def _checked_origin(origin: dict[str, Any] | None) -> dict[str, Any]:
    from .tables import canonical_load, cases

    out: dict[str, Any] = {}
    for k, v in (origin or {}).items():
        if k == "case":
            if isinstance(v, bool) or v not in cases():
                raise ValueError(f"origin: case {v!r} is not a case of Table 3 (1-12)")
            out["case"] = int(v)
        elif k == "load":
            out["load"] = canonical_load(v)
        else:
            raise ValueError(f"origin: unknown key {k!r} (only case and load)")
    return out


def resolved_toml(
    sp: SystemParameters,
    settings: SolverSettings,
    *,
    source: str | None = None,
    origin: dict[str, Any] | None = None,
) -> str:
    """The system as resolved: every value, defaults included, in its display unit.

    Each value is the shortest text that reads back to the identical float (``"45 mL"``), so
    reading the text back with :func:`system_file_from_dict` gives the same parameters exactly.
    Derived values are written and marked (``rated_pressure = "21 MPa"  # derived: = supply.p_k3``).

    Parameters
    ----------
    sp, settings
        The system and its solver settings.
    source : str, optional
        Where the system came from, for a comment (quoted, so no name can add a line).
    origin : dict, optional
        ``{"case": 3, "load": "F1"}``: the paper run, written into ``[dathc]`` so that re-running
        the file keeps them.

    Raises
    ------
    ValueError
        An origin that is not a Table 3 case or Table 4 load.
    """
    from . import __version__

    org = _checked_origin(origin)
    lines = [
        f"# dathc {__version__} system file, resolved: every value (defaults included) in its display unit,",
        "# each reading back to the identical float. A value marked '# derived:' follows from other keys;",
        "# it is written out so the run repeats exactly: delete its line to derive it again.",
        "# Re-run with: dathc simulate system.toml",
    ]
    if source:
        lines.append(f"# resolved from: {_quoted(source)}")
    lines += ["", "[dathc]", f'version = "{__version__}"']
    if "case" in org:
        lines.append(f"case = {org['case']}")
    if "load" in org:
        lines.append(f'load = "{org["load"]}"')
    derived = _derivations(sp)
    for section, specs in SECTIONS.items():
        lines += ["", f"[{section}]"]
        for key, spec in specs.items():
            text = f"{key} = {_toml_value(_value(sp, section, key), spec)}"
            rule = derived.get(f"{section}.{key}")
            lines.append(f"{text}  # derived: {rule}" if rule else text)
    pts = ", ".join(f"[{t!r}, {u!r}]" for t, u in zip(sp.command.times, sp.command.values, strict=True))
    lines += ["", "[command]", "# (time [s], PDCV command [-]) points, piecewise linear; a repeated time is a step"]
    lines.append(f"points = [{pts}]")
    t_end = sp.command.t_end if settings.t_end is None else settings.t_end
    lines += [
        "",
        "[solver]",
        f"rtol = {settings.rtol!r}",
        f'dt_out = "{format_value(settings.dt_out, SOLVER["dt_out"])}"',
        f't_end = "{format_value(t_end, SOLVER["t_end"])}"',
    ]
    return "\n".join(lines) + "\n"


def _toml_value(v: float, spec: Spec, digits: int = 17) -> str:
    """A value as TOML: a quoted ``"<number> <unit>"``, or a bare number for a dimensionless key."""
    text = format_value(v, spec, digits=digits)
    return text if spec.dimensionless else f'"{text}"'


def _shell_name(name: str) -> str:
    return one_line(shlex.quote(name))


def example_system_text(name: str = "system.toml") -> str:
    """A fully commented system file for the paper's rig: Table 3's case 8 under Table 4's load F1.

    Parameters
    ----------
    name : str
        The file's name, for the "Run it with" line (quoted for the shell where needed).
    """
    sp = SystemParameters(
        cylinder=CylinderParameters(**_defaults("cylinder")), beam=BeamParameters(**_defaults("beam"))
    )
    derived = _derivations(sp)
    out = [
        "# dathc system file: the paper's erecting system (Fig. 5), Table 3 case 8 under Table 4 load F1.",
        "#",
        f"# Run it with:   dathc simulate {_shell_name(name)} --out run",
        "# Each value is a number and its unit, in any unit of its kind that pint knows:",
        '#   "220 mm", "0.22 m", "21 MPa", "210 bar", "100 L/min", "1500 rpm", "25 Hz", "45 mL", "90 deg".',
        "# Use a decimal point (no comma). A bare number is refused for a dimensional value; plain",
        '# numbers are the dimensionless eps, kappa, volumetric_efficiency (or "95 %") and rtol.',
        "# Delete a line to take its default (the value shown); the cylinder defaults to case 8,",
        "# the beam to load F1. A '# derived:' default follows the keys named unless you set it.",
        "# Ranges and sources: docs/parameters.md (Tables 1-4 of the paper, or 'assumed').",
    ]
    heads = {
        "fluid": "Hydraulic oil.",
        "pump": "Pump (Eq. 10): geometric flow = displacement x speed.",
        "supply": "Check valve after the pump and relief valve (Eqs. 11-12).",
        "pdcv": "Proportional directional control valve (Eqs. 13-14).",
        "counterbalance": "Counterbalance valves, both alike (Eqs. 15-20).",
        "cylinder": "Two-stage double-acting telescopic cylinder (Eqs. 1-2, 21-30); d1 > d2 > d3 > d4.",
        "beam": "Erecting beam and load (Eqs. 31-35); coordinates from the beam hinge o, beam horizontal.",
    }
    for section, specs in SECTIONS.items():
        out += ["", f"# {heads[section]}", f"[{section}]"]
        for key, spec in specs.items():
            text = f"{key} = {_toml_value(_value(sp, section, key), spec, digits=6)}"
            rule = derived.get(f"{section}.{key}")
            if rule:
                out.append(f"# {text:<38}# derived: {rule}; {spec.doc}")
            else:
                out.append(f"{text:<40}# {spec.doc}")
    out += [
        "",
        "# PDCV command u(t) in [-1, 1] (positive extends): [time in s, command] points, piecewise linear;",
        '# a repeated time is a step. Times may also carry a unit ("1.5 min"), commands may be "-20 %".',
        "[command]",
        "points = [[0, 1.0], [50, 1.0], [50, -0.2], [100, -0.2]]",
        "",
        "# Integrator settings.",
        "[solver]",
        f"rtol = {DEFAULT_RTOL:g}                             # relative tolerance of the integrator (CVODE), "
        f"{RTOL_MIN:g} to {RTOL_MAX:g}",
        f'dt_out = "{DEFAULT_DT_OUT:g} s"                        # output sampling, at most 0.01 s',
        '# t_end = "100 s"                       # stop time; default: the end of the command profile',
    ]
    return "\n".join(out) + "\n"
