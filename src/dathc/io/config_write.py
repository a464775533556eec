"""Writing system files: the resolved file of a run and the commented example file.

Both are read back by :mod:`dathc.io.config` (which re-exports :func:`resolved_toml` and
:func:`example_system_text`): a resolved file gives the same parameters exactly, the example file
the paper's rig (Table 3's case 8 under Table 4's load F1) or the three-stage verification rig
(:data:`dathc.model.tables.THREE_STAGE`). Values are written in their display units
(:func:`dathc.units.format_value`), the keys and their units come from
:data:`dathc.io.config_keys.SECTIONS`; a cylinder of two stages is written with the paper's keys
(``d1``-``d4``, ``x1max``, ...), one of other N with the list keys
(:data:`dathc.io.config_keys.STAGE_LISTS`, ``diameters = ["250 mm", ...]``).

The load-holding valves: a resolved file writes ``[load_holding] valve`` only for a kind other than
the default (the counterbalance valve), so that the resolved file of a counterbalance system is
byte for byte what it was before the choice existed. It always writes ``[counterbalance]``, as
every value always was, and the table of the chosen kind. The table of another kind not chosen
(``[pilot_check]`` of a counterbalance system) is left out while it holds its defaults exactly (a
file without it reads back to them) and written otherwise. A table of a valve not chosen takes no
part in the model and is marked ``# not used``; with it the file reads back to equal parameters.
An example file writes ``valve = "counterbalance"``, the ``[counterbalance]`` table and the
``[pilot_check]`` table with its keys commented out at their defaults (switching kind is one line;
uncomment a key to set it).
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
    LOAD_HOLDING_DEFAULT,
    SECTIONS,
    SOLVER,
    STAGE_LISTS,
    VALVES,
    Spec,
    nstage_cylinder_keys,
    slender_beam_inertia,
)
from dathc.model.components.beam import BeamParameters
from dathc.model.components.cylinder import CylinderParameters
from dathc.model.components.load_holding import KINDS
from dathc.model.system import CommandProfile, SystemParameters
from dathc.solvers.tolerances import DEFAULT_DT_OUT, DEFAULT_RTOL, RTOL_MAX, RTOL_MIN
from dathc.units import format_value

if TYPE_CHECKING:
    from dathc.io.config import SolverSettings

__all__ = ["EXAMPLE_STAGES", "check_example_stages", "example_system_text", "resolved_toml"]

EXAMPLE_STAGES = (2, 3)
"""The cylinders ``dathc init --stages`` writes: 2, the paper's rig; 3, the three-stage verification rig."""
_FIRST_VALVE = next(s for s in SECTIONS if s in VALVES)
"""The first load-holding valve's table; ``[load_holding]`` stands before it."""
_TWO_STAGE_MEMBERS = frozenset(k for stage_list in STAGE_LISTS.values() for k in stage_list.two_stage)


def _value(sp: SystemParameters, section: str, key: str) -> float:
    obj = getattr(sp, section)
    if section == "beam" and key == "J":
        return float(obj.inertia)
    if section == "cylinder" and key in _TWO_STAGE_MEMBERS:  # d1 is diameters[0], x12max strokes[1], ...
        name, stage_list = next((n, sl) for n, sl in STAGE_LISTS.items() if key in sl.two_stage)
        return float(getattr(obj, name)[stage_list.two_stage.index(key)])
    return float(getattr(obj, key))


def _keys(sp: SystemParameters, section: str) -> tuple[str, ...]:
    """The scalar keys of ``section`` that ``sp`` has: all, less the two-stage keys for N != 2 stages."""
    if section == "cylinder" and sp.cylinder.n_stages != 2:
        return tuple(k for k in SECTIONS[section] if k not in _TWO_STAGE_MEMBERS)
    return tuple(SECTIONS[section])


