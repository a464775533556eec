"""Factor keys: which system-file value a sweep factor sets, and how it is put into a system file.

A factor is named by a key of the system file, ``"beam.G"`` or ``"counterbalance.p_mk"``
(:data:`dathc.io.config_keys.SECTIONS`). A list key of ``[cylinder]``
(:data:`dathc.io.config_keys.STAGE_LISTS`) is a factor as a whole (``"cylinder.coulomb_friction"``:
every stage takes the value) or one element (``"cylinder.diameters[1]"``). For a two-stage base the
paper's keys and the list elements are the same values (``cylinder.d2`` is ``cylinder.diameters[1]``).

A run's values [SI] are set on the base's values read once (:func:`apply_values`, no text in
between) and the run is built by the system file's own rules (:func:`dathc.io.config.build_system`):
each value's range, the diameters' nesting, the derived defaults, every component's
``__post_init__`` and the walls, so it is checked as a system file is. :func:`apply` gives the
same run as system-file text (a run as its file would say it; the tests check both routes agree).
"""

from __future__ import annotations

import copy
import difflib
import re
from dataclasses import dataclass
from typing import Any

from dathc.errors import ConfigError
from dathc.io.config import LoadedSystem, SystemValues
from dathc.io.config_keys import SECTIONS, STAGE_LISTS
from dathc.units import Spec, format_value, show

_KEY = re.compile(r"^([A-Za-z_]\w*)\.([A-Za-z_]\w*)(?:\[(\d{1,2})\])?$")
_MEMBER = {k: (name, i) for name, sl in STAGE_LISTS.items() for i, k in enumerate(sl.two_stage)}
"""Two-stage key -> (list key, element): ``"d2" -> ("diameters", 1)``."""


def all_keys() -> list[str]:
    """Every key a factor may name (list keys of ``[cylinder]`` without an index), in file order."""
    keys = [f"{s}.{k}" for s, specs in SECTIONS.items() for k in specs]
    return keys + [f"cylinder.{name}" for name in STAGE_LISTS]


@dataclass(frozen=True)
class Target:
    """The value a factor sets.

    Attributes
    ----------
    key : str
        The key as written (``"cylinder.diameters[1]"``), also the store's column name.
    section, name : str
        Table and key inside it (``"cylinder"``, ``"diameters"``).
    index : int or None
        Element of a list key; None for a scalar key or a whole list.
    spec : Spec
        The rule of the value (of each element, for a list key).
    """

    key: str
    section: str
    name: str
    index: int | None
    spec: Spec

    @property
    def is_list(self) -> bool:
        """Whether the key is a list key of ``[cylinder]``."""
        return self.section == "cylinder" and self.name in STAGE_LISTS

    @property
    def diameter(self) -> str | None:
        """``"bore"`` or ``"rod"`` for a single diameter (d1, d3 bores; d2, d4 rods), else None."""
        if self.section != "cylinder":
            return None
        if self.name in ("d1", "d2", "d3", "d4"):
            return "bore" if self.name in ("d1", "d3") else "rod"
        if self.name == "diameters" and self.index is not None:
            return "bore" if self.index % 2 == 0 else "rod"
        return None


def parse_key(text: Any, where: str = "factors") -> Target:
    """The target of a factor key.

    Raises
    ------
    ConfigError
        ``factors."beam.g": not a key of a system file; did you mean "beam.G"?``, an index on a
        key that is not a list.
    """
    shown = f"{where}.{show(text)}"
    m = _KEY.match(text) if isinstance(text, str) else None
    if m is None or m.group(1) not in SECTIONS:
        raise ConfigError(f'{shown}: not a key of a system file (write it as table.key, e.g. "beam.G"){_near(text)}')
    section, name, index = m.group(1), m.group(2), m.group(3)
    listed = section == "cylinder" and name in STAGE_LISTS
    if name not in SECTIONS[section] and not listed:
        raise ConfigError(f"{shown}: not a key of [{section}] in a system file{_near(text)}")
    if index is not None and not listed:
        raise ConfigError(f"{shown}: {section}.{name} is not a list key; leave out the [{index}]")
    spec = STAGE_LISTS[name].spec if listed else SECTIONS[section][name]
    return Target(text, section, name, None if index is None else int(index), spec)


