"""Unit parsing at the edges (input files, CLI arguments). SI inside.

One rule for every input: a value is exactly ``<number> [<unit>]``, at most :data:`MAX_TEXT`
characters, with a decimal point (never a comma). The number is read with a regular expression
(never evaluated), the unit with pint's unit parser only (``L/min``, ``N*s/m``, ``kg*m^2``,
``m^3/s``), and the conversion to SI is exact (rational arithmetic, one rounding at the end).
In an input file a dimensional value needs its unit; a bare number is read only for dimensionless
keys, or where the caller names a unit for it (the CLI's diameters: mm). Each rule broken is one
:class:`~dathc.errors.ConfigError` line naming the key.

Rotational speeds take rpm, r/min, rev/min, rev/s, r/s or Hz and are returned in revolutions per
second: a revolution is one turn here, not 2 pi (pint's ``rpm`` is rad/s). A displacement per
revolution takes a volume with an optional ``/rev``, ``/r`` or ``/revolution``. Angles take only
deg, degree, rad, radian or ``°`` (and ``mrad``).
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from decimal import Decimal
from fractions import Fraction
from functools import lru_cache
from typing import Any

from dathc.errors import ConfigError, one_line

MAX_TEXT = 64
"""Longest value text read [characters]; longer text is refused before any parsing."""

SPEED_UNITS: Mapping[str, Fraction] = {
    "rpm": Fraction(1, 60),
    "r/min": Fraction(1, 60),
    "rev/min": Fraction(1, 60),
    "rev/s": Fraction(1),
    "r/s": Fraction(1),
    "hz": Fraction(1),
}
"""Rotational-speed units (case-insensitive) -> revolutions per second per unit [rev/s]."""

ANGLE_UNITS = ("deg", "degree", "degrees", "°", "rad", "radian", "radians", "mrad")
"""The units an angle accepts."""

_NUMBER = r"[-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d{1,3})?"
_VALUE = re.compile(rf"(?P<num>{_NUMBER})[ \t]*(?P<unit>.*)", re.S | re.ASCII)
_FACTOR = r"[A-Za-z_µμΩ°]+(?:[ \t]*(?:\^|\*\*)[ \t]*[-+]?\d)?"
_UNIT = re.compile(rf"{_FACTOR}(?:(?:[ \t]*[*/][ \t]*|[ \t]+){_FACTOR}){{0,7}}", re.ASCII)
_NONFINITE = re.compile(r"[-+]?(?:nan|inf|infinity)\b", re.I)
_PER_REV = re.compile(r"[ \t]*/[ \t]*(?:rev|r|revolution)\Z")
_DIMENSIONLESS_OK = frozenset({"radian", "degree", "milliradian"})
"""Dimensionless pint units allowed inside a compound unit (``N*m/rad``); ``pi`` or ``percent`` are not."""


@dataclass(frozen=True)
class Spec:
    """How one input key is read, checked and written.

    Attributes
    ----------
    kind : str
        Friendly name of the quantity, used in messages (``"a length"``).
    dimension : str
        pint dimensionality the value must have (``"[length]"``); ``""`` for a dimensionless
        number; ``"angle"``, ``"speed"`` (revolutions per second) and ``"displacement"`` (volume per
        revolution) are read specially.
    unit : str
        Display unit: of the example files, the resolved file and the messages (``"mm"``).
    si : str
        SI unit of the value inside (``"m"``).
    doc : str
        Symbol, meaning and source, for the example file's comments.
    low, high : float or None
        Physical range in SI units; None: unbounded on that side.
    bounds : str
        ``"[]"``, ``"(]"``, ``"[)"`` or ``"()"``: whether ``low`` and ``high`` are allowed.
    note : str
        Said after the range in messages, e.g. ``"(gauge)"``.
    percent : bool
        A dimensionless key that also accepts ``"95 %"``.
    example : float or None
        Typical value [SI], shown in the message that asks for a unit.
    """

    kind: str
    dimension: str
    unit: str
    si: str
    doc: str = ""
    low: float | None = None
    high: float | None = None
    bounds: str = "[]"
    note: str = ""
    percent: bool = False
    example: float | None = None

    @property
    def dimensionless(self) -> bool:
        """True for a plain number (no unit, except ``%`` where :attr:`percent`)."""
        return self.dimension in ("", "[]")

    def range_text(self) -> str:
        """The range in display units, e.g. ``"[-0.1, 1] MPa (gauge)"``; ``"any"`` when unbounded."""
        if self.low is None and self.high is None:
            return "any"
        unit = f" {self.unit}" if self.unit else ""
        note = f" {self.note}" if self.note else ""
        if self.low is None:
            return f"at most {_g(to_display(self.high, self))}{unit}{note}"  # type: ignore[arg-type]
        if self.high is None:
            return f"at least {_g(to_display(self.low, self))}{unit}{note}"
        lo, hi = _g(to_display(self.low, self)), _g(to_display(self.high, self))
        return f"{self.bounds[0]}{lo}, {hi}{self.bounds[1]}{unit}{note}"


# --------------------------------------------------------------------------- pint, exact


@lru_cache(maxsize=1)
def registry() -> Any:
    """The shared pint UnitRegistry (floats), for callers that convert values themselves."""
    import pint

    return pint.UnitRegistry()


@lru_cache(maxsize=1)
def _exact() -> Any:
    """A registry with rational magnitudes: conversion factors are exact (``mL`` is 1/10^6 m^3)."""
    import pint

    return pint.UnitRegistry(non_int_type=Fraction)


Dims = tuple[tuple[str, int], ...]
"""A dimensionality as sorted ``(base dimension, exponent)`` pairs: ``(("[length]", 1), ("[time]", -1))``."""

_M, _KG, _S = "[length]", "[mass]", "[time]"
_PI = Fraction("3.1415926535897932384626433832795028841971693993751")
"""pi as pint's default definitions write it, so that a fast factor equals pint's to the last bit."""

_BASE: Mapping[str, tuple[Fraction, dict[str, int]]] = {
    "m": (Fraction(1), {_M: 1}),
    "mm": (Fraction(1, 1000), {_M: 1}),
    "cm": (Fraction(1, 100), {_M: 1}),
    "km": (Fraction(1000), {_M: 1}),
    "um": (Fraction(1, 10**6), {_M: 1}),
    "L": (Fraction(1, 1000), {_M: 3}),
    "l": (Fraction(1, 1000), {_M: 3}),
    "mL": (Fraction(1, 10**6), {_M: 3}),
    "ml": (Fraction(1, 10**6), {_M: 3}),
    "kg": (Fraction(1), {_KG: 1}),
    "g": (Fraction(1, 1000), {_KG: 1}),
    "t": (Fraction(1000), {_KG: 1}),
    "s": (Fraction(1), {_S: 1}),
    "ms": (Fraction(1, 1000), {_S: 1}),
    "min": (Fraction(60), {_S: 1}),
    "h": (Fraction(3600), {_S: 1}),
    "N": (Fraction(1), {_KG: 1, _M: 1, _S: -2}),
    "kN": (Fraction(1000), {_KG: 1, _M: 1, _S: -2}),
    "MN": (Fraction(10**6), {_KG: 1, _M: 1, _S: -2}),
    "Pa": (Fraction(1), {_KG: 1, _M: -1, _S: -2}),
    "kPa": (Fraction(1000), {_KG: 1, _M: -1, _S: -2}),
    "MPa": (Fraction(10**6), {_KG: 1, _M: -1, _S: -2}),
    "GPa": (Fraction(10**9), {_KG: 1, _M: -1, _S: -2}),
    "bar": (Fraction(10**5), {_KG: 1, _M: -1, _S: -2}),
    "mbar": (Fraction(100), {_KG: 1, _M: -1, _S: -2}),
    "J": (Fraction(1), {_KG: 1, _M: 2, _S: -2}),
    "kJ": (Fraction(1000), {_KG: 1, _M: 2, _S: -2}),
    "W": (Fraction(1), {_KG: 1, _M: 2, _S: -3}),
    "kW": (Fraction(1000), {_KG: 1, _M: 2, _S: -3}),
    "rad": (Fraction(1), {}),
    "radian": (Fraction(1), {}),
    "mrad": (Fraction(1, 1000), {}),
    "deg": (_PI / 180, {}),
    "degree": (_PI / 180, {}),
}
"""The common units, each with its exact factor to SI and its dimensionality: read without building
pint's registry (about a second at start-up). Every entry equals pint's own reading of the same name
(tests/unit/foundation/test_units_fast.py); any other name goes to pint."""

_FAST_FACTOR = re.compile(r"([A-Za-z]+)(?:[ \t]*(?:\^|\*\*)[ \t]*([-+]?\d))?")
_FAST_OP = re.compile(r"[ \t]*([*/])[ \t]*")
_DIM_TERM = re.compile(r"(\[[a-z_]+\])(?:[ \t]*\*\*[ \t]*(-?\d+))?")


def _dims(exps: Mapping[str, int]) -> Dims:
    return tuple(sorted((k, int(v)) for k, v in exps.items() if v != 0))


def _fast_unit(text: str) -> tuple[Fraction, Dims] | None:
    """(factor to SI, dimensionality) of a unit text made only of :data:`_BASE` names, ``*``, ``/`` and
    one-digit powers, read left to right as Python and pint read them; None for anything else."""
    factor, exps, pos, op = Fraction(1), dict[str, int](), 0, "*"
    while True:
        m = _FAST_FACTOR.match(text, pos)
        if m is None or m.group(1) not in _BASE:
            return None
        f, d = _BASE[m.group(1)]
        power = int(m.group(2) or 1) * (1 if op == "*" else -1)
        factor *= f**power
        for k, v in d.items():
            exps[k] = exps.get(k, 0) + v * power
        pos = m.end()
        if pos == len(text):
            return factor, _dims(exps)
        o = _FAST_OP.match(text, pos)
        if o is None:
            return None  # implicit multiplication ("N m"): pint's reading
        op, pos = o.group(1), o.end()


@lru_cache(maxsize=64)
def _dimensionality(dimension: str) -> Dims:
    """A pint dimensionality text (``"[mass] / [length] / [time] ** 2"``) as :data:`Dims`."""
    exps: dict[str, int] = {}
    pos, sign, text = 0, 1, dimension.strip()
    while text:
        m = _DIM_TERM.match(text, pos)
        if m is None:
            break
        exps[m.group(1)] = exps.get(m.group(1), 0) + sign * int(m.group(2) or 1)
        pos = m.end()
        if pos == len(text):
            return _dims(exps)
        o = _FAST_OP.match(text, pos)
        if o is None:
            break
        sign, pos = (1 if o.group(1) == "*" else -1), o.end()
    if not text:
        return ()
    return _dims(dict(_exact().get_dimensionality(dimension)))


@lru_cache(maxsize=512)
def _unit(text: str) -> tuple[Fraction, Dims] | None:
    """(factor to SI, dimensionality) of a unit text, or None when pint does not know it.

    The common units are read by :func:`_fast_unit`; any other text goes to pint's unit parser
    only, after :data:`_UNIT` has admitted it (names, ``*``, ``/``, one-digit powers): no number
    and no arithmetic reach pint.
    """
    fast = _fast_unit(text)
    if fast is not None:
        return fast
    return _pint_unit(text)


def _pint_unit(text: str) -> tuple[Fraction, Dims] | None:
    ureg = _exact()
    try:
        names = ureg.parse_units_as_container(text)
        unit = ureg.Unit(names)
    except Exception:
        return None
    for name in names:
        if name not in _DIMENSIONLESS_OK and not ureg.get_dimensionality(name):
            return None  # pi, percent, dozen: numbers, not units
    base = ureg.Quantity(Fraction(1), unit).to_base_units()
    return Fraction(base.magnitude), _dims(dict(unit.dimensionality))


# --------------------------------------------------------------------------- messages


def show(value: Any, limit: int = 40) -> str:
    """A value as it appears in a message: JSON-quoted (escapes newlines), cut to ``limit`` characters."""
    if isinstance(value, str):
        text = value if len(value) <= limit else value[:limit] + "..."
        return one_line(json.dumps(text, ensure_ascii=False))
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**15:
        return f"an integer of {len(str(abs(value))) if abs(value) < 10**4000 else 'over 4000'} digits"
    if isinstance(value, float):
        return repr(value)
    try:
        text = json.dumps(value, ensure_ascii=False)
    except (TypeError, ValueError):
        text = repr(value)
    return one_line(text if len(text) <= limit else text[:limit] + "...")


def _g(v: float) -> str:
    return _number_text(v, 6)


def _units_hint(spec: Spec) -> str:
    if spec.dimension == "speed":
        return " (rpm, r/min, rev/min, rev/s, r/s or Hz)"
    if spec.dimension == "angle":
        return " (deg, degree, rad, radian or °)"
    if spec.dimensionless:
        return ' (or a percentage such as "95 %")' if spec.percent else " (no unit)"
    return ""


def example_text(spec: Spec) -> str:
    """The typical value in the display unit, quoted: ``"58.4 kN"``."""
    mag = to_display(spec.example, spec) if spec.example is not None else 1.0
    num = _number_text(mag, 3)
    return f'"{num} {spec.unit}"' if spec.unit else num


# --------------------------------------------------------------------------- reading


def _unreadable(value: Any, spec: Spec, key: str) -> ConfigError:
    form = "a plain number" if spec.dimensionless else "a number and its unit"
    return ConfigError(
        f"{key}: expected {spec.kind}{_units_hint(spec)} such as {example_text(spec)}, written as {form} "
        f"(no arithmetic), got {show(value)}"
    )


def _factor(unit: str, spec: Spec, key: str, value: Any) -> Fraction:
    """SI factor of ``unit`` for a value of ``spec``; raises when the unit is not of its kind."""
    wrong = ConfigError(f"{key}: expected {spec.kind}{_units_hint(spec)}, got {show(value)}")
    if spec.dimension == "speed":
        f = SPEED_UNITS.get(re.sub(r"[ \t]+", "", unit).lower())
        if f is None:
            raise wrong
        return f
    if spec.dimensionless:
        if spec.percent and unit in ("%", "percent"):
            return Fraction(1, 100)
        raise wrong
    if spec.dimension == "angle" and unit not in ANGLE_UNITS:
        raise wrong
    if spec.dimension == "displacement":
        unit = _PER_REV.sub("", unit)
    if not _UNIT.fullmatch(unit):
        raise _unreadable(value, spec, key)
    info = _unit(unit)
    if info is None:
        raise ConfigError(f"{key}: unknown unit {show(unit)} in {show(value)}")
    factor, dims = info
    want = (
        "[length] ** 3" if spec.dimension == "displacement" else ("" if spec.dimension == "angle" else spec.dimension)
    )
    if dims != _dimensionality(want):
        raise wrong
    return factor


def _magnitude(value: Any, spec: Spec, key: str) -> tuple[Fraction, str]:
    """(exact number, unit text) of a value, after the length, comma and form rules."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise ConfigError(f"{key}: expected {spec.kind}{_units_hint(spec)}, got {show(value)}")
    if isinstance(value, int):
        if abs(value) > 10**308:
            raise ConfigError(f"{key}: {show(value)} is too large (beyond the floating-point range)")
        return Fraction(value), ""
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ConfigError(f"{key}: {value!r} is not finite")
        return Fraction(value), ""
    if len(value) > MAX_TEXT:
        raise ConfigError(
            f"{key}: a text of {len(value)} characters is too long for a value (at most {MAX_TEXT}); "
            f"write a number and a unit, such as {example_text(spec)}"
        )
    text = re.sub(r"\s+", " ", value.strip())  # a no-break or thin space reads as a space
    if "," in text:
        raise ConfigError(
            f"{key}: {show(value)} contains a comma; use a decimal point ({show(text.replace(',', '.'))}) "
            "and no thousands separator"
        )
    if _NONFINITE.match(text):
        raise ConfigError(f"{key}: {show(value)} is not finite")
    m = _VALUE.fullmatch(text)
    if not m:
        raise _unreadable(value, spec, key)
    num = m.group("num")
    if not math.isfinite(float(num)):
        raise ConfigError(f"{key}: {show(value)} is too large (beyond the floating-point range)")
    return Fraction(num), m.group("unit")


