"""The keys of a system file: for every component table, each field's kind, display unit, range and doc.

Used by :mod:`dathc.io.config` to read and write system files, by :mod:`dathc.report.paramdoc` for the
parameter table and by the requirements file for the keys they share; kept apart so the schema
reads as one table.

Both load-holding valves are of one kind, chosen by ``[load_holding] valve``
(:data:`LOAD_HOLDING_KEYS`, the kinds :data:`VALVES`); each kind has its own table of the same name
(``[counterbalance]``, the paper's valve and the default, or ``[pilot_check]``).

The cylinder's stage tuples also have list keys (:data:`STAGE_LISTS`: ``diameters``, ``strokes``, ...),
whose every element takes the spec of the two-stage key it generalises (``d1``, ``x1max``, ...).

Every key of a component table is generated from its field's one declaration
(:func:`dathc.model.components._param.param`: unit, physical range, default, doc and source); each
example is the key's default in the paper's rig, built on first use (:data:`SECTIONS` is lazy).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, MutableMapping
from dataclasses import MISSING, dataclass, fields, replace
from typing import TypeVar

from dathc.model.components._param import Derivation, declared
from dathc.model.components.beam import BeamParameters, moment_of_inertia
from dathc.model.components.cylinder import TWO_STAGE_KEYS, CylinderParameters
from dathc.model.components.load_holding import KINDS
from dathc.model.components.load_holding import OPENINGS as _OPENINGS
from dathc.model.components.registry import COMPONENTS
from dathc.model.nstage import STAGES_MAX
from dathc.units import Spec, format_value

__all__ = [
    "DERIVED",
    "EXAMPLE_CASE",
    "EXAMPLE_LOAD",
    "LOAD_HOLDING_DEFAULT",
    "LOAD_HOLDING_KEYS",
    "SECTIONS",
    "SOLVER_KEYS",
    "STAGE_LISTS",
    "TOP_KEYS",
    "VALVES",
    "Derivation",
    "derive",
    "Spec",
    "StageList",
    "nstage_cylinder_keys",
]

EXAMPLE_CASE = 8
"""Table 3 case of the default cylinder and of the example file."""
EXAMPLE_LOAD = "F1"
"""Table 4 load of the default beam and of the example file."""

_CLASSES: dict[str, type] = dict(COMPONENTS)
"""The component tables in file order, each with the class whose field declarations give its keys."""

_V = TypeVar("_V")


class _Lazy(MutableMapping[str, _V]):
    """A mapping of known keys whose values are built on first use (no tables, pint or numba at
    import). Setting or deleting an entry (a test's monkeypatch) replaces the built value."""

    def __init__(self, names: tuple[str, ...], build: Callable[[str], _V]) -> None:
        self._names, self._build = list(names), build
        self._built: dict[str, _V] = {}

    def __getitem__(self, name: str) -> _V:
        if name not in self._names:
            raise KeyError(name)
        if name not in self._built:
            self._built[name] = self._build(name)
        return self._built[name]

    def __setitem__(self, name: str, value: _V) -> None:
        if name not in self._names:
            self._names.append(name)
        self._built[name] = value

    def __delitem__(self, name: str) -> None:
        self._names.remove(name)
        self._built.pop(name, None)

    def __iter__(self) -> Iterator[str]:
        return iter(tuple(self._names))

    def __len__(self) -> int:
        return len(self._names)

    def __repr__(self) -> str:
        return f"{{{', '.join(repr(n) for n in self._names)}}}"


def _examples(section: str) -> dict[str, float]:
    """The example of every key of a section: its default in the paper's rig (case 8, load F1)."""
    values = class_defaults(section)
    if section == "cylinder":
        values.update(case_defaults(EXAMPLE_CASE))
    if section == "beam":
        values.update(load_defaults(EXAMPLE_LOAD))
        values["J"] = BeamParameters(**load_defaults(EXAMPLE_LOAD)).inertia
    return values


def _section_specs(section: str) -> dict[str, Spec]:
    """The keys of a component table, generated from its class's declarations (:func:`param`); a stage
    tuple of the cylinder gives its two-stage keys (``d1``-``d4``, ``x1max``, ...)."""
    examples = _examples(section)
    out: dict[str, Spec] = {}
    for name, d in declared(_CLASSES[section]).items():
        for key, brief in d.keys or ((name, d.brief),):
            out[key] = replace(d.spec(examples.get(key)), doc=brief)
    return out


SECTIONS: Mapping[str, dict[str, Spec]] = _Lazy(tuple(_CLASSES), _section_specs)
"""Every key of every component table, in file order, with its range [SI]."""


COMMAND_TIME = Spec("a time", "[time]", "s", "s", "time of a command point", 0.0, 1e5)
"""A ``[command] points`` time: seconds when bare (the documented pair form ``[time, command]``)."""
COMMAND_VALUE = Spec("a command", "", "", "", "PDCV command [-], -1 .. 1", percent=True)
"""A ``[command] points`` command; its range [-1, 1] is checked by :class:`~dathc.model.system.CommandProfile`."""
MAX_POINTS = 10_000
"""Most points in ``[command] points`` (a 100 s profile sampled every 10 ms)."""
SOLVER: dict[str, Spec] = {
    "rtol": Spec("a plain number", "", "", "", "relative tolerance of the integrator (CVODE)"),
    "dt_out": Spec("a time", "[time]", "s", "s", "output sampling", 0.0, 0.01 + 1e-15, "(]", example=0.01),
    "t_end": Spec("a time", "[time]", "s", "s", "stop time", 0.0, 1e5, "(]", example=100.0),
}
"""Keys of ``[solver]``; ``rtol``'s range is the solver's converged range (:data:`dathc.solvers.driver.RTOL_MIN`)."""

SOLVER_KEYS = tuple(SOLVER)
ORIGIN_KEYS = ("version", "case", "load")
"""Keys of ``[dathc]``: the version that wrote the file and the paper run it came from."""

VALVES: tuple[str, ...] = tuple(KINDS)
"""The kinds of load-holding valve (:data:`dathc.model.components.load_holding.KINDS`); each is also the
name of its table (``[pilot_check]``)."""
LOAD_HOLDING_DEFAULT = "counterbalance"
"""The kind of a file without ``[load_holding] valve``: the paper's counterbalance valve."""
LOAD_HOLDING_KEYS = ("valve", "opening")
"""Keys of ``[load_holding]``: ``valve``, the kind of both load-holding valves (one of :data:`VALVES`), and
``opening``, the counterbalance valve's opening law (one of :data:`OPENINGS`)."""
OPENINGS: tuple[str, ...] = _OPENINGS
"""The counterbalance valve's opening laws (:data:`dathc.model.components.load_holding.OPENINGS`): ``"as_built"``,
the default (pilot chamber and poppet), and ``"lagged"``, a regularisation that filters the valve away."""
_FIRST_VALVE = next(s for s in SECTIONS if s in VALVES)
TOP_KEYS = tuple(
    k for s in ("dathc", *SECTIONS, "command", "solver") for k in (("load_holding", s) if s == _FIRST_VALVE else (s,))
)
"""Every table of a system file, in file order; ``[load_holding]`` stands before the valves' tables."""
_SYSTEM_KEYS = {"command": "command.points", "holding": "load_holding.valve", "opening": "load_holding.opening"}
"""The fields of :class:`~dathc.model.system.SystemParameters` that are not component tables, and the
key that reaches each."""


def _derivations() -> dict[str, Derivation]:
    """Every declared derivation (:class:`~dathc.model.components._param.Derivation`), by key path, in file order."""
    return {
        f"{section}.{name}": d.derived
        for section, cls in _CLASSES.items()
        for name, d in declared(cls).items()
        if d.derived is not None
    }


DERIVED: dict[str, Derivation] = {key: d for key, d in _derivations().items() if d.rule is not None}
"""Derived defaults of a system file, each declared with the parameter it derives (``param(derived=...)``);
with the paper's values each rule gives the class default exactly."""


def derive(key: str, values: Mapping[str, float]) -> float:
    """The derived default of ``key`` (a key of :data:`DERIVED`) [SI] from the flat ``{"section.key": SI}`` values."""
    rule = DERIVED[key].rule
    if rule is None:  # pragma: no cover - DERIVED holds only rules
        raise KeyError(f"{key}: derived by its class, not by a rule")
    return rule(values)


J_RULE = _derivations()["beam.J"].text
"""The documented derivation of ``beam.J``, declared with it (the class derives J itself when it is None:
:func:`dathc.model.components.beam.moment_of_inertia`)."""


def case_defaults(case: int) -> dict[str, float]:
    """Cylinder diameters [m] of Table 3's ``case``."""
    from dathc.model.tables import case as table_case

    c = table_case(case)
    return {"d1": c.d1, "d2": c.d2, "d3": c.d3, "d4": c.d4}


def load_defaults(load: str) -> dict[str, float]:
    """Beam geometry [m] and weight [N] of Table 4's ``load``."""
    from dathc.model.tables import load_geometry

    return dict(load_geometry(load))


def class_defaults(section: str) -> dict[str, float]:
    """The dataclass defaults of a section's fields (fields without a default left out)."""
    out: dict[str, float] = {}
    if section == "cylinder":  # the two-stage keys of the file (the class holds stage tuples)
        for _, names, values in TWO_STAGE_KEYS:
            out.update(zip(names, values, strict=True))
    for f in fields(_CLASSES[section]):
        if isinstance(f.default, tuple):
            continue
        if f.default is not MISSING and f.default is not None:
            out[f.name] = float(f.default)  # type: ignore[arg-type]
    return out


@dataclass(frozen=True)
class StageList:
    """A list-valued key of ``[cylinder]``: one stage tuple of
    :class:`~dathc.model.components.cylinder.CylinderParameters`, outer to inner, for N = 2..6 stages.

    Attributes
    ----------
    spec : Spec
        The rule of every element: that of the two-stage key it generalises (kind, unit, range,
        example), with the list's own doc.
    two_stage : tuple of str
        The two-stage keys that give the same tuple for N = 2 (``("d1", "d2", "d3", "d4")``).
    per_diameter : bool
        True for the diameters (2N values), False for one value per stage (N values).
    default : str
        The default in words, in display units (``"2000 N for stage 1, 1500 N for each inner stage"``).
    follows_n : bool
        Whether the default is given for every N (so it follows the number of diameters); False for
        the strokes and masses, which the class requires for N != 2.
    """

    spec: Spec
    two_stage: tuple[str, ...]
    per_diameter: bool
    default: str
    follows_n: bool

    @property
    def most(self) -> int:
        """Most values the list takes (6 stages)."""
        return 2 * STAGES_MAX if self.per_diameter else STAGES_MAX

    def count_text(self, n: int) -> str:
        """``"6 values (2N diameters, outer to inner)"`` or ``"3 values (one per stage)"`` for ``n`` stages."""
        return f"{2 * n} values (2N diameters, outer to inner)" if self.per_diameter else f"{n} values (one per stage)"


_REQUIRED_FOR_N = ("strokes", "masses")
"""The stage tuples without a default for N != 2 (:class:`CylinderParameters` says so)."""


def _list_default(name: str, pair: tuple[float, float], spec: Spec) -> str:
    first, inner = (format_value(v, spec, digits=6) for v in pair)
    if name in _REQUIRED_FOR_N:
        return f"{first}, {inner} for two stages; required for other N"
    return f"{first} for each stage" if first == inner else f"{first} for stage 1, {inner} for each inner stage"


def _stage_list(name: str) -> StageList:
    """A stage tuple's list key, from its declaration; each element takes its first two-stage key's
    example."""
    d = declared(CylinderParameters)[name]
    spec = replace(SECTIONS["cylinder"][d.keys[0][0]], doc=d.brief)
    keys = tuple(k for k, _ in d.keys)
    if name == "diameters":
        default = f"d1-d4 of Table 3's case {EXAMPLE_CASE} (or the [dathc] case): two stages"
        return StageList(spec, keys, True, default, False)
    values = next(v for n, _, v in TWO_STAGE_KEYS if n == name)
    return StageList(spec, keys, False, _list_default(name, values, spec), name not in _REQUIRED_FOR_N)


STAGE_LISTS: Mapping[str, StageList] = _Lazy(
    tuple(name for name, d in declared(CylinderParameters).items() if d.keys), _stage_list
)
"""The list-valued keys of ``[cylinder]`` (named as the class's stage tuples), in file order; each element
is read with the rule of the two-stage key it generalises (``diameters`` like ``d1``)."""


def nstage_cylinder_keys() -> tuple[str, ...]:
    """The keys of ``[cylinder]`` as a file for N != 2 writes them: each list where its first two-stage
    key stands in :data:`SECTIONS` (``diameters`` for ``d1``), the scalar keys kept."""
    first = {sl.two_stage[0]: name for name, sl in STAGE_LISTS.items()}
    members = {k for sl in STAGE_LISTS.values() for k in sl.two_stage}
    return tuple(first.get(k, k) for k in SECTIONS["cylinder"] if k in first or k not in members)


def all_fields_covered() -> list[str]:
    """Dataclass fields that no system-file key reaches (empty when the schema is complete).

    Every field of :class:`~dathc.model.system.SystemParameters` is a component table of
    :data:`SECTIONS` (with a class in ``_CLASSES``) or is reached by its key of ``_SYSTEM_KEYS``
    (``holding`` by ``load_holding.valve``); every field of a component class is a key of its table.
    A cylinder stage tuple is reached by its list key (:data:`STAGE_LISTS`), and each of its two-stage
    keys must be a key of ``[cylinder]`` too.
    """
    from dathc.model.system import SystemParameters

    own = {"command": ("points",), "load_holding": LOAD_HOLDING_KEYS}
    missing = []
    for f in fields(SystemParameters):
        if f.name in _SYSTEM_KEYS:
            table, key = _SYSTEM_KEYS[f.name].split(".")
            if table not in TOP_KEYS or key not in own.get(table, ()):
                missing.append(f"{f.name} ({_SYSTEM_KEYS[f.name]})")
        elif f.name not in SECTIONS or f.name not in _CLASSES:
            missing.append(f"{f.name} (no [{f.name}] table)")
    for section, cls in _CLASSES.items():
        lists = STAGE_LISTS if section == "cylinder" else {}
        for f in fields(cls):
            if f.name not in SECTIONS.get(section, {}) and f.name not in lists:
                missing.append(f"{section}.{f.name}")
        for name, stage_list in lists.items():
            missing += [f"{section}.{k} ({name})" for k in stage_list.two_stage if k not in SECTIONS[section]]
    return missing


def slender_beam_inertia(b: BeamParameters) -> float:
    """The derived ``beam.J`` [kg m^2] (the class's assumption when J is left out)."""
    from dathc.model.components.beam import geometry

    return moment_of_inertia(b.G, geometry(b).l_g)
