"""A component parameter is declared once (its field's :func:`param`); everything else is generated from it.

For every component class: the declaration is complete, the system-file key carries the same unit,
range and doc, the packed numbers come from declared fields, and the solver's stiffness hints cover
every field declared stiff. Adding a parameter to a valve is its field declaration plus its test.
"""

from __future__ import annotations

import dataclasses
from dataclasses import MISSING, dataclass

import pytest

from dathc.io.config_keys import SECTIONS, STAGE_LISTS
from dathc.model import packing
from dathc.model.components import _valve_block, load_holding
from dathc.model.components._param import KEY, QUANTITIES, declared, documented, param, specs, stiff_fields
from dathc.model.components.pilot_check import PilotCheckParameters
from dathc.model.components.registry import COMPONENTS
from dathc.model.system import SystemParameters
from dathc.paper import system

ALL = list(COMPONENTS.items())


@pytest.mark.parametrize(("section", "cls"), ALL, ids=[s for s, _ in ALL])
def test_every_field_has_a_complete_declaration(section: str, cls: type) -> None:
    for f in dataclasses.fields(cls):
        assert KEY in f.metadata, f"{section}.{f.name} is not declared with param()"
        d = f.metadata[KEY]
        assert d.unit in QUANTITIES and d.display is not None, f"{section}.{f.name}"
        assert d.meaning and d.doc, f"{section}.{f.name}: no meaning or doc"
        assert "Table" in d.source or "assumed" in d.source, f"{section}.{f.name}: source {d.source!r}"
        assert d.bounds in ("[]", "(]", "[)", "()"), f"{section}.{f.name}"
        assert d.low is None or d.high is None or d.low < d.high, f"{section}.{f.name}"
        default = f.default
        values = default if isinstance(default, tuple) else () if default in (None, MISSING) else (default,)
        for v in values:  # a default lies inside its own range
            assert d.low is None or v > d.low or (v == d.low and d.bounds[0] == "["), f"{section}.{f.name}"
            assert d.high is None or v < d.high or (v == d.high and d.bounds[1] == "]"), f"{section}.{f.name}"
        # the class docstring's Attributes section is generated from the declaration
        assert f"{f.name} : " in (cls.__doc__ or ""), f"{section}.{f.name} missing from the docstring"


@pytest.mark.parametrize(("section", "cls"), ALL, ids=[s for s, _ in ALL])
def test_every_field_is_a_system_file_key_with_the_same_rule(section: str, cls: type) -> None:
    keys = SECTIONS[section]
    for name, d in declared(cls).items():
        for key, brief in d.keys or ((name, d.brief),):
            spec = keys[key]
            assert (spec.si, spec.unit, spec.low, spec.high, spec.bounds) == (
                d.spec().si,
                d.display,
                d.low,
                d.high,
                d.bounds,
            ), f"{section}.{key}"
            assert spec.kind == QUANTITIES[d.unit][0] and spec.doc == brief, f"{section}.{key}"
        if d.keys:  # a stage tuple is also a list key, each element with the same rule
            assert STAGE_LISTS[name].two_stage == tuple(k for k, _ in d.keys)
            assert STAGE_LISTS[name].spec.doc == d.brief
    # and no key without a declaration
    generated = {k for name, d in declared(cls).items() for k in ([k for k, _ in d.keys] or [name])}
    assert set(keys) == generated


def test_the_examples_are_the_defaults_of_the_paper_rig() -> None:
    sp = system(8, "F1")
    for section, cls in COMPONENTS.items():
        for name in specs(cls):
            value = getattr(getattr(sp, section), name)
            if isinstance(value, float) and section != "beam":
                assert SECTIONS[section][name].example == value, f"{section}.{name}"
    assert SECTIONS["cylinder"]["d1"].example == sp.cylinder.diameters[0]
    assert SECTIONS["beam"]["J"].example == pytest.approx(sp.beam.inertia)
    assert SECTIONS["beam"]["G"].example == sp.beam.G


@pytest.mark.parametrize("holding", list(load_holding.KINDS))
def test_every_packed_number_comes_from_a_declared_field(holding: str) -> None:
    sp = dataclasses.replace(system(8, "F1"), holding=holding)
    p = packing.pack(sp)
    derived = {s.name for s in packing.DERIVED}
    for i, s in enumerate(packing.SCALARS):
        if s.name in derived:
            continue
        section, name = s.name.split(".")
        d = declared(COMPONENTS[section])[name]
        assert d.packed and s.unit == d.unit, s.name
        assert p[i] == getattr(getattr(sp, section), name), s.name
    # every field declared packed is packed (a valve's in its block)
    packed = {s.name for s in packing.SCALARS}
    for section, cls in COMPONENTS.items():
        if section in load_holding.KINDS:
            continue
        for name, d in declared(cls).items():
            assert not d.packed or f"{section}.{name}" in packed, f"{section}.{name}"
    # the valve's block: named, every name a declared field but the derived K_m and the kind's
    # BLOCK_DERIVED (the counterbalance valve's tau_p), values equal
    valve = sp.load_holding_valve
    block = p[packing.HOLDING : packing.HOLDING + load_holding.BLOCK]
    own = declared(type(valve))
    for name, value in zip(load_holding.names(holding), block, strict=True):
        if name == "-":
            assert value == 0.0
            continue
        assert name == "K_m" or name in getattr(type(valve), "BLOCK_DERIVED", ()) or own[name].packed, name
        assert value == getattr(valve, name), name
    assert {n for n, d in own.items() if d.packed} <= set(load_holding.names(holding))


