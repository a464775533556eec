"""Requests to library calls: diameters, a system file's text, a requirements file's text, the rig of a simulation.

No physics and no rule of its own: values are read by :func:`dathc.units.parse_length` (the CLI's
reader: mm unless a unit is given), diameters checked by :func:`dathc.model.nstage.validate_diameters`,
system files by :func:`dathc.io.config.system_file_from_dict`, requirements files by
:func:`dathc.design.requirements.requirements_from_dict` and their rig built by
:func:`dathc.design.verify.rig` (the rig of ``dathc design --verify``); their one-line messages are
passed on with the request field they concern (:class:`InputError`). Only the web's own limits
(:mod:`dathc.web.limits`) are checked here. Nothing here reads or writes a file: a system or
requirements file arrives as text, and neither has a key that names a path.
"""

from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from dathc.errors import ConfigError, DesignError, one_line
from dathc.io.config import EXAMPLE_CASE, EXAMPLE_LOAD, SolverSettings, system_file_from_dict
from dathc.model.nstage import validate_diameters
from dathc.model.system import SystemParameters
from dathc.model.tables import THREE_STAGE, canonical_load, cases
from dathc.units import parse_length
from dathc.web.limits import MAX_SAMPLES, MAX_SYSTEM_TEXT, T_END_MAX

_NAMED = re.compile(r"^(d(\d+))(?: = |: )")
_KEY = re.compile(r"^([A-Za-z_][\w.\[\]]*): ")
_TYPICAL = {
    "system": "a system file of `dathc init` has about 9000",
    "requirements": "a requirements file of `dathc init --design` has about 3000",
}
"""How long each kind of file usually is, for the message of one that is too long."""
_COMMAND_END = {"system": "command.points", "requirements": "times.erect_max"}
"""The key of each kind of file that sets the end of its command."""


class InputError(ConfigError):
    """A bad request value: a one-line message and the request field it concerns.

    Attributes
    ----------
    field : str
        The request field, e.g. ``"diameters[2]"``, ``"system"``, ``"requirements"``, ``"t_end"``.
    key : str or None
        For a system or requirements file, the key path the message names (``"cylinder.d4"``),
        where it names one.
    """

    def __init__(self, field: str, message: str, key: str | None = None) -> None:
        super().__init__(one_line(message))
        self.field = field
        self.key = key


def read_diameters(values: Sequence[Any]) -> tuple[float, ...]:
    """2N diameters [m] from the request: numbers are mm, text may carry a unit (``"0.22 m"``).

    Raises
    ------
    InputError
        For the first value that does not read (field ``diameters[i]``), a count other than 4 to 12
        (field ``diameters``) or the first diameter that breaks the nesting or the range.
    """
    names = [f"d{i + 1}" for i in range(len(values))]
    out = []
    for i, (name, value) in enumerate(zip(names, values, strict=True)):
        if isinstance(value, str) and not value.strip():
            raise InputError(f"diameters[{i}]", f'{name}: empty; give the diameter in mm (or with a unit, "220 mm")')
        try:
            out.append(parse_length(value, field=name))
        except ConfigError as exc:
            raise InputError(f"diameters[{i}]", str(exc)) from None
    try:
        validate_diameters(out)
    except DesignError as exc:
        msg = str(exc)
        raise InputError(_diameter_field(msg, len(out)) or "diameters", msg) from None
    return tuple(out)


def _diameter_field(message: str, count: int) -> str | None:
    """The request field a library message about diameters concerns: ``diameters[i]`` where it
    names ``d(i+1)``, ``diameters`` where it begins with ``diameters``, else None."""
    m = _NAMED.match(message)
    if m:
        return f"diameters[{int(m.group(2)) - 1}]" if int(m.group(2)) <= count else "diameters"
    return "diameters" if message.startswith("diameters") else None


def parse_toml_text(text: str, field: str) -> dict[str, Any]:
    """A file given as text, parsed; the messages of :func:`dathc.io.tomlfile.read_toml` with the
    request field (``system`` or ``requirements``) in place of the file name.

    Raises
    ------
    InputError
        Too long (:data:`~dathc.web.limits.MAX_SYSTEM_TEXT`), malformed TOML (with line and column),
        nested too deeply, an integer with too many digits.
    """
    if len(text) > MAX_SYSTEM_TEXT:
        raise InputError(field, f"{field}: {len(text)} characters, at most {MAX_SYSTEM_TEXT} ({_TYPICAL[field]})")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(field, f"{field}: malformed TOML: {one_line(str(exc))}") from None
    except RecursionError:
        raise InputError(field, f"{field}: malformed TOML: arrays or tables nested too deeply") from None
    except ValueError as exc:
        msg = "an integer has too many digits" if "digits" in str(exc) else one_line(str(exc))
        raise InputError(
            field, f"{field}: malformed TOML: {msg}; write large values with an exponent and a unit"
        ) from None


