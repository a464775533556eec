"""One declaration per component parameter: its unit, range, default, documentation and source.

A parameter class declares each field with :func:`param`; the declaration (a :class:`Declared`,
stored in the field's metadata) is the one place its knowledge lives. Generated from it:

* the system-file key and its :class:`~dathc.units.Spec` (:func:`specs`, read by
  :mod:`dathc.io.config_keys`): kind, SI and display unit, range, doc (``"meaning; source"``) and
  example (the default);
* the class docstring's numpydoc ``Attributes`` section (:func:`documented`) and the parameter table
  ``docs/parameters.md`` (:mod:`dathc.report.paramdoc`);
* the packed scalars of the compiled model (``packed=True``, :mod:`dathc.model.packing`) and the
  load-holding valve's named block (:mod:`dathc.model.components.load_holding`);
* the solver's stiffness hints (``stiff=+1``: a larger value is stiffer, ``-1``: a smaller one is);
* a system file's derived default (``derived=``, a :class:`Derivation`: the keys it follows, the rule in
  words and the function), read by :mod:`dathc.io.config_keys` (``DERIVED``), the example writer and the docs.

Nothing here touches pint or numba: building a :class:`~dathc.units.Spec` is plain Python.
"""

from __future__ import annotations

import dataclasses
import inspect
import textwrap
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass
from typing import Any, TypeVar

from dathc.units import Spec

__all__ = [
    "KEY",
    "QUANTITIES",
    "Declared",
    "Derivation",
    "declared",
    "default_of",
    "documented",
    "param",
    "specs",
    "stiff_fields",
]

KEY = "dathc"
"""The key of a field's metadata that holds its :class:`Declared`."""

QUANTITIES: dict[str, tuple[str, str]] = {
    "Pa": ("a pressure", "[mass] / [length] / [time] ** 2"),
    "m": ("a length", "[length]"),
    "m^3": ("a volume", "[length] ** 3"),
    "m^3/s": ("a flow", "[length] ** 3 / [time]"),
    "m^3/s/Pa": ("a flow-pressure gradient", "[length] ** 4 * [time] / [mass]"),
    "s": ("a time", "[time]"),
    "": ("a plain number", ""),
    "N": ("a force", "[length] * [mass] / [time] ** 2"),
    "kg": ("a mass", "[mass]"),
    "N*s/m": ("a damping coefficient", "[mass] / [time]"),
    "N/m": ("a stiffness", "[mass] / [time] ** 2"),
    "rad": ("an angle", "angle"),
    "m/s": ("a velocity", "[length] / [time]"),
    "kg*m^2": ("a moment of inertia", "[mass] * [length] ** 2"),
    "N*m/rad": ("a rotational stiffness", "[length] ** 2 * [mass] / [time] ** 2"),
    "N*m*s/rad": ("a rotational damping", "[length] ** 2 * [mass] / [time]"),
    "m^3/rev": ("a displacement", "displacement"),
    "rev/s": ("a shaft speed", "speed"),
}
"""SI unit -> (kind in messages, pint dimensionality or special reading) of every declared quantity."""

_SI_OF_SPEC = {"m^3/rev": "m^3"}
"""The SI unit a :class:`~dathc.units.Spec` names where it differs from the declared one (a
displacement is read as a volume per revolution)."""


@dataclass(frozen=True)
class Derivation:
    """A system file's default that follows other keys unless given (declared with the parameter it derives).

    Attributes
    ----------
    sources : tuple of str
        The keys it follows (``"supply.p_k3"``).
    text : str
        The rule in words, for the resolved file's comment and the docs (``"= supply.p_k3"``).
    rule : callable or None
        ``values -> float`` [SI] from the flat ``{"section.key": SI value}`` mapping of a system file;
        None where the class derives the value itself from a default of None (``beam.J``).
    """

    sources: tuple[str, ...]
    text: str
    rule: Callable[[Mapping[str, float]], float] | None = None