def _si(value: Any, spec: Spec, key: str, bare_unit: str | None) -> float:
    mag, unit = _magnitude(value, spec, key)
    if not unit:
        if spec.dimensionless:
            return float(mag)
        if bare_unit is None:
            raise ConfigError(f"{key}: give a unit, for example {example_text(spec)}")
        unit = bare_unit
    try:
        out = float(mag * _factor(unit, spec, key, value))
    except OverflowError:
        raise ConfigError(f"{key}: {show(value)} is too large (beyond the floating-point range)") from None
    if not math.isfinite(out):
        raise ConfigError(f"{key}: {show(value)} is too large (beyond the floating-point range)")
    return out


def check_range(v: float, spec: Spec, key: str) -> float:
    """Raise :class:`ConfigError` unless ``v`` [SI] lies in the spec's range; return ``v``.

    The message names the key, the value and the range in display units:
    ``fluid.p_tank: 1000 MPa must lie in [-0.1, 1] MPa (gauge)``.
    """
    lo, hi = spec.low, spec.high
    ok_lo = lo is None or (v >= lo if spec.bounds[0] == "[" else v > lo)
    ok_hi = hi is None or (v <= hi if spec.bounds[1] == "]" else v < hi)
    if ok_lo and ok_hi:
        return v
    unit = f" {spec.unit}" if spec.unit else ""
    shown = f"{_g(to_display(v, spec))}{unit}"
    if not ok_lo and lo == 0.0:
        rule = "must be greater than zero" if spec.bounds[0] == "(" else "must not be negative"
        rule += f" (range {spec.range_text()})" if hi is not None else ""
    else:
        rule = (
            f"must lie in {spec.range_text()}" if lo is not None and hi is not None else f"must be {spec.range_text()}"
        )
    raise ConfigError(f"{key}: {shown} {rule}")