def _file_error(field: str, exc: Exception) -> InputError:
    """A file's validation error as the request's: its first line, with the key path it names."""
    msg = one_line(str(exc).splitlines()[0] if str(exc).strip() else type(exc).__name__)
    m = _KEY.match(msg)
    return InputError(field, msg, key=m.group(1) if m else None)


@dataclass(frozen=True)
class Rig:
    """A validated erecting system to simulate.

    Attributes
    ----------
    system : SystemParameters
        The system, SI.
    settings : SolverSettings
        Solver settings (``t_end`` None: the end of the command).
    origin : dict
        The paper run it is (``{"case": 3, "load": "F1"}``, either part where known).
    source : str
        Where it came from, in words (for the resolved file's comment and the page).
    """

    system: SystemParameters
    settings: SolverSettings
    origin: dict[str, Any] = field(default_factory=dict)
    source: str = ""

    @property
    def t_end(self) -> float:
        """Stop time [s]: the settings' ``t_end``, else the end of the command."""
        return self.system.command.t_end if self.settings.t_end is None else self.settings.t_end

    @property
    def samples(self) -> int:
        """Output samples of the run."""
        return int(self.t_end / self.settings.dt_out) + 1


def _case_of(d: tuple[float, ...]) -> int | None:
    """The Table 3 case with exactly these diameters, if any."""
    return next((n for n, c in cases().items() if (c.d1, c.d2, c.d3, c.d4) == d), None)


def paper_rig(diameters: tuple[float, ...], load: str) -> Rig:
    """The paper's rig (Tables 1-4) with these diameters [m] and Table 4's ``load``; for three stages
    the three-stage verification rig (:data:`dathc.model.tables.THREE_STAGE`, load F1 only).

    Raises
    ------
    InputError
        A load not in Table 4 (field ``load``), a three-stage rig under another load than F1, a
        cylinder of four or more stages (no rig of the paper has one: give a system file).
    """
    from dathc.model import rigs

    try:
        name = canonical_load(load)
    except ValueError as exc:
        raise InputError("load", str(exc)) from None
    n = len(diameters) // 2
    try:
        if n == 2:  # the paper's rig (Tables 1-4) exists for two stages; other N take the three-stage rig's
            sp = rigs.paper_rig((diameters[0], diameters[1], diameters[2], diameters[3]), name)
            case = _case_of(diameters)
            origin: dict[str, Any] = {"case": case, "load": name} if case else {"load": name}
            what = f"Table 3 case {case}" if case else "this cylinder"
            return Rig(sp, SolverSettings(), origin, f"the paper's rig, {what}, load {name}")
        if n == 3:
            if name != THREE_STAGE.load:
                raise InputError(
                    "load",
                    f"load: the three-stage rig carries load {THREE_STAGE.load} only (its barrel hinge is moved "
                    f"for that beam); choose {THREE_STAGE.load}, or give a system file for another beam",
                )
            sp = rigs.three_stage_rig(diameters)
            return Rig(sp, SolverSettings(), {"load": name}, "the three-stage rig, load F1")
    except DesignError as exc:
        raise InputError("diameters", str(exc)) from None
    raise InputError(
        "diameters",
        f"diameters: the paper's rigs have two or three stages, this cylinder {n}; give a system file with its "
        "strokes and masses to simulate it (its check needs none)",
    )


def file_rig(text: str) -> Rig:
    """The rig a system file describes, given as text.

    Raises
    ------
    InputError
        Field ``system``: the message :func:`dathc.io.config.system_file_from_dict` gives the CLI
        (``cylinder.d4: 250 mm must be smaller than ...``), with the key path it names.
    """
    data = parse_toml_text(text, "system")
    try:
        loaded = system_file_from_dict(data)
    except RecursionError:
        raise InputError("system", "system: the input is nested too deeply") from None
    except ValueError as exc:  # ConfigError, and DesignError from a component
        raise _file_error("system", exc) from None
    return Rig(loaded.system, loaded.settings, dict(loaded.origin), "a system file given to the web checker")


def requirements_rig(text: str, diameters: tuple[float, ...]) -> Rig:
    """The rig of a design search: the requirements file given as text, with the cylinder
    ``diameters`` [m]; exactly what ``dathc design --verify`` simulates (:func:`dathc.design.verify.rig`).

    Raises
    ------
    InputError
        Field ``requirements``: the message ``dathc design`` gives for the file
        (:func:`dathc.design.requirements.requirements_from_dict`: ``beam.foo: unknown key; ...``),
        with the key path it names. Field ``diameters``: not 2N diameters for the file's ``stages``.
    """
    from dathc.design.requirements import requirements_from_dict
    from dathc.design.verify import describe, rig

    data = parse_toml_text(text, "requirements")
    try:
        req = requirements_from_dict(data)
    except RecursionError:
        raise InputError("requirements", "requirements: the input is nested too deeply") from None
    except ValueError as exc:  # ConfigError, with pydantic's errors in one line
        raise _file_error("requirements", exc) from None
    try:
        system = rig(req, *diameters)
    except DesignError as exc:
        where = _diameter_field(str(exc), len(diameters))
        raise (InputError(where, str(exc)) if where else _file_error("requirements", exc)) from None
    n = req.n_stages
    what = describe(req).removeprefix("simulated the requirements' rig: ").removeprefix(f"{n} stages, ")
    return Rig(system, SolverSettings(), {}, f"the requirements' rig (dathc design --verify), {n} stages, {what}")