def _near(text: Any) -> str:
    if not isinstance(text, str):
        return ""
    plain = re.sub(r"\[\d+\]$", "", text.strip())[:80]
    lower = {k.lower(): k for k in all_keys()}
    found = [lower[plain.lower()]] if plain.lower() in lower else []
    found = found or difflib.get_close_matches(plain, all_keys(), n=1, cutoff=0.6)
    return f'; did you mean "{found[0]}"?' if found else ""


@dataclass(frozen=True)
class Base:
    """The base system of a sweep, as the factors need it.

    Attributes
    ----------
    raw : dict
        The system file as parsed (TOML), the scenario's command included.
    loaded : LoadedSystem
        The base as read (SI), for the number of stages and the default list values.
    values : SystemValues, optional
        The base's values in SI (:func:`dathc.io.config.read_values`); every run starts from them
        (:func:`apply_values`). Read from ``raw`` when not given.
    """

    raw: dict[str, Any]
    loaded: LoadedSystem
    values: SystemValues | None = None

    def system_values(self) -> SystemValues:
        """The base's values in SI (:attr:`values`, or read from :attr:`raw`)."""
        from dathc.io.config import read_values

        return self.values if self.values is not None else read_values(self.raw)

    @property
    def n_stages(self) -> int:
        """Number of stages of the base cylinder."""
        return int(self.loaded.system.cylinder.n_stages)

    def list_count(self, name: str) -> int:
        """How many elements the list key ``name`` has for the base cylinder."""
        return 2 * self.n_stages if STAGE_LISTS[name].per_diameter else self.n_stages


def slots(target: Target, base: Base) -> list[tuple[str, int | str]]:
    """The base values a factor sets: ``("diameters", 1)`` per list element, ``("beam", "G")`` for a
    scalar key; for comparing factors that overlap.

    Raises
    ------
    ConfigError
        An index beyond the base cylinder's list, or a two-stage key on a cylinder of other than two stages.
    """
    where = f"factors.{show(target.key)}"
    if target.is_list:
        count = base.list_count(target.name)
        if target.index is not None and target.index >= count:
            raise ConfigError(
                f"{where}: index {target.index} is beyond cylinder.{target.name} of the base cylinder "
                f"({count} values, [0] to [{count - 1}])"
            )
        indices = range(count) if target.index is None else [target.index]
        return [(target.name, i) for i in indices]
    if target.section == "cylinder" and target.name in _MEMBER:
        name, i = _MEMBER[target.name]
        if base.n_stages != 2:
            raise ConfigError(
                f"{where}: a two-stage key, but the base cylinder has {base.n_stages} stages; "
                f'use "cylinder.{name}[{i}]"'
            )
        return [(name, i)]
    return [(target.section, target.name)]


_VALVE_WORDS = {"counterbalance": "a counterbalance valve", "pilot_check": "a pilot-operated check valve"}
"""What each kind of load-holding valve (``[load_holding] valve``) is called in a message."""


def not_acting(target: Target, base: Base) -> str | None:
    """Why a factor's value cannot change a run of ``base`` (None when it can): the key belongs to a
    component the rig does not use, such as the table of a load-holding valve of the kind not chosen
    (``pilot_check.pilot_ratio`` on a counterbalance rig). Every run of such a factor is the same run.
    """
    from dathc.io.config_keys import VALVES

    kind = base.loaded.system.holding
    if target.section in VALVES and target.section != kind:
        return (
            f"{target.key} does not act on this rig: its load-holding valve is {_VALVE_WORDS.get(kind, kind)} "
            f'(load_holding.valve = "{kind}"), so every value gives the same run; vary a [{kind}] key instead '
            "or leave the factor out"
        )
    return None