@dataclass(frozen=True)
class Declared:
    """Everything known about one parameter, but its default (the field's own).

    Attributes
    ----------
    unit : str
        SI unit inside (a key of :data:`QUANTITIES`).
    display : str
        Engineering unit of system files, messages and docs (``"MPa"``).
    low, high : float or None
        Physical range [SI] a system file accepts; None: unbounded on that side.
    bounds : str
        ``"[]"``, ``"(]"``, ``"[)"`` or ``"()"``: whether ``low`` and ``high`` are allowed.
    meaning : str
        Meaning and symbol in a few words (``"main-stage setting p_mk"``).
    source : str
        ``"Table 1"`` (the paper) or ``"assumed: <reason>"``.
    doc : str
        The full description: symbol, meaning, SI unit and source with its reasoning.
    note : str
        Said after the range in messages (``"(gauge)"``).
    percent : bool
        A plain number that also accepts ``"95 %"``.
    stiff : int
        +1 when a larger value makes the system stiffer, -1 when a smaller one does, 0 neither.
    packed : bool
        Whether the compiled model reads the field as it is (a packed scalar or block slot).
    keys : tuple of (str, str)
        A stage tuple's two-stage system-file keys, each with its brief (``("d1", "barrel bore; Table 3")``):
        element ``i`` of the tuple for two stages. Empty for a scalar field.
    derived : Derivation or None
        The default a system file derives from other keys unless the key is given; None: the plain default.
    """

    unit: str
    display: str
    low: float | None
    high: float | None
    bounds: str
    meaning: str
    source: str
    doc: str
    note: str = ""
    percent: bool = False
    stiff: int = 0
    packed: bool = False
    keys: tuple[tuple[str, str], ...] = ()
    derived: Derivation | None = None

    @property
    def kind(self) -> str:
        """The quantity's name in messages (``"a pressure"``)."""
        return QUANTITIES[self.unit][0]

    @property
    def brief(self) -> str:
        """``"meaning; source"``: the system file's comment and the spec's doc."""
        return f"{self.meaning}; {self.source}"

    def spec(self, example: float | None = None) -> Spec:
        """The system-file spec of the parameter, with ``example`` [SI]."""
        kind, dimension = QUANTITIES[self.unit]
        si = _SI_OF_SPEC.get(self.unit, self.unit)
        return Spec(
            kind, dimension, self.display, si, self.brief, self.low, self.high, self.bounds, self.note, self.percent,
            example,
        )  # fmt: skip


def param(
    default: Any = MISSING,
    *,
    unit: str,
    meaning: str,
    source: str,
    doc: str,
    low: float | None = None,
    high: float | None = None,
    bounds: str = "[]",
    display: str | None = None,
    note: str = "",
    percent: bool = False,
    stiff: int = 0,
    packed: bool = False,
    keys: tuple[tuple[str, str], ...] = (),
    derived: Derivation | None = None,
) -> Any:
    """A dataclass field with its one declaration (:class:`Declared`) as metadata.

    ``display`` defaults to the SI unit; ``default`` may be left out (a field the caller must give).
    """
    if unit not in QUANTITIES:
        raise ValueError(f"param: unit {unit!r} is not a declared quantity (see QUANTITIES)")
    if stiff not in (-1, 0, 1):
        raise ValueError(f"param: stiff = {stiff!r} must be -1, 0 or +1")
    d = Declared(
        unit,
        unit if display is None else display,
        low,
        high,
        bounds,
        meaning,
        source,
        doc,
        note,
        percent,
        stiff,
        packed,
        keys,
        derived,
    )
    return dataclasses.field(default=default, metadata={KEY: d})


def declared(cls: type) -> dict[str, Declared]:
    """Field name -> :class:`Declared` of every declared field of a parameter class, in field order."""
    return {f.name: f.metadata[KEY] for f in dataclasses.fields(cls) if KEY in f.metadata}  # type: ignore[arg-type]


def default_of(cls: type, name: str) -> Any:
    """The default of field ``name`` of ``cls`` (``MISSING`` when it has none)."""
    f = next(f for f in dataclasses.fields(cls) if f.name == name)  # type: ignore[arg-type]
    return f.default


def specs(cls: type) -> dict[str, Spec]:
    """The spec of every declared field (a stage tuple's: of each element), the example its default
    (when a number)."""
    out = {}
    for name, d in declared(cls).items():
        value = default_of(cls, name)
        example = float(value) if isinstance(value, int | float) and not isinstance(value, bool) else None
        out[name] = d.spec(example)
    return out


_T = TypeVar("_T")


def _type_text(annotation: object) -> str:
    text = str(annotation)
    if text.startswith("tuple["):
        return "tuple of float"
    return text.replace(" | None", " or None")


def documented(cls: type[_T]) -> type[_T]:
    """Class decorator: append the numpydoc ``Attributes`` section generated from the declarations."""
    lines = ["", "", "Attributes", "----------"]
    for f in dataclasses.fields(cls):  # type: ignore[arg-type]
        if KEY in f.metadata:
            lines.append(f"{f.name} : {_type_text(f.type)}")
            lines += textwrap.wrap(f.metadata[KEY].doc, 96, initial_indent="    ", subsequent_indent="    ")
    cls.__doc__ = inspect.cleandoc(cls.__doc__ or "") + "\n".join(lines)
    return cls


def stiff_fields(cls: type) -> dict[str, int]:
    """Field name -> sense (+1/-1) of every field of ``cls`` declared ``stiff``."""
    return {name: d.stiff for name, d in declared(cls).items() if d.stiff}