def _within_limits(rig: Rig, t_end: float | None, file_field: str | None) -> Rig:
    """The rig with the request's ``t_end`` [s] (if given); its stop time and samples within the web's limits.

    ``file_field`` is the request field of the file the rig came from (``"system"``, ``"requirements"``),
    None for the paper's rig: a limit the file's own keys break is reported at that field and key.
    """
    if t_end is not None:
        if isinstance(t_end, bool) or not isinstance(t_end, int | float) or not math.isfinite(t_end) or t_end <= 0:
            raise InputError("t_end", f"t_end: {t_end!r} must be a finite time in s greater than zero")
        rig = replace(rig, settings=replace(rig.settings, t_end=float(t_end)))
        field_, name = "t_end", "t_end"
    elif rig.settings.t_end is not None:  # only a system file has [solver]
        field_, name = "system", "solver.t_end"
    elif file_field is not None:
        field_, name = file_field, _COMMAND_END[file_field]
    else:
        field_, name = "t_end", "t_end"
    if rig.t_end > T_END_MAX:
        what = "the command ends at " if name in _COMMAND_END.values() else ""
        raise InputError(
            field_,
            f"{name}: {what}{rig.t_end:g} s, longer than the web checker simulates (at most {T_END_MAX:g} s)",
            key=name if field_ != "t_end" else None,
        )
    if rig.samples > MAX_SAMPLES:
        dt, from_system = rig.settings.dt_out, file_field == "system"
        raise InputError(
            "system" if from_system else field_,
            f"solver.dt_out: {dt:g} s over {rig.t_end:g} s gives {rig.samples} samples, at most {MAX_SAMPLES}; "
            f"give a dt_out of at least {rig.t_end / (MAX_SAMPLES - 1):.3g} s or a shorter time",
            key="solver.dt_out" if from_system else None,
        )
    return rig


def _check_sources(
    load: str | None, diameters: Sequence[Any] | None, system: str | None, requirements: str | None
) -> None:
    """Exactly one source of the rig: a system file, a requirements file with diameters, or the paper's rig.

    Raises
    ------
    InputError
        A contradictory combination, naming the field and the rule.
    """
    if system is not None and requirements is not None:
        raise InputError("requirements", "requirements: give either a requirements file or a system file, not both")
    if system is not None and (load is not None or diameters is not None):
        raise InputError("system", "system: give either a system file or the load and diameters, not both")
    if requirements is not None and load is not None:
        raise InputError(
            "load", "load: only for the paper's rig, not with requirements (a requirements file has its own [beam])"
        )
    if requirements is not None and diameters is None:
        raise InputError(
            "diameters", "diameters: a requirements file needs the cylinder's 2N diameters (d1 .. d2N, N = stages)"
        )


def build_rig(
    load: str | None,
    diameters: Sequence[Any] | None,
    system: str | None,
    t_end: float | None = None,
    requirements: str | None = None,
) -> Rig:
    """The rig of a request: a system file's text, a requirements file's text with diameters, or the
    paper's rig with a load and diameters.

    Parameters
    ----------
    load : str or None
        Table 4 load (default F1); only for the paper's rig.
    diameters : sequence or None
        2N diameters (mm, or text with a unit); default Table 3's case 8; required with
        ``requirements`` (2N for its ``stages``); not with ``system``.
    system : str or None
        A system file's text (TOML).
    t_end : float or None
        Stop time [s]; default the file's ``[solver] t_end``, else the end of the command.
    requirements : str or None
        A requirements file's text (TOML, as ``dathc init --design`` writes): the rig of
        ``dathc design --verify`` with the cylinder ``diameters``.

    Raises
    ------
    InputError
        One line naming the field and the rule.
    """
    _check_sources(load, diameters, system, requirements)
    if system is not None:
        return _within_limits(file_rig(system), t_end, "system")
    if diameters is None:
        c = cases()[EXAMPLE_CASE]
        d: tuple[float, ...] = (c.d1, c.d2, c.d3, c.d4)
    else:
        d = read_diameters(diameters)
    if requirements is not None:
        return _within_limits(requirements_rig(requirements, d), t_end, "requirements")
    return _within_limits(paper_rig(d, EXAMPLE_LOAD if load is None else load), t_end, None)