def _list_values(base: Base, name: str) -> list[Any]:
    """A list key of the base as text: as written where the file gives it, else from the resolved cylinder."""
    cyl = base.raw.get("cylinder", {})
    if name in cyl:
        return list(cyl[name])
    values = getattr(base.loaded.system.cylinder, name)
    return [format_value(float(v), STAGE_LISTS[name].spec) for v in values]


def apply(base: Base, values: dict[Target, float]) -> dict[str, Any]:
    """The system file of one run: a copy of the base with each factor's value [SI] put in.

    For a two-stage base the list keys are written through the paper's keys (``diameters[1]`` sets
    ``d2``) unless the base file gives the list itself.
    """
    data = copy.deepcopy(base.raw)
    for target, value in values.items():
        text = si_text(float(value), target.spec)
        for slot in slots(target, base):
            _put(data, base, slot, text)
    return data


def si_text(value: float, spec: Spec) -> str:
    """A value [SI] as input text in its SI unit, ``"0.19 m"``: exact (the float's repr, a factor of 1)
    and quick; messages about it are still in the display unit (``190 mm``)."""
    return f"{value!r} {spec.si}" if spec.si else repr(value)


def _put(data: dict[str, Any], base: Base, slot: tuple[str, int | str], text: str) -> None:
    first, second = slot
    if isinstance(second, str):  # a scalar key
        section = data.setdefault(first, {})
        if first == "cylinder" and second in _MEMBER and _MEMBER[second][0] in section:
            name, i = _MEMBER[second]
            section[name] = list(section[name])
            section[name][i] = text
        else:
            section[second] = text
        return
    name, i = first, second
    cyl = data.setdefault("cylinder", {})
    if name not in cyl and base.n_stages == 2:  # a two-stage file may spell the list by its paper keys
        cyl[STAGE_LISTS[name].two_stage[i]] = text
        return
    if name not in cyl:
        cyl[name] = _list_values(base, name)
    cyl[name] = list(cyl[name])
    cyl[name][i] = text


def apply_values(base: Base, values: dict[Target, float]) -> SystemValues:
    """The values of one run [SI]: the base's values with each factor's value set where :func:`apply`
    would write it, its range checked by the key it lands on, as a system file's value is.

    Raises
    ------
    ConfigError
        A value outside its key's range (``beam.G: 1000 kN must lie in ...``).
    """
    from dataclasses import replace

    from dathc.units import check_range

    sv = base.system_values()
    given = dict(sv.given)
    lists = {k: list(v) for k, v in sv.lists.items()}
    for target, value in values.items():
        v = float(value)
        for first, second in slots(target, base):
            if isinstance(second, str):  # a scalar key
                if first == "cylinder" and second in _MEMBER and _MEMBER[second][0] in lists:
                    name, i = _MEMBER[second]
                    lists[name][i] = check_range(v, STAGE_LISTS[name].spec, f"cylinder.{name}[{i}]")
                else:
                    given[f"{first}.{second}"] = check_range(v, SECTIONS[first][second], f"{first}.{second}")
                continue
            name, i = first, second
            if name not in lists and base.n_stages == 2:  # the list spelt by its paper keys (two stages only)
                key = STAGE_LISTS[name].two_stage[i]
                given[f"cylinder.{key}"] = check_range(v, SECTIONS["cylinder"][key], f"cylinder.{key}")
                continue
            if name not in lists:
                lists[name] = [float(x) for x in getattr(base.loaded.system.cylinder, name)]
            lists[name][i] = check_range(v, STAGE_LISTS[name].spec, f"cylinder.{name}[{i}]")
    return replace(sv, given=given, lists={k: tuple(v) for k, v in lists.items()})
