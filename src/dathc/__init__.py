"""dathc: design checks and simulation of hydraulic erecting systems driven by a
double-acting telescopic hydraulic cylinder (DATHC).

Implements Zhang et al., "A design constraint for a double-acting telescopic hydraulic
cylinder in a hydraulic erecting system", J. Zhejiang Univ.-Sci. A.

``import dathc`` stays light (no numpy): every name but the errors loads its module on first use, so
that ``dathc`` commands install their signal handlers before any library loads.
"""

from __future__ import annotations

from numbers import Real
from typing import TYPE_CHECKING, Any

from dathc.errors import ConfigError, DesignError, SimulationError

if TYPE_CHECKING:
    from dathc.io.config import load_system
    from dathc.model.constraint import Areas, CheckResult, areas, meets_constraint, structural_parameter
    from dathc.simulation.result import SimulationResult
    from dathc.simulation.run import simulate

from dathc._version import __version__

__all__ = [
    "Areas",
    "CheckResult",
    "ConfigError",
    "DesignError",
    "SimulationError",
    "SimulationResult",
    "__version__",
    "areas",
    "check",
    "load_system",
    "meets_constraint",
    "simulate",
    "structural_parameter",
]

_LAZY = {
    **{name: ("model.constraint", name) for name in ("Areas", "CheckResult", "areas", "meets_constraint")},
    "structural_parameter": ("model.constraint", "structural_parameter"),
    "simulate": ("simulation", "simulate"),
    "load_system": ("io.config", "load_system"),
    "SimulationResult": ("simulation.result", "SimulationResult"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        from importlib import import_module

        module, attr = _LAZY[name]
        value = getattr(import_module(f"{__name__}.{module}"), attr)
        globals()[name] = value  # later look-ups skip this function
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


def _length(value: str | float, field: str) -> float:
    """A diameter [m]: a string with a unit as on the command line (``"220 mm"``, ``"0.22m"``, ``"220"``
    = mm), or a number in metres."""
    if isinstance(value, Real) and not isinstance(value, bool):
        return float(value)
    from dathc.units import parse_length

    return parse_length(value, field)


def check(d1: str | float, d2: str | float, d3: str | float, d4: str | float) -> CheckResult:
    """Check one design against the constraint lambda < -1 (Eq. 8), with standard-series warnings.

    Parameters
    ----------
    d1, d2, d3, d4 : str or float
        Diameters: a number is in metres [m] (the library is SI); a string takes a unit as the
        command line does, ``"220 mm"``, ``"0.22m"``, and a bare number in a string is mm
        (``"220"``). ``dathc.check("220 mm", "180 mm", 0.14, 0.125)``.

    Returns
    -------
    CheckResult
        Areas, lambda (Eq. 9), the verdict and the annulus margin S4 - S2.

    Raises
    ------
    ValueError
        A string that is not a length (one line naming ``d1`` ... ``d4``).
    DesignError
        Diameters that are not a design (d1 > d2 > d3 > d4 > 0).
    """
    from dathc.model import constraint

    return constraint.check(*(_length(v, f"d{i}") for i, v in enumerate((d1, d2, d3, d4), 1)))
