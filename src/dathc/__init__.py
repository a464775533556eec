"""dathc: design checks and simulation of hydraulic erecting systems driven by a
double-acting telescopic hydraulic cylinder (DATHC).

Implements Zhang et al., "A design constraint for a double-acting telescopic hydraulic
cylinder in a hydraulic erecting system", J. Zhejiang Univ.-Sci. A.

The Python API (:mod:`dathc.api`, docs/api.md): ``dathc.System.from_file("rig.toml")``,
``rig.with_(**{"cylinder.d4": "110 mm"})``, ``dathc.simulate(rig)``, ``dathc.check("220 mm", ...)``,
``dathc.assess(rig)``, ``dathc.design("req.toml")``, ``dathc.sweep("sweep.toml", "store")``. Every value
is a string with its unit, as in a system file; a bare number only where the value has no unit.

``import dathc`` stays light (no numpy): every name but the errors loads its module on first use, so
that ``dathc`` commands install their signal handlers before any library loads.
"""

from __future__ import annotations

import types
from importlib import import_module
from typing import TYPE_CHECKING, Any

from dathc.errors import ConfigError, DesignError, SimulationError

if TYPE_CHECKING:
    from dathc.api import Designs, System, check, simulate
    from dathc.io.config import load_system
    from dathc.model.constraint import Areas, CheckResult, areas, meets_constraint, structural_parameter
    from dathc.model.nstage import NStageResult
    from dathc.simulation.result import SimulationResult

from dathc._version import __version__

__all__ = [
    "Areas",
    "CheckResult",
    "ConfigError",
    "DesignError",
    "Designs",
    "NStageResult",
    "SimulationError",
    "SimulationResult",
    "System",
    "__version__",
    "areas",
    "assess",
    "check",
    "design",
    "load_system",
    "meets_constraint",
    "simulate",
    "structural_parameter",
    "sweep",
]

_LAZY = {
    **{name: ("model.constraint", name) for name in ("Areas", "CheckResult", "areas", "meets_constraint")},
    "structural_parameter": ("model.constraint", "structural_parameter"),
    "NStageResult": ("model.nstage", "NStageResult"),
    **{name: ("api", name) for name in ("System", "Designs", "simulate", "check")},
    "load_system": ("io.config", "load_system"),
    "SimulationResult": ("simulation.result", "SimulationResult"),
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module, attr = _LAZY[name]
        value = getattr(import_module(f"{__name__}.{module}"), attr)
        globals()[name] = value  # later look-ups skip this function
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


class _Entry(types.ModuleType):
    """A package that is also its engine's entry: calling ``dathc.assess``, ``dathc.design`` or
    ``dathc.sweep`` calls :func:`dathc.api.assess`, :func:`dathc.api.design` or :func:`dathc.api.sweep`
    (their modules stay importable as ever: ``dathc.assess.verdict``)."""

    def __call__(self, *args: Any, **kwargs: Any) -> Any:
        api = import_module(f"{__name__}.api")
        return getattr(api, self.__name__.rsplit(".", 1)[1])(*args, **kwargs)


for _package in ("assess", "design", "sweep"):  # light packages: their engines load when called
    import_module(f"{__name__}.{_package}").__class__ = _Entry
del _package