def read_value(value: Any, spec: Spec, key: str, *, bare_unit: str | None = None, check: bool = True) -> float:
    """One input value in SI: ``<number> [<unit>]``, or a TOML number.

    Parameters
    ----------
    value : str, int or float
        ``"220 mm"``, ``"21 MPa"``, ``"1500 rpm"``, ``"45 mL/rev"``, ``"90 deg"``; a number.
    spec : Spec
        Kind, unit and range of the key.
    key : str
        Key path for messages (``"cylinder.d1"``).
    bare_unit : str or None
        Unit of a bare number of a dimensional key; None (input files): a bare number is refused.
    check : bool
        Check the spec's range.

    Returns
    -------
    float
        The value in SI units (rotational speed in rev/s).

    Raises
    ------
    ConfigError
        One line naming ``key`` and the rule: too long, a comma, not ``<number> [<unit>]``, an
        unknown unit or one of the wrong kind, a bare dimensional number, not finite, out of range.
    """
    out = _si(value, spec, key, bare_unit)
    return check_range(out, spec, key) if check else out


# --------------------------------------------------------------------------- writing


def _display_factor(spec: Spec) -> Fraction:
    if spec.dimension == "speed":
        return SPEED_UNITS[spec.unit.lower()]
    if spec.dimensionless or not spec.unit:
        return Fraction(1)
    info = _unit(_PER_REV.sub("", spec.unit))
    if info is None:  # pragma: no cover - the specs name known units
        raise ValueError(f"unknown display unit {spec.unit!r}")
    return info[0]


