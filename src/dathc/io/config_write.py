"""Writing system files: the resolved file of a run and the commented example file.

Both are read back by :mod:`dathc.io.config` (which re-exports :func:`resolved_toml` and
:func:`example_system_text`): a resolved file gives the same parameters exactly, the example file
the paper's rig (Table 3's case 8 under Table 4's load F1). Values are written in their display
units (:func:`dathc.units.format_value`), the keys and their units come from
:data:`dathc.io.config_keys.SECTIONS`.
"""

from __future__ import annotations

import json
import shlex
from typing import TYPE_CHECKING, Any

from dathc.errors import one_line
from dathc.io.config_keys import (
    DERIVED,
    EXAMPLE_CASE,
    EXAMPLE_LOAD,
    J_RULE,
    SECTIONS,
    SOLVER,
    Spec,
    case_defaults,
    load_defaults,
    slender_beam_inertia,
)
from dathc.model.components.beam import BeamParameters
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.system import SystemParameters
from dathc.solvers.tolerances import DEFAULT_DT_OUT, DEFAULT_RTOL, RTOL_MAX, RTOL_MIN
from dathc.units import format_value

if TYPE_CHECKING:
    from dathc.io.config import SolverSettings

__all__ = ["example_system_text", "resolved_toml"]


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
    from dathc.model.tables import canonical_load, cases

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
    reading the text back with :func:`dathc.io.config.system_file_from_dict` gives the same parameters exactly.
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
    org = _checked_origin(origin)
    lines = _resolved_header(source, org)
    lines += _component_lines(sp)
    lines += _command_solver_lines(sp, settings)
    return "\n".join(lines) + "\n"


def _resolved_header(source: str | None, org: dict[str, Any]) -> list[str]:
    """The opening comments and the ``[dathc]`` table of a resolved file (``org``: a checked origin)."""
    from dathc._version import __version__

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
    return lines


def _component_lines(sp: SystemParameters) -> list[str]:
    """One table per component, every value at full precision, the derived ones marked."""
    lines: list[str] = []
    derived = _derivations(sp)
    for section, specs in SECTIONS.items():
        lines += ["", f"[{section}]"]
        for key, spec in specs.items():
            text = f"{key} = {_toml_value(_value(sp, section, key), spec)}"
            rule = derived.get(f"{section}.{key}")
            lines.append(f"{text}  # derived: {rule}" if rule else text)
    return lines


def _command_solver_lines(sp: SystemParameters, settings: SolverSettings) -> list[str]:
    """The ``[command]`` points and the ``[solver]`` table (``t_end`` [s]: the profile's end unless set)."""
    pts = ", ".join(f"[{t!r}, {u!r}]" for t, u in zip(sp.command.times, sp.command.values, strict=True))
    lines = ["", "[command]", "# (time [s], PDCV command [-]) points, piecewise linear; a repeated time is a step"]
    lines.append(f"points = [{pts}]")
    t_end = sp.command.t_end if settings.t_end is None else settings.t_end
    lines += [
        "",
        "[solver]",
        f"rtol = {settings.rtol!r}",
        f'dt_out = "{format_value(settings.dt_out, SOLVER["dt_out"])}"',
        f't_end = "{format_value(t_end, SOLVER["t_end"])}"',
    ]
    return lines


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
        cylinder=CylinderParameters(**case_defaults(EXAMPLE_CASE)), beam=BeamParameters(**load_defaults(EXAMPLE_LOAD))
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