@pytest.mark.parametrize("holding", list(load_holding.KINDS))
def test_the_stiffness_hints_cover_every_field_declared_stiff(holding: str) -> None:
    from dathc.solvers import driver

    sp = dataclasses.replace(system(8, "F1"), holding=holding)
    hints = {(c, n): (s, u) for c, n, s, u in driver._stiff_hints(sp)}
    expected = {
        (section, name): (d.stiff, d.unit)
        for section, cls in COMPONENTS.items()
        if section not in load_holding.KINDS or section == holding
        for name, d in declared(cls).items()
        if d.stiff
    }
    assert hints == expected
    assert any(c == holding for c, _ in hints)  # every valve kind has stiff parameters, the chosen one named
    assert not any(c in load_holding.KINDS and c != holding for c, _ in hints)
    # a stiff value of the chosen kind is named in the advice
    stiff = dataclasses.replace(sp.load_holding_valve, tau_m=1e-4)
    sp = dataclasses.replace(sp, **{holding: stiff})
    assert any(s.startswith(f"{holding}.tau_m = 0.0001 s") for s in driver.stiffness_suspects(sp))


def test_adding_a_parameter_to_a_valve_is_one_declaration() -> None:
    """A new field of a valve kind (here a subclass standing in for the edited class) reaches its key's
    spec, its doc, its block slot and the stiffness hints with no other edit."""

    @documented
    @dataclass(frozen=True)
    class Extended(PilotCheckParameters):
        """A pilot-operated check valve with a damping orifice."""

        tau_pilot: float = param(
            0.01, unit="s", display="ms", low=0.0, high=10.0, bounds="(]", packed=True, stiff=-1,
            meaning="pilot-line time constant", source="assumed: a small damping orifice",
            doc="Pilot-line time constant [s]. Assumed: 0.01, a small damping orifice.",
        )  # fmt: skip

    spec = specs(Extended)["tau_pilot"]
    assert (spec.unit, spec.si, spec.kind, spec.example) == ("ms", "s", "a time", 0.01)
    assert spec.doc == "pilot-line time constant; assumed: a small damping orifice"
    assert _valve_block.layout(Extended)[-1] == "tau_pilot"
    assert _valve_block.values(Extended())[-1] == 0.01
    assert stiff_fields(Extended)["tau_pilot"] == -1
    assert "tau_pilot : float\n    Pilot-line time constant [s]." in (Extended.__doc__ or "")


def test_param_refuses_an_undeclared_unit() -> None:
    with pytest.raises(ValueError, match="unit 'furlong' is not a declared quantity"):
        param(1.0, unit="furlong", meaning="m", source="assumed", doc="d")


def test_every_system_component_is_registered() -> None:
    parts = {f.name: str(f.type) for f in dataclasses.fields(SystemParameters) if str(f.type).endswith("Parameters")}
    assert set(parts) == set(COMPONENTS)
    assert all(parts[name] == cls.__name__ for name, cls in COMPONENTS.items())


def test_a_derived_default_is_declared_with_the_parameter_it_derives() -> None:
    """``param(derived=...)`` is the one place of a derived default: the system file's ``DERIVED`` and
    ``J_RULE``, the resolved file's comments and docs/parameters.md read it; with the paper's values
    each rule gives the class default exactly, and its sources are keys of the system file."""
    from dathc.io.config_keys import DERIVED, J_RULE, class_defaults
    from dathc.report.paramdoc import parameter_table_markdown

    declared_rules = {
        f"{section}.{name}": d.derived
        for section, cls in ALL
        for name, d in declared(cls).items()
        if d.derived is not None
    }
    assert set(declared_rules) == {*DERIVED, "beam.J"}
    assert all(DERIVED[key] is declared_rules[key] for key in DERIVED) and declared_rules["beam.J"].text == J_RULE
    paper = {f"{s}.{k}": v for s, _ in ALL for k, v in class_defaults(s).items()}
    for key, d in DERIVED.items():
        assert d.rule is not None and d.rule(paper) == paper[key], key
        assert all(s.split(".")[1] in SECTIONS[s.split(".")[0]] for s in d.sources), key
        assert f"(derived: {d.text})" in parameter_table_markdown(), key
