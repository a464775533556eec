"""A fit from files: the system file and the measurements read, the parameters parsed, the fit run."""

from __future__ import annotations

from pathlib import Path

from dathc.errors import ConfigError
from dathc.fit.measured import Measured, read_measured
from dathc.fit.problem import FitParameter, end_time, parse_parameters
from dathc.fit.solve import FitResult, fit
from dathc.sweep.keys import Base


def load_base(system: str | Path) -> Base:
    """The system file as the fit needs it: parsed, its values in SI, built once.

    Raises
    ------
    ConfigError
        The file's own one-line errors.
    """
    from dathc.io.config import build_system, read_values
    from dathc.io.tomlfile import read_toml

    raw = read_toml(system, "system file", f"dathc init {system}")
    values = read_values(raw)
    return Base(raw, build_system(values), values)


def prepare(
    system: str | Path, measured: str | Path, keys: list[str]
) -> tuple[Base, Measured, tuple[FitParameter, ...], float]:
    """Everything a fit needs, read and checked before any simulation: the base, the measurements,
    the parameters and the simulated time [s].

    Raises
    ------
    ConfigError
        A bad system file, measurement file or parameter (one line naming it).
    """
    base = load_base(system)
    meas = read_measured(measured, base.n_stages)
    params = parse_parameters(keys, base)
    t_end = end_time(meas.t_end, base.loaded.settings)
    if t_end > 3600.0:
        raise ConfigError(f"MEASURED {measured}: its last sample is at {meas.t_end:g} s; fit at most an hour of a run")
    return base, meas, params, t_end


def fit_files(
    system: str | Path, measured: str | Path, keys: list[str], *, workers: int = 1, max_runs: int = 400
) -> tuple[Base, Measured, FitResult]:
    """Fit the parameters ``keys`` (``KEY`` or ``KEY=LOW..HIGH``) of ``system`` to the file ``measured``.

    Raises
    ------
    ConfigError
        A bad system file, measurement file or parameter (one line naming it).
    SimulationError
        A model that cannot be simulated, or a fit given up.
    """
    base, meas, params, t_end = prepare(system, measured, keys)
    return base, meas, fit(base, params, meas, t_end, workers=workers, max_runs=max_runs)