def to_display(v: float, spec: Spec) -> float:
    """A value [SI] in the spec's display unit."""
    return float(Fraction(v) / _display_factor(spec))


def _number_text(mag: float, digits: int) -> str:
    s = f"{mag:.{digits}g}"
    if "e" not in s:
        return s
    if 1e-4 <= abs(mag) < 1e6:
        return format(Decimal(s), "f")
    mant, exp = s.split("e")
    return f"{mant}e{int(exp)}"


def format_value(v: float, spec: Spec, *, digits: int = 17) -> str:
    """A value [SI] as input text in its display unit: ``"45 mL"``, ``"1500 rpm"``, ``"0.95"``.

    The shortest text (at most ``digits`` significant digits) that reads back through
    :func:`read_value` to exactly ``v``; with fewer than 17 digits and none exact, the
    ``digits``-digit text (for examples and docs). With 17 digits and none exact, the SI repr
    (``"2.2500000000000003e-09 m^3/s/Pa"``), which always reads back exactly.
    """
    if spec.dimensionless:
        return repr(float(v))
    mag = to_display(v, spec)
    for p in range(1, digits + 1):
        text = f"{_number_text(mag, p)} {spec.unit}"
        try:
            if _si(text, spec, "value", None) == v:
                return text
        except ConfigError:  # pragma: no cover - a display unit always reads
            break
    if digits < 17:
        return f"{_number_text(mag, digits)} {spec.unit}"
    return f"{v!r} {spec.si}"


