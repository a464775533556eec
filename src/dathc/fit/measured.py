"""Measurements of a rig: a CSV file of time series, each column's unit in its header.

The file's first column is the time, ``t [s]``; every other column is a channel the model computes,
named as in a run's time series (:func:`dathc.simulation.result.columns`: ``x1``, ``v2``, ``phi``,
``p1``, ``p2``, ``p_pump``, ...) with its unit in brackets: ``x1 [mm]``, ``p1 [MPa]``, ``phi [deg]``.
Pressures are gauge, as everywhere in dathc. A channel may be sampled at its own times: a cell left
empty means "not measured at this time", so the channels of two instruments can share one file.
Values are read into SI once, here.
"""

from __future__ import annotations

import io
import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from dathc.errors import ConfigError

MAX_MEASURED_BYTES = 256 * 1024 * 1024
"""Largest measurement file accepted [bytes]."""

DIMENSION = {
    "s": "[time]",
    "m": "[length]",
    "m/s": "[length] / [time]",
    "rad": "angle",
    "Pa": "[mass] / [length] / [time] ** 2",
    "N": "[mass] * [length] / [time] ** 2",
    "m^3/s": "[length] ** 3 / [time]",
}
"""The dimension of each SI unit a run's column has (what a measured column's unit must match)."""
_NOT_MEASURED = frozenset({"u", "margin4"})
"""Columns that are inputs or derived criteria, never measurements."""
_HEADER = re.compile(r"^\s*([A-Za-z_]\w*)\s*\[\s*([^\]]+?)\s*\]\s*$")


@dataclass(frozen=True)
class Channel:
    """One measured channel.

    Attributes
    ----------
    name : str
        The run's column it is compared with (``"x1"``).
    unit : str
        The unit the file gives (``"mm"``), for messages and figures.
    si_unit : str
        The SI unit of :attr:`y` (``"m"``).
    t : ndarray
        Sample times [s], increasing.
    y : ndarray
        Measured values [SI].
    """

    name: str
    unit: str
    si_unit: str
    t: NDArray[np.float64]
    y: NDArray[np.float64]


@dataclass(frozen=True)
class Measured:
    """The channels of a measurement file.

    Attributes
    ----------
    source : str
        The file, as given.
    channels : tuple of Channel
        In the file's column order.
    """

    source: str
    channels: tuple[Channel, ...]

    @property
    def t_end(self) -> float:
        """The last sample time of any channel [s]."""
        return max(float(c.t[-1]) for c in self.channels)

    @property
    def samples(self) -> int:
        """Measured values in all channels."""
        return sum(c.t.size for c in self.channels)


def measurable(n_stages: int) -> dict[str, str]:
    """The channels a file may give for a cylinder of ``n_stages``: name -> SI unit."""
    from dathc.simulation.result import columns

    return {name: unit for name, unit, _ in columns(n_stages) if name != "t" and name not in _NOT_MEASURED}


def read_measured(path: str | Path, n_stages: int, where: str = "MEASURED") -> Measured:
    """Read a measurement file (module docstring) into SI.

    Raises
    ------
    ConfigError
        One line naming the file and the column or row: a header without a unit, a channel the
        model does not compute, a unit of the wrong kind, a value that is not a finite number, times
        that do not increase, a channel with fewer than 3 samples.
    """
    import pandas as pd

    from dathc.io.tomlfile import read_input
    from dathc.units import parse_quantity

    name = f"{where} {path}"
    data = read_input(
        path, "measurement file", "the CSV's first row: t [s], x1 [mm], p1 [MPa], ...", MAX_MEASURED_BYTES
    )
    try:
        frame = pd.read_csv(io.BytesIO(data), dtype=str, keep_default_na=False, skipinitialspace=True)
    except (ValueError, pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{name}: not a readable CSV file ({str(exc).splitlines()[0]})") from None
    headers = [str(h) for h in frame.columns]
    if len(headers) < 2 or frame.shape[0] < 3:
        raise ConfigError(f"{name}: needs a time column t [s], at least one channel and at least 3 rows")
    known = measurable(n_stages)
    first = _header(headers[0], 0, name, known)
    if first[0] != "t":
        raise ConfigError(f"{name}: the first column must be the time, t [s] (found {headers[0]!r})")
    parsed = [first] + [_header(h, i, name, known) for i, h in enumerate(headers) if i > 0]
    t_factor = parse_quantity(f"1 {parsed[0][1]}", "[time]", "s", f"{name}: column {headers[0]!r}")
    t_all = _numbers(frame.iloc[:, 0].tolist(), f"{name}: column {headers[0]!r}", allow_empty=False) * t_factor
    bad = np.flatnonzero(np.diff(t_all) <= 0.0)
    if bad.size:
        raise ConfigError(f"{name}: the time must increase from row to row (row {int(bad[0]) + 3} does not)")
    if t_all[0] < 0.0:
        raise ConfigError(f"{name}: the time starts at {t_all[0]:g} s; the run starts at 0 s")
    channels = []
    seen: set[str] = set()
    for j, (ch, unit) in enumerate(parsed[1:], start=1):
        col = f"{name}: column {headers[j]!r}"
        if ch in seen:
            raise ConfigError(f"{col}: {ch} is given twice; keep one column per channel")
        seen.add(ch)
        factor = parse_quantity(f"1 {unit}", DIMENSION[known[ch]], known[ch], col)
        y = _numbers(frame.iloc[:, j].tolist(), col, allow_empty=True) * factor
        given = ~np.isnan(y)
        if int(given.sum()) < 3:
            raise ConfigError(f"{col}: has {int(given.sum())} values; give at least 3")
        channels.append(Channel(ch, unit, known[ch], t_all[given].copy(), y[given].copy()))
    return Measured(str(path), tuple(channels))


def _header(text: str, i: int, name: str, known: dict[str, str]) -> tuple[str, str]:
    m = _HEADER.match(text)
    if m is None:
        what = "the time" if i == 0 else "a channel"
        raise ConfigError(
            f"{name}: column {text!r} gives no unit; write {what} with its unit in brackets, e.g. "
            f"{'t [s]' if i == 0 else 'x1 [mm] or p1 [MPa]'}"
        )
    ch, unit = m.group(1), m.group(2)
    if i > 0 and ch not in known:
        raise ConfigError(
            f"{name}: column {text!r}: {ch} is not a quantity the model computes (one of {', '.join(known)})"
        )
    return ch, unit


def _numbers(cells: list[str], where: str, allow_empty: bool) -> NDArray[np.float64]:
    out = np.empty(len(cells))
    for k, cell in enumerate(cells):
        text = cell.strip()
        if text == "" and allow_empty:
            out[k] = math.nan
            continue
        try:
            v = float(text)
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            shown = "empty" if text == "" else repr(text[:40])
            raise ConfigError(f"{where}: row {k + 2} is {shown}; give a finite number")
        out[k] = v
    return out
