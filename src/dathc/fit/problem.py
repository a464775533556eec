"""What is fitted: the parameters (system-file keys with bounds) and the model's channels for a guess.

A fitted parameter is named by a key of the system file, exactly as a sweep factor
(:func:`dathc.sweep.keys.parse_key`: ``"cylinder.coulomb_friction"`` sets every stage,
``"cylinder.coulomb_friction[0]"`` one, ``"pump.volumetric_efficiency"``), optionally with its bounds
in engineering units: ``"cylinder.coulomb_friction=200 N..5 kN"``. Without bounds a parameter may
move within a factor of 10 of the system file's value, inside the key's declared range. Each guess is
set on the system's values in SI and built by the system file's own rules
(:func:`dathc.sweep.keys.apply_values`), then simulated.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dathc.errors import ConfigError
from dathc.sweep.keys import Base, Target, parse_key, slots

DEFAULT_SPAN = 10.0
"""Without bounds, a parameter stays within this factor of its starting value [-]."""


@dataclass(frozen=True)
class FitParameter:
    """One fitted parameter.

    Attributes
    ----------
    target : Target
        The system-file key it sets.
    start : float
        Its value in the system file [SI], where the fit starts.
    low, high : float
        Its bounds [SI].
    """

    target: Target
    start: float
    low: float
    high: float

    @property
    def key(self) -> str:
        """The key as written (``"cylinder.coulomb_friction"``)."""
        return self.target.key

    @property
    def scale(self) -> float:
        """The size the fit measures this parameter in [SI]: its start, or its range where the start is 0."""
        return abs(self.start) if self.start != 0.0 else (self.high - self.low)


def current_value(target: Target, base: Base) -> float:
    """The value [SI] a key has in the base system (for a whole list, the mean of its elements).

    Raises
    ------
    ConfigError
        A whole-list key whose elements differ (fit one element, ``cylinder.coulomb_friction[0]``).
    """
    from dathc.io.config_write import value_of

    sp = base.loaded.system
    values = []
    for first, second in slots(target, base):
        if isinstance(second, str):
            values.append(value_of(sp, first, second))
        else:
            values.append(float(getattr(sp.cylinder, first)[second]))
    if max(values) != min(values):
        raise ConfigError(
            f"--fit {target.key}: its stages differ in the system file ({', '.join(f'{v:g}' for v in values)} SI); "
            f"fit one stage at a time, e.g. {target.key}[0]"
        )
    return values[0]


def parse_parameters(texts: list[str], base: Base) -> tuple[FitParameter, ...]:
    """The fitted parameters from ``KEY`` or ``KEY=LOW..HIGH`` texts (module docstring).

    Raises
    ------
    ConfigError
        One line naming the option: an unknown key (with the nearest one), bounds that cannot be
        read or that do not hold the start value, a key given twice or overlapping another.
    """
    from dathc.units import check_range, read_value

    out: list[FitParameter] = []
    taken: dict[tuple[str, int | str], str] = {}
    for text in texts:
        key, _, bounds = text.partition("=")
        target = parse_key(key.strip(), where="--fit")
        for slot in slots(target, base):
            if slot in taken:
                raise ConfigError(f"--fit {target.key}: sets what --fit {taken[slot]} sets; give each value once")
            taken[slot] = target.key
        start = current_value(target, base)
        where = f"--fit {target.key}"
        if bounds.strip():
            lo_text, sep, hi_text = bounds.partition("..")
            if not sep:
                raise ConfigError(f"{where}: write the bounds as LOW..HIGH, e.g. {target.key}=200 N..5 kN")
            lo = read_value(lo_text.strip(), target.spec, f"{where} (low)")
            hi = read_value(hi_text.strip(), target.spec, f"{where} (high)")
        else:
            lo, hi = _default_bounds(start, target, where)
        if not lo < hi:
            raise ConfigError(f"{where}: the low bound must be below the high one")
        if not lo <= start <= hi:
            raise ConfigError(
                f"{where}: the system file's value lies outside the bounds; widen them or change the file"
            )
        check_range(lo, target.spec, f"{where} (low)")
        check_range(hi, target.spec, f"{where} (high)")
        out.append(FitParameter(target, start, lo, hi))
    if not out:
        raise ConfigError("--fit: name at least one parameter, e.g. --fit cylinder.coulomb_friction")
    return tuple(out)


def _default_bounds(start: float, target: Target, where: str) -> tuple[float, float]:
    spec = target.spec
    if start == 0.0:
        raise ConfigError(f"{where}: its value is 0 in the system file; give bounds, e.g. {target.key}=LOW..HIGH")
    lo, hi = sorted((start / DEFAULT_SPAN, start * DEFAULT_SPAN))
    if spec.low is not None:
        lo = max(lo, spec.low) if spec.bounds[0] == "[" else max(lo, _inside(spec.low, +1))
    if spec.high is not None:
        hi = min(hi, spec.high) if spec.bounds[1] == "]" else min(hi, _inside(spec.high, -1))
    return lo, hi


def _inside(edge: float, direction: int) -> float:
    """The nearest value inside an open bound."""
    return edge + direction * max(abs(edge) * 1e-9, 1e-300)


@dataclass(frozen=True)
class Channels:
    """Where the model is compared: each channel's name and sample times [s]."""

    names: tuple[str, ...]
    times: tuple[NDArray[np.float64], ...]


def simulate_channels(
    base: Base, targets: tuple[Target, ...], values: tuple[float, ...], channels: Channels, t_end: float
) -> tuple[NDArray[np.float64], ...]:
    """The model's value [SI] of each channel at its sample times, for one guess of the parameters.

    A module-level function, so that the executor's workers run it (:func:`dathc.batch.run_pool`).

    Raises
    ------
    ConfigError
        A guess the system file's rules refuse (a value out of its range, nesting, a wall).
    SimulationError
        A run the solver cannot finish.
    """
    from dathc.io.config import build_system
    from dathc.simulation.run import simulate
    from dathc.sweep.keys import apply_values

    loaded = build_system(apply_values(base, dict(zip(targets, values, strict=True))))
    s = loaded.settings
    res = simulate(loaded.system, rtol=s.rtol, dt_out=s.dt_out, t_end=t_end)
    t = np.asarray(res.data["t"], dtype=float)
    return tuple(
        np.interp(tc, t, np.asarray(res.data[n], dtype=float))
        for n, tc in zip(channels.names, channels.times, strict=True)
    )


def end_time(t_measured: float, settings: Any) -> float:
    """How long to simulate [s]: to the last measured sample, on the output grid."""
    dt = float(settings.dt_out)
    return math.ceil(t_measured / dt - 1e-9) * dt