# --------------------------------------------------------------------------- CLI


_CLI_LENGTH = Spec("a length", "[length]", "mm", "m", example=0.22)


def parse_quantity(text: str | float | int, dimension: str, default_unit: str, field: str) -> float:
    """Parse a value with an optional unit (a bare number takes ``default_unit``) and return SI.

    The rules of :func:`read_value` (no comma, no arithmetic, at most :data:`MAX_TEXT` characters);
    ``dimension`` is a pint dimensionality such as ``"[length]"``. No range check.

    Raises
    ------
    ConfigError
        (a ValueError) one line naming ``field`` and the rule.
    """
    spec = Spec(f"a {dimension.strip('[]') or 'number'}", dimension, default_unit, "", example=None)
    return read_value(text, spec, field, bare_unit=default_unit, check=False)


def parse_length(text: str | float, field: str, default_unit: str = "mm") -> float:
    """A length [m] from ``"220"`` (mm by default: the CLI's convention), ``"220mm"``, ``"0.22m"``.

    Raises
    ------
    ConfigError
        One line naming ``field``: ``d1: "220,5" contains a comma; use a decimal point ...``.
    """
    spec = _CLI_LENGTH if default_unit == "mm" else Spec("a length", "[length]", default_unit, "m")
    return read_value(text, spec, field, bare_unit=default_unit, check=False)