def _derivations(sp: SystemParameters) -> dict[str, str]:
    """``{"pump.rated_pressure": "= supply.p_k3", ...}``: the keys of ``sp`` whose value is derived."""
    flat = {f"{s}.{k}": _value(sp, s, k) for s in SECTIONS for k in _keys(sp, s)}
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
    A system of pilot-operated check valves gets ``[load_holding] valve = "pilot_check"``, its
    ``[pilot_check]`` table and the unused ``[counterbalance]`` (marked ``# not used``); a
    counterbalance system gets ``[pilot_check]`` only where it is not at its defaults (module docstring).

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
        An origin that is not a Table 3 case or Table 4 load, or a case for a cylinder of other than
        two stages.
    """
    org = _checked_origin(origin)
    if "case" in org and sp.cylinder.n_stages != 2:
        raise ValueError(
            f"origin: case {org['case']} is a two-stage Table 3 cylinder; this one has {sp.cylinder.n_stages} stages"
        )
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
    """One table per component, every value at full precision, the derived ones marked; the
    load-holding valves as the module docstring says."""
    lines: list[str] = []
    derived = _derivations(sp)
    for section, specs in SECTIONS.items():
        if section == _FIRST_VALVE and sp.holding != LOAD_HOLDING_DEFAULT:
            lines += ["", "[load_holding]", f'valve = "{sp.holding}"']
        unused = section in VALVES and section != sp.holding
        if unused and section != LOAD_HOLDING_DEFAULT and getattr(sp, section) == KINDS[section]():
            continue  # at its defaults: a file without it reads back to them
        lines.append("")
        if unused:
            lines.append(f'# not used (load_holding.valve = "{sp.holding}"); kept so the file reads back the same')
        lines.append(f"[{section}]")
        if section == "cylinder" and sp.cylinder.n_stages != 2:
            lines += [f"{text}  # derived: {rule}" if rule else text for text, rule, _ in _nstage_cylinder(sp.cylinder)]
            continue
        for key, spec in specs.items():
            text = f"{key} = {_toml_value(_value(sp, section, key), spec)}"
            rule = derived.get(f"{section}.{key}")
            lines.append(f"{text}  # derived: {rule}" if rule else text)
    return lines


def _nstage_cylinder(cyl: CylinderParameters, digits: int = 17) -> list[tuple[str, str | None, str]]:
    """``(key = value, derived rule or None, doc)`` of every ``[cylinder]`` key of an N-stage file, in
    file order (:func:`~dathc.io.config_keys.nstage_cylinder_keys`): the lists in display units
    (``diameters = ["250 mm", ...]``), a list that equals its default for N marked as derived."""
    n = cyl.n_stages
    defaults = CylinderParameters(diameters=cyl.diameters, strokes=cyl.strokes, masses=cyl.masses)
    out: list[tuple[str, str | None, str]] = []
    for key in nstage_cylinder_keys():
        if key not in STAGE_LISTS:
            spec = SECTIONS["cylinder"][key]
            out.append((f"{key} = {_toml_value(getattr(cyl, key), spec, digits)}", None, spec.doc))
            continue
        stage_list = STAGE_LISTS[key]
        values = getattr(cyl, key)
        text = f"{key} = [{', '.join(_toml_value(v, stage_list.spec, digits) for v in values)}]"
        follows = stage_list.follows_n and values == getattr(defaults, key)
        out.append(
            (text, f"{stage_list.default} (N = {n} from cylinder.diameters)" if follows else None, stage_list.spec.doc)
        )
    return out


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


def example_system_text(name: str = "system.toml", stages: int = 2) -> str:
    """A fully commented system file: the paper's rig (Table 3's case 8 under Table 4's load F1), or
    the three-stage verification rig (:data:`dathc.model.tables.THREE_STAGE`).

    Parameters
    ----------
    name : str
        The file's name, for the "Run it with" line (quoted for the shell where needed).
    stages : int
        2 for the paper's rig, 3 for the three-stage rig (:data:`EXAMPLE_STAGES`).

    Raises
    ------
    ValueError
        Another number of stages: ``init: --stages 4 is not supported; choose 2 ... or 3 ...``.
    """
    sp = _example_system(check_example_stages(stages))
    if stages == 2:  # the paper's rig is the two-stage example; other N are the three-stage rig's
        out, notes = _example_header(name), {}
    else:
        out, notes = _three_stage_header(name, sp), _three_stage_notes(sp)
    out += _example_tables(sp, notes)
    out += _example_command(sp.command, stages)
    t_end = f'# t_end = "{format_value(sp.command.t_end, SOLVER["t_end"])}"'
    out += [
        "",
        "# Integrator settings.",
        "[solver]",
        f"rtol = {DEFAULT_RTOL:g}                             # relative tolerance of the integrator (CVODE), "
        f"{RTOL_MIN:g} to {RTOL_MAX:g}",
        f'dt_out = "{DEFAULT_DT_OUT:g} s"                        # output sampling, at most 0.01 s',
        f"{t_end:<40}# stop time; default: the end of the command profile",
    ]
    return "\n".join(out) + "\n"


def _example_command(command: CommandProfile, stages: int) -> list[str]:
    """The ``[command]`` table of an example file: the paper's profile (Section 4.1), or the three-stage
    rig's (:meth:`dathc.model.tables.ThreeStageRig.command`), with what it is."""
    from dathc.model.tables import THREE_STAGE

    points = ", ".join(f"[{t:g}, {u!r}]" for t, u in zip(command.times, command.values, strict=True))
    out = [
        "",
        "# PDCV command u(t) in [-1, 1] (positive extends): [time in s, command] points, piecewise linear;",
        '# a repeated time is a step. Times may also carry a unit ("1.5 min"), commands may be "-20 %".',
    ]
    if stages != 2:
        up, down = (f"{u * 100:+g}" for u in (command.values[0], command.values[-1]))
        out += [
            f"# The rig's command (chosen): extend at {up} % until {THREE_STAGE.extend_time:g} s, "
            f"then retract at {down} % until {THREE_STAGE.t_end:g} s;",
            "# the paper's 50 s extend phase is too short for the oil three stages take, and the retraction",
            "# needs the time to bring every stage home (dathc.model.tables.ThreeStageRig).",
        ]
    return [*out, "[command]", f"points = [{points}]"]


def check_example_stages(stages: int) -> int:
    """``stages`` if an example file of that many stages exists (:data:`EXAMPLE_STAGES`).

    Raises
    ------
    ValueError
        ``init: --stages 4 is not supported; choose 2 (the paper's two-stage rig) or 3 (...)``.
    """
    if isinstance(stages, bool) or stages not in EXAMPLE_STAGES:
        raise ValueError(
            f"init: --stages {stages} is not supported; choose 2 (the paper's two-stage rig) "
            "or 3 (the three-stage verification rig)"
        )
    return stages


def _example_system(stages: int) -> SystemParameters:
    """The system of an example file: the paper's rig, or the three-stage rig on its moved hinge
    (both built by :mod:`dathc.model.rigs`)."""
    from dathc.model.rigs import paper_system, three_stage_rig

    # the paper's rig is the two-stage example; other N are the three-stage verification rig's
    return paper_system(EXAMPLE_CASE, EXAMPLE_LOAD) if stages == 2 else three_stage_rig()


_UNIT_LINES = [
    "# Each value is a number and its unit, in any unit of its kind that pint knows:",
    '#   "220 mm", "0.22 m", "21 MPa", "210 bar", "100 L/min", "1500 rpm", "25 Hz", "45 mL", "90 deg".',
    "# Use a decimal point (no comma). A bare number is refused for a dimensional value; plain",
    '# numbers are the dimensionless eps, kappa, volumetric_efficiency (or "95 %") and rtol.',
]


def _example_header(name: str) -> list[str]:
    """The opening comments of the paper's rig."""
    return [
        "# dathc system file: the paper's erecting system (Fig. 5), Table 3 case 8 under Table 4 load F1.",
        "#",
        f"# Run it with:   dathc simulate {_shell_name(name)} --out run",
        *_UNIT_LINES,
        "# Delete a line to take its default (the value shown); the cylinder defaults to case 8,",
        "# the beam to load F1. A '# derived:' default follows the keys named unless you set it.",
        "# Ranges and sources: docs/parameters.md (Tables 1-4 of the paper, or 'assumed').",
    ]


def _lengths(b: BeamParameters) -> tuple[float, float]:
    """The cylinder's closed length (hinge to hinge, beam horizontal) and its stroke to the upright stop [m]."""
    from dathc.model.components.beam import cylinder_length, geometry

    g = geometry(b)
    closed = float(cylinder_length(0.0, g.l1, g.l2, g.alpha))
    return closed, float(cylinder_length(b.phi_max, g.l1, g.l2, g.alpha)) - closed


_OVERHEAD = 0.25
"""Length of a stage taken by eyes, pistons and glands [m]; assumed (:class:`~dathc.model.tables.ThreeStageRig`)."""


def _three_stage_header(name: str, sp: SystemParameters) -> list[str]:
    """The opening comments of the three-stage rig: what it is and why it needs three stages, the
    lengths computed from the paper's beam and the rig's."""
    from dathc.model.tables import THREE_STAGE, load_geometry

    paper = BeamParameters(**load_geometry(THREE_STAGE.load))
    (closed0, stroke0), (closed, stroke) = _lengths(paper), _lengths(sp.beam)
    stage = closed - _OVERHEAD
    o1 = f"({sp.beam.x_o1 * 1e3:g}, {sp.beam.y_o1 * 1e3:g}) mm"
    o1_paper = f"({paper.x_o1 * 1e3:g}, {paper.y_o1 * 1e3:g}) mm"
    return [
        "# dathc system file: the three-stage verification rig (chosen for dathc, not a case of the paper).",
        "#",
        f"# Run it with:   dathc simulate {_shell_name(name)} --out run",
        "# The paper's erecting system (Fig. 5) with its pump and valves and Table 4's beam and load "
        f"{THREE_STAGE.load},",
        f"# but the barrel hinge moved from o1 = {o1_paper} to o1 = {o1}. That shortens the",
        f"# closed cylinder (hinge to hinge, beam horizontal) from {closed0:.3f} m to {closed:.3f} m and",
        f"# lengthens the stroke to the upright stop from {stroke0:.3f} m to {stroke:.3f} m, "
        f"{stroke / closed:.2f} times the closed length.",
        f"# Why three stages: eyes, pistons and glands take about {_OVERHEAD:g} m (assumed), so no stage",
        f"# can be longer than {closed:.3f} - {_OVERHEAD:g} = {stage:.2f} m. Two such stages extend {2 * stage:.2f} m,",
        f"# short of the {stroke:.3f} m the beam needs to stand upright; three extend {3 * stage:.2f} m.",
        *_UNIT_LINES,
        "# Delete a line to take its default (the value shown); diameters, strokes and masses have none for",
        f"# three stages; the beam's keys take load {THREE_STAGE.load}'s, o1 the paper's {o1_paper}.",
        "# A '# derived:' default follows the keys named unless you set it; the per-stage lists follow",
        "# the number of diameters.",
        "# Ranges and sources: docs/parameters.md (Tables 1-4 of the paper, or 'assumed').",
    ]


def _standard_sizes(diameters: tuple[float, ...]) -> str:
    """``"bores 250, 200, 160 mm and rods 180, 110 mm of GB/T 2348 (not: 240 mm)"``: which of the
    bores (odd places) and rod or tube diameters (even places) are sizes of the standard series."""
    from dathc.model.standards import bores, rods

    def listed(values: tuple[float, ...], series: Any, standard: bool) -> list[str]:
        return [f"{v * 1e3:g}" for v in values if bool(min(abs(series - v)) < 1e-9) == standard]

    b, r = diameters[::2], diameters[1::2]
    std_b, std_r = ", ".join(listed(b, bores(), True)), ", ".join(listed(r, rods(), True))
    text = f"bores {std_b} mm and rods {std_r} mm of GB/T 2348"
    other = listed(b, bores(), False) + listed(r, rods(), False)
    return text + (f" (not: {', '.join(other)} mm)" if other else "")


def _three_stage_notes(sp: SystemParameters) -> dict[str, str]:
    """The comments of the rig's own values by key path, in place of the keys' docs."""
    from dathc.model.tables import THREE_STAGE, load_geometry

    cyl = sp.cylinder
    _, stroke = _lengths(sp.beam)
    annuli = ", ".join(f"C{k} = {c * 1e4:.1f}" for k, c in enumerate(cyl.stage_areas.annulus, start=1))
    series = _standard_sizes(cyl.diameters)
    moved = "; moved from Table 4's {:g} mm (see above); chosen"
    paper = load_geometry(THREE_STAGE.load)
    return {
        "beam.x_o1": "barrel-end hinge o1, x" + moved.format(paper["x_o1"] * 1e3),
        "beam.y_o1": "barrel-end hinge o1, y" + moved.format(paper["y_o1"] * 1e3),
        "cylinder.diameters": f"{series}; the annuli grow inward,\n# {annuli} cm^2, so the N-stage "
        "constraint C1 < C2 < C3 holds (dathc check); chosen",
        "cylinder.strokes": f"each stage's stroke relative to the one outside it, {cyl.closed_stroke:g} m in all: "
        f"{cyl.closed_stroke - stroke:.2f} m beyond\n# the {stroke:.3f} m to the upright stop; chosen",
        "cylinder.masses": "stage masses; assumed: steel tubes of these sizes about 0.8 m long, "
        "the stage-3 rod solid,\n# plus pistons and glands",
    }


_HEADS = {
    "fluid": "Hydraulic oil.",
    "pump": "Pump (Eq. 10): geometric flow = displacement x speed.",
    "supply": "Check valve after the pump and relief valve (Eqs. 11-12).",
    "pdcv": "Proportional directional control valve (Eqs. 13-14).",
    "counterbalance": "Counterbalance valves, both alike (Eqs. 15-20); "
    'used when load_holding.valve = "counterbalance".',
    "pilot_check": "Pilot-operated check valves, both alike: they hold the load but do not meter an overrunning\n"
    '# one (no relief function); used when load_holding.valve = "pilot_check". Each key is left at its\n'
    "# default (the value shown): uncomment a line to set it.",
    "cylinder": "Two-stage double-acting telescopic cylinder (Eqs. 1-2, 21-30); d1 > d2 > d3 > d4.",
    "beam": "Erecting beam and load (Eqs. 31-35); coordinates from the beam hinge o, beam horizontal.",
}
_LOAD_HOLDING_LINES = [
    "",
    '# Load-holding valves between the PDCV and the cylinder, both of one kind: "counterbalance", the',
    '# paper\'s (Eqs. 15-20, table [counterbalance]), or "pilot_check", pilot-operated check valves',
    "# (table [pilot_check]). Only the chosen kind's table is used; the other is checked but ignored.",
    "[load_holding]",
    f'valve = "{LOAD_HOLDING_DEFAULT}"',
]
_NSTAGE_HEAD = (
    "{n}-stage double-acting telescopic cylinder (Eqs. 1-2, 21-30 for N stages); lists outer to inner,\n"
    "# 2N diameters d1 > d2 > ... > d{d}, one value per stage otherwise."
)


def _example_tables(sp: SystemParameters, notes: dict[str, str]) -> list[str]:
    """The component tables of an example file, each key with its doc (or its note of ``notes``, for an
    N-stage cylinder's lists); derived defaults and the keys of a valve not chosen commented out;
    ``[load_holding]`` before the valves."""
    derived = _derivations(sp)
    out: list[str] = []
    for section, specs in SECTIONS.items():
        nstage = section == "cylinder" and sp.cylinder.n_stages != 2
        n = sp.cylinder.n_stages
        head = _NSTAGE_HEAD.format(n=n, d=2 * n) if nstage else _HEADS[section]
        if section == _FIRST_VALVE:
            out += _LOAD_HOLDING_LINES
        out += ["", f"# {head}", f"[{section}]"]
        if nstage:
            out += _nstage_example_lines(sp.cylinder, notes)
            continue
        unused = section in VALVES and section != sp.holding  # commented out: reads back to the defaults exactly
        for key, spec in specs.items():
            text = f"{key} = {_toml_value(_value(sp, section, key), spec, digits=6)}"
            rule = derived.get(f"{section}.{key}")
            doc = notes.get(f"{section}.{key}", spec.doc)
            if rule:
                out.append(f"# {text:<38}# derived: {rule}; {doc}")
            elif unused:
                out.append(f"# {text:<38}# {doc}")
            else:
                out.append(f"{text:<40}# {doc}")
    return out


def _nstage_example_lines(cyl: CylinderParameters, notes: dict[str, str]) -> list[str]:
    """The ``[cylinder]`` lines of an N-stage example: each list under its doc (or note), a list that
    follows N commented out (``# derived:``), the scalar keys as in the two-stage file."""
    out: list[str] = []
    for text, rule, doc in _nstage_cylinder(cyl, digits=6):
        key = text.split(" = ")[0]
        doc = notes.get(f"cylinder.{key}", doc)
        if key not in STAGE_LISTS:
            out.append(f"{text:<40}# {doc}")
        elif rule:
            out += [f"# {doc}; derived: {rule}", f"# {text}"]
        else:
            out += [f"# {doc}", text]
    return out
