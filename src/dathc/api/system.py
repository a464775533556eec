"""The rig of the Python API: :class:`System`, a system file's parameters and settings, changed by its keys.

Part of :mod:`dathc.api` (the module's docstring gives the rule for values).
"""

from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from dathc.errors import ConfigError

if TYPE_CHECKING:
    from dathc.io.config import LoadedSystem, SolverSettings, SystemValues
    from dathc.model.system import SystemParameters

__all__ = ["PathLike", "System", "as_system"]

PathLike = str | os.PathLike[str]

_FILE_TABLES = ("solver", "load_holding")
"""Tables whose keys :meth:`System.with_` sets in the file's text and reads back with the file's
rules (they are not physical values of a component): ``solver.rtol``, ``solver.dt_out``,
``solver.t_end``, ``load_holding.valve``."""


@dataclass(frozen=True, eq=False)
class System:
    """An erecting system as a system file gives it: its parameters, its solver settings, its origin.

    Make one with :meth:`from_file` (or :meth:`paper`, :meth:`from_dict`); change values with
    :meth:`with_`, which returns a new System checked by the system file's rules. Immutable.

    Attributes
    ----------
    raw : dict
        The system file as parsed, with every change of :meth:`with_` written in.
    values : SystemValues
        The file's values [SI], the route every change takes (no text in between).
    loaded : LoadedSystem
        The system as built: parameters, settings, origin, derived defaults.
    name : str
        Where it came from (the file's path, ``"case 3 under F1"``) for reprs and titles.
    changes : tuple of (str, Any)
        The values set by :meth:`with_`, as given, in order.
    """

    raw: dict[str, Any]
    values: SystemValues
    loaded: LoadedSystem
    name: str = "system"
    changes: tuple[tuple[str, Any], ...] = field(default=())

    # ------------------------------------------------------------------ making one

    @classmethod
    def from_file(cls, path: PathLike) -> System:
        """Read a system file (``dathc init rig.toml`` writes one).

        Raises
        ------
        ConfigError
            Missing file, malformed TOML (with line and column) or an invalid value (naming the key).
        """
        from dathc.io.tomlfile import read_toml

        data = read_toml(os.fspath(path), "system file", f"dathc init {os.fspath(path)}")
        return cls.from_dict(data, name=os.fspath(path))

    @classmethod
    def from_dict(cls, data: dict[str, Any], *, name: str = "system") -> System:
        """A system from a parsed system file (the TOML as a dict), validated as a file is.

        Raises
        ------
        ConfigError
            One line naming the key path and the rule.
        """
        from dathc.io.config import build_system, read_values

        raw = copy.deepcopy(data)
        values = read_values(raw)
        return cls(raw, values, build_system(values), name)

    @classmethod
    def paper(cls, case: int, load: str) -> System:
        """The paper's rig with Table 3's design ``case`` (1-12) under Table 4's ``load`` (F1-F4).

        Raises
        ------
        ConfigError, ValueError
            A case or load the paper does not have.
        """
        from dathc.assess.uncertainty import case_system
        from dathc.model.tables import canonical_load
        from dathc.model.tables import case as table3

        table3(case)  # refuses a case outside 1-12 with its one line
        load = canonical_load(load)
        data = case_system(case, load)
        data["dathc"] = {"case": case, "load": load}
        return cls.from_dict(data, name=f"case {case} under {load}")

    # ------------------------------------------------------------------ reading

    @property
    def parameters(self) -> SystemParameters:
        """The system's parameter objects, SI (:class:`dathc.model.system.SystemParameters`)."""
        return self.loaded.system

    @property
    def settings(self) -> SolverSettings:
        """The file's ``[solver]`` settings (rtol, dt_out [s], t_end [s] or None)."""
        return self.loaded.settings

    @property
    def origin(self) -> dict[str, Any]:
        """The paper run the file names in ``[dathc]`` (``{"case": 3, "load": "F1"}``), or empty."""
        return dict(self.loaded.origin)

    @property
    def n_stages(self) -> int:
        """Number of stages of the cylinder."""
        return int(self.parameters.cylinder.n_stages)

    def get(self, key: str) -> Any:
        """One value of the built system by its system-file key, SI: ``get("cylinder.d4")`` [m],
        ``get("cylinder.masses")`` (a tuple), ``get("pump.speed")`` [rev/s].

        Raises
        ------
        ConfigError
            Not a key of a system file (with the nearest name), or an index beyond a list.
        """
        from dataclasses import fields

        from dathc.sweep.keys import Base, slots

        target = _target(key)
        part = getattr(self.parameters, target.section)
        try:
            found = slots(target, Base(self.raw, self.loaded, self.values))
        except ConfigError as exc:
            raise ConfigError(_unprefixed(str(exc))) from None
        out = []
        for first, second in found:
            if isinstance(second, int):  # a list element
                out.append(getattr(part, first)[second])
            elif second in {f.name for f in fields(part)}:
                out.append(getattr(part, second))
            else:  # pragma: no cover - every scalar key of a component is its field
                raise ConfigError(f"{key}: not a value of the built system")
        if target.is_list and target.index is None:
            return tuple(out)
        return out[0]

    def to_toml(self) -> str:
        """The system as a resolved system file: every value, defaults included, in its display unit
        (:func:`dathc.io.config.resolved_toml`); reading it back gives the same parameters."""
        from dathc.io.config import resolved_toml

        return resolved_toml(self.parameters, self.settings, source=self.name, origin=self.origin)

    def __repr__(self) -> str:
        changed = ", ".join(f"{k} = {v!s}" for k, v in self.changes)
        parts = [repr(self.name), f"{self.n_stages} stages", self.parameters.holding]
        return f"System({', '.join(parts)}{'; ' + changed if changed else ''})"

    # ------------------------------------------------------------------ changing

    def with_(self, **changes: Any) -> System:
        """A copy with values changed, each named by its system-file key and read by the file's rule.

        ``rig.with_(**{"cylinder.d4": "110 mm", "beam.G": "60 kN"})``. A key is ``table.key`` as in
        the file (``cylinder.d4``, ``cylinder.m1``, ``counterbalance.p_mk``), a list element
        (``cylinder.diameters[3]``) or a whole list key (``cylinder.coulomb_friction``: one value for
        every stage, or a list of one value per element); ``solver.rtol``, ``solver.dt_out``,
        ``solver.t_end`` and ``load_holding.valve`` also. A value is a string with its unit; a bare
        number only for a dimensionless key (the module's rule).

        The values go the sweep's route (:func:`dathc.sweep.keys.apply_values`: SI values on the
        file's values read once) and the system is built by the file's rules
        (:func:`dathc.io.config.build_system`): ranges, the diameters' nesting, the walls, the
        derived defaults (a changed ``supply.p_k3`` moves ``pump.rated_pressure`` unless the file
        gives it).

        Raises
        ------
        ConfigError
            One line naming the key and the rule: an unknown key (with the nearest name), a bare
            number for a dimensional key, a value out of range, diameters that do not nest.
        """
        from dathc.io.config import build_system
        from dathc.sweep.keys import Base

        base = Base(self.raw, self.loaded, self.values)
        try:
            raw, values = self._changed(base, changes)
        except ConfigError as exc:
            raise ConfigError(_unprefixed(str(exc))) from None
        done = self.changes + tuple(changes.items())
        return System(raw, values, build_system(values), self.name, done)

    @staticmethod
    def _changed(base: Any, changes: dict[str, Any]) -> tuple[dict[str, Any], SystemValues]:
        """The raw file and the values [SI] of :meth:`with_`'s changes on ``base``."""
        from dathc.io.config import read_values
        from dathc.sweep.keys import apply, apply_values
        from dathc.units import read_value

        targets: dict[Any, float] = {}
        in_text: dict[str, Any] = {}
        for key, value in changes.items():
            section = key.split(".", 1)[0]
            if section in _FILE_TABLES:
                in_text[key] = value
                continue
            target = _target(key)
            if target.is_list and target.index is None and isinstance(value, list | tuple):
                count = base.list_count(target.name)
                if len(value) != count:
                    raise ConfigError(f"{key}: expected {count} values for this cylinder, got {len(value)}")
                for i, element in enumerate(value):
                    item = _target(f"{key}[{i}]")
                    targets[item] = read_value(element, item.spec, item.key)
                continue
            targets[target] = read_value(value, target.spec, key)
        raw = apply(base, targets)
        if in_text:
            for key, value in in_text.items():
                section, _, name = key.partition(".")
                raw.setdefault(section, {})[name] = value
            values = read_values(raw)  # the file's own rules for its solver and valve tables
        else:
            values = apply_values(base, targets)
        return raw, values


