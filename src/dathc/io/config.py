"""System files: a whole erecting system described in TOML, in engineering units.

A system file has one table per component (``fluid``, ``pump``, ``supply``, ``pdcv``,
``counterbalance``, ``pilot_check``, ``cylinder``, ``beam``), the choice of load-holding valve
(``load_holding``), the PDCV ``command`` profile, the ``solver`` settings and a ``dathc`` table (the
version that wrote the file; for a resolved file, the paper's ``case`` and ``load`` it came from).

Both load-holding valves are of one kind, ``[load_holding] valve = "counterbalance"`` (the paper's
valve, the default: a file without ``[load_holding]`` is the paper's rig as ever) or
``"pilot_check"`` (pilot-operated check valves). Each kind has its table of the same name; the
chosen kind's table is used, the other's is read and checked but takes no part in the model (so
switching is one line).

Every value follows one rule (:func:`dathc.units.read_value`, shared with the requirements file):
exactly ``<number> [<unit>]`` (``d1 = "220 mm"``, ``p_k3 = "21 MPa"``, ``speed = "1500 rpm"``,
``displacement = "45 mL"``), a decimal point and no comma, at most 64 characters, a unit of the
key's kind, a value inside the key's physical range (:data:`dathc.io.config_keys.SECTIONS`). A
dimensional key needs its unit: a bare number is refused with an example. Dimensionless keys
(``eps``, ``kappa``, ``volumetric_efficiency`` (also ``"95 %"``), ``rtol``) take bare numbers, and
so do the ``[command] points``, documented as ``[time in s, command]`` pairs (a command may also be
``"-20 %"``). The file's structure is validated with pydantic (unknown keys are refused, with the
nearest valid name).

The ``[cylinder]`` of N = 2..6 stages takes list keys (:data:`dathc.io.config_keys.STAGE_LISTS`):
``diameters = ["250 mm", "240 mm", ...]`` (2N values, outer to inner; N follows from them),
``strokes``, ``masses``, ``coulomb_friction``, ``viscous_friction``, ``stop_stiffness`` and
``stop_damping`` (N values each), every element read by the rule of the two-stage key it generalises
(``diameters`` like ``d1``, ``strokes`` like ``x1max``). A two-stage cylinder may also be given by the
paper's keys (``d1``-``d4``, ``x1max``, ``x12max``, ``m1``, ...), but a list and its own two-stage keys
not both, and a cylinder of other than two stages takes no two-stage key (nor a ``[dathc] case``).

Every field not given takes the documented default of the paper's rig; the cylinder defaults to
Table 3's case 8 (or the ``[dathc] case``) and the beam to Table 4's load F1 (or the
``[dathc] load``). For N != 2 the strokes and masses have no default; the other lists default per
stage. Derived defaults (each declared with its parameter, ``param(derived=...)``, and gathered in
:data:`dathc.io.config_keys.DERIVED`: the pump's rated pressure is the relief setting, the
counterbalance opening range is kappa x 0.7 MPa, the supply valves' gradients follow the pump flow,
the beam's J is the slender-beam value) follow their sources unless given.

The reading is in :mod:`dathc.io.config_read` (values into SI), the building in
:mod:`dathc.io.config_build` (defaults, components, cross-field checks); this module is the entry
point and re-exports their public names.

Errors raise :class:`dathc.errors.ConfigError` with one line naming the key path and the rule.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dathc.io.config_build import LoadedSystem, build_system
from dathc.io.config_example import example_system_text  # re-exported: writing system files
from dathc.io.config_keys import EXAMPLE_CASE, EXAMPLE_LOAD, SECTIONS
from dathc.io.config_keys import all_fields_covered as all_fields_covered  # re-exported
from dathc.io.config_read import SolverSettings, SystemValues, quantity, read_values
from dathc.io.config_write import resolved_toml  # re-exported
from dathc.io.tomlfile import read_toml
from dathc.model.system import SystemParameters

__all__ = [
    "EXAMPLE_CASE",
    "EXAMPLE_LOAD",
    "SECTIONS",
    "LoadedSystem",
    "SolverSettings",
    "SystemValues",
    "all_fields_covered",
    "build_system",
    "example_system_text",
    "load_system",
    "load_system_file",
    "quantity",
    "read_values",
    "resolved_toml",
    "system_file_from_dict",
    "system_from_dict",
]


def system_file_from_dict(data: dict[str, Any]) -> LoadedSystem:
    """Validate a parsed system file and build the SI parameter objects (:func:`read_values`, then
    :func:`build_system`).

    Parameters
    ----------
    data : dict
        The parsed TOML document.

    Returns
    -------
    LoadedSystem
        The system, the solver settings, the ``[dathc]`` origin and the derived defaults used.

    Raises
    ------
    ConfigError
        One line naming the key path and the rule.
    """
    return build_system(read_values(data))


def system_from_dict(data: dict[str, Any]) -> tuple[SystemParameters, SolverSettings]:
    """:func:`system_file_from_dict` as ``(system, settings)``.

    Raises
    ------
    ConfigError
        One line naming the key path and the rule.
    """
    loaded = system_file_from_dict(data)
    return loaded.system, loaded.settings


def load_system_file(path: str | Path) -> LoadedSystem:
    """Read a system file: the system, its solver settings, its origin and its derived defaults.

    Raises
    ------
    ConfigError
        Missing file, malformed TOML (with line and column) or an invalid value (naming the key).
    """
    data = read_toml(path, "system file", f"dathc init {path}")
    return system_file_from_dict(data)


def load_system(path: str | Path) -> tuple[SystemParameters, SolverSettings]:
    """Read a system file as ``(system, settings)`` (see :func:`load_system_file`).

    Raises
    ------
    ConfigError
        Missing file, malformed TOML (with line and column) or an invalid value (naming the key).
    """
    loaded = load_system_file(path)
    return loaded.system, loaded.settings
