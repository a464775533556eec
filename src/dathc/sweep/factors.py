"""The factors of a sweep: a discrete choice, a range, a distribution or a standard series.

Each factor maps a number ``u`` in [0, 1) (a column of the sampling design) to a value [SI], and
gives its levels for a grid. Read from the sweep file's ``[factors]`` table by
:func:`read_factor`; every value through :func:`dathc.units.read_value` with the key's spec.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.errors import ConfigError
from dathc.io.tomlfile import quote_key
from dathc.sweep.keys import Base, Target
from dathc.sweep.keys import not_acting as _not_acting
from dathc.units import check_range, format_value, read_value, show

SERIES = ("GB/T 2348",)
"""The standard series a diameter factor may take (:mod:`dathc.model.standards`)."""
DISTRIBUTIONS = ("normal", "uniform")
GRID_LEVELS = 3
"""Levels of a range in a grid when ``levels`` is not given."""
MAX_LEVELS = 10_000
_KEYS = ("values", "low", "high", "levels", "distribution", "mean", "sd", "series")


@dataclass(frozen=True)
class Factor:
    """One factor of a sweep.

    Attributes
    ----------
    target : Target
        The system-file value it sets.
    kind : str
        ``"values"`` (a discrete choice, also a series), ``"range"`` (uniform between low and high) or
        ``"normal"``.
    values : tuple of float
        The choices [SI] (``"values"``).
    low, high : float
        The range [SI] (``"range"``).
    mean, sd : float
        The normal distribution [SI] (``"normal"``).
    levels : int
        Levels of a range in a grid.
    """

    target: Target
    kind: str
    values: tuple[float, ...] = ()
    low: float = math.nan
    high: float = math.nan
    mean: float = math.nan
    sd: float = math.nan
    levels: int = GRID_LEVELS

    @property
    def key(self) -> str:
        """The factor's key, also its column in the store."""
        return self.target.key

    def grid(self) -> tuple[float, ...]:
        """The factor's levels in a grid [SI]."""
        if self.kind == "values":
            return self.values
        if self.kind == "range":
            return tuple(float(v) for v in np.linspace(self.low, self.high, self.levels))
        raise ConfigError(
            f'factors.{show(self.key)}: a normal distribution has no grid levels; use method = "random", '
            '"lhs" or "sobol", or give values or low and high'
        )

    def at(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """The factor's values [SI] at the design points ``u`` in [0, 1)."""
        if self.kind == "values":
            idx = np.minimum((u * len(self.values)).astype(np.int64), len(self.values) - 1)
            return np.asarray(self.values, dtype=float)[idx]
        if self.kind == "range":
            return np.asarray(self.low + u * (self.high - self.low), dtype=float)
        from scipy.stats import norm

        return np.asarray(norm.ppf(np.clip(u, 1e-12, 1 - 1e-12), loc=self.mean, scale=self.sd), dtype=float)

    def resolved(self) -> dict[str, Any]:
        """The factor as the resolved sweep file writes it (display units, exact)."""
        spec = self.target.spec
        if self.kind == "values":
            return {"values": [format_value(v, spec) for v in self.values]}
        if self.kind == "range":
            return {"low": format_value(self.low, spec), "high": format_value(self.high, spec), "levels": self.levels}
        return {"distribution": "normal", "mean": format_value(self.mean, spec), "sd": format_value(self.sd, spec)}


def read_factor(target: Target, table: Any, *, most_values: int = MAX_LEVELS) -> Factor:
    """A factor from its table in ``[factors]``.

    Raises
    ------
    ConfigError
        One line naming the key and the rule: an unknown key (with the nearest name), none or
        several of values / low-high / distribution / series, a value that breaks the key's rule,
        ``low`` not below ``high``, a non-positive ``sd``.
    """
    where = f"factors.{show(target.key)}"
    if not isinstance(table, dict):
        raise ConfigError(
            f'{where}: expected a table such as {{ values = [...] }}, {{ low = "...", high = "..." }}, '
            f'{{ distribution = "normal", mean = "...", sd = "..." }} or {{ series = "GB/T 2348" }}, got {show(table)}'
        )
    for k in table:
        if k not in _KEYS:
            near = difflib.get_close_matches(str(k), _KEYS, n=1, cutoff=0.5)
            hint = f'; did you mean "{near[0]}"?' if near else f" (known: {', '.join(_KEYS)})"
            raise ConfigError(f"{where}.{quote_key(str(k))}: not a key of a factor{hint}")
    forms = [f for f in ("values", "distribution", "series") if f in table]
    if ("low" in table or "high" in table) and not ("distribution" in table or "series" in table):
        forms.append("range")
    if len(forms) != 1:
        what = "several: " + " and ".join(forms) if forms else "none"
        raise ConfigError(f"{where}: give exactly one of values, low and high, distribution or series (got {what})")
    if forms[0] == "values":
        return _values(target, table, where, most_values)
    reader = {"range": _range, "distribution": _distribution, "series": _series}[forms[0]]
    return reader(target, table, where)


def _allow(table: dict[str, Any], where: str, allowed: tuple[str, ...], form: str) -> None:
    for k in table:
        if k not in allowed:
            raise ConfigError(f"{where}.{k}: not a key of {form} (it takes {', '.join(allowed)})")


def _read(table: dict[str, Any], name: str, target: Target, where: str, *, check: bool = True) -> float:
    if name not in table:
        raise ConfigError(f"{where}: give {name}")
    return read_value(table[name], target.spec, f"{where}.{name}", check=check)


def _values(target: Target, table: dict[str, Any], where: str, most: int) -> Factor:
    _allow(table, where, ("values",), "a discrete factor")
    raw = table["values"]
    if not isinstance(raw, list) or not raw:
        raise ConfigError(f'{where}.values: expected a list of values such as ["180 mm", "190 mm"], got {show(raw)}')
    if len(raw) > most:
        raise ConfigError(f"{where}.values: {len(raw)} values, at most {most}")
    values = tuple(read_value(v, target.spec, f"{where}.values[{i}]") for i, v in enumerate(raw))
    return Factor(target, "values", values=values)


def _levels(table: dict[str, Any], where: str) -> int:
    n = table.get("levels", GRID_LEVELS)
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= MAX_LEVELS:
        raise ConfigError(f"{where}.levels: expected a whole number from 2 to {MAX_LEVELS}, got {show(n)}")
    return n


def _low_high(target: Target, table: dict[str, Any], where: str) -> tuple[float, float]:
    low, high = _read(table, "low", target, where), _read(table, "high", target, where)
    if not low < high:
        raise ConfigError(f"{where}: low {show(table['low'])} must be below high {show(table['high'])}")
    return low, high


def _range(target: Target, table: dict[str, Any], where: str) -> Factor:
    _allow(table, where, ("low", "high", "levels"), "a range")
    low, high = _low_high(target, table, where)
    return Factor(target, "range", low=low, high=high, levels=_levels(table, where))


def _distribution(target: Target, table: dict[str, Any], where: str) -> Factor:
    name = table["distribution"]
    if name not in DISTRIBUTIONS:
        near = difflib.get_close_matches(str(name).lower(), DISTRIBUTIONS, n=1, cutoff=0.5)
        hint = f'; did you mean "{near[0]}"?' if near else ""
        choose = " or ".join(f'"{d}"' for d in DISTRIBUTIONS)
        raise ConfigError(f"{where}.distribution: {show(name)} is not a distribution (choose {choose}){hint}")
    if name == "uniform":
        _allow(table, where, ("distribution", "low", "high", "levels"), "a uniform distribution")
        low, high = _low_high(target, table, where)
        return Factor(target, "range", low=low, high=high, levels=_levels(table, where))
    _allow(table, where, ("distribution", "mean", "sd"), "a normal distribution")
    mean = _read(table, "mean", target, where)
    sd = _read(table, "sd", target, where, check=False)
    if not sd > 0:
        raise ConfigError(f"{where}.sd: {show(table['sd'])} must be greater than zero")
    return Factor(target, "normal", mean=mean, sd=sd)


def _series(target: Target, table: dict[str, Any], where: str) -> Factor:
    from dathc.model.standards import bores, rods

    _allow(table, where, ("series", "low", "high"), "a series")
    name = table["series"]
    if name not in SERIES:
        choose = " or ".join(f'"{s}"' for s in SERIES)
        raise ConfigError(f"{where}.series: {show(name)} is not a standard series (choose {choose})")
    kind = target.diameter
    if kind is None:
        raise ConfigError(
            f"{where}.series: only one diameter takes a standard series (cylinder.d1-d4 or cylinder.diameters[i])"
        )
    spec = target.spec
    low = _read(table, "low", target, where) if "low" in table else spec.low
    high = _read(table, "high", target, where) if "high" in table else spec.high
    series = bores() if kind == "bore" else rods()
    chosen = tuple(
        float(v) for v in series if (low is None or v >= low - 1e-12) and (high is None or v <= high + 1e-12)
    )
    if not chosen:
        raise ConfigError(f"{where}: no standard {kind} of {SERIES[0]} lies between low and high")
    for i, v in enumerate(chosen):
        check_range(v, spec, f"{where}[{i}]")
    return Factor(target, "values", values=chosen)


def not_acting(factors: Iterable[Factor], base: Base) -> list[str]:
    """One warning line per factor that cannot change a run of ``base``
    (:func:`dathc.sweep.keys.not_acting`): its runs are all the same run, so a result "over" it
    says nothing about it. Said by ``dathc sweep`` and ``dathc assess`` when the plan is made."""
    return [w for w in (_not_acting(f.target, base) for f in factors) if w is not None]