def _target(key: str) -> Any:
    """The sweep's target of a system-file key, its message naming the key alone
    (``cylinder.d44: not a key of [cylinder] in a system file; did you mean "cylinder.d4"?``)."""
    from dathc.sweep.keys import parse_key

    try:
        return parse_key(key, _WHERE)
    except ConfigError as exc:
        raise ConfigError(_unprefixed(str(exc))) from None


_WHERE = "system"


def _unprefixed(message: str) -> str:
    """``system."cylinder.d1": ...`` or ``factors."cylinder.d1": ...`` (the sweep's forms, naming its table
    of factors) -> ``cylinder.d1: ...``."""
    import re

    return re.sub(rf'^(?:{_WHERE}|factors)\."((?:[^"\\]|\\.)*)"', r"\1", message)


def as_system(system: System | PathLike) -> System:
    """A :class:`System`, or the one its system file's path gives.

    Raises
    ------
    TypeError
        Neither a System nor a path.
    ConfigError
        A bad system file.
    """
    if isinstance(system, System):
        return system
    if isinstance(system, str | os.PathLike):
        return System.from_file(system)
    hint = " (a SystemParameters, SI, runs with dathc.simulation.simulate)" if hasattr(system, "cylinder") else ""
    raise TypeError(f"expected a dathc.System or the path of a system file, got {type(system).__name__}{hint}")
