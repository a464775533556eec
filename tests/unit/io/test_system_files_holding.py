"""System files choose the load-holding valves: ``[load_holding] valve`` and the ``[pilot_check]`` table.

A file without the new tables is the paper's counterbalance rig as before (its resolved file byte for
byte); a pilot-check file reads in engineering units, resolves and reads back to an equal system; the
choice and every new key fail with one line naming the key; every field is reachable from a file.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import fields
from pathlib import Path
from typing import Any

import pytest

from dathc.cli.main import main
from dathc.errors import ConfigError
from dathc.io import config_keys
from dathc.io.config import (
    SECTIONS,
    all_fields_covered,
    example_system_text,
    load_system_file,
    resolved_toml,
    system_file_from_dict,
    system_from_dict,
)
from dathc.io.config_keys import LOAD_HOLDING_DEFAULT, TOP_KEYS, VALVES
from dathc.model import packing
from dathc.model.components import load_holding
from dathc.model.components.counterbalance import CounterbalanceParameters
from dathc.model.components.load_holding import BLOCK, KINDS
from dathc.model.components.pilot_check import PilotCheckParameters
from dathc.model.system import pack
from dathc.paper import system as paper_system
from dathc.units import read_value

PILOT: dict[str, Any] = {
    "load_holding": {"valve": "pilot_check"},
    "pilot_check": {"pilot_ratio": 6, "p_spring": "3 bar", "q_main": "80 L/min", "tau_m": "50 ms"},
}
TODAYS_TABLES = ["dathc", "fluid", "pump", "supply", "pdcv", "counterbalance", "cylinder", "beam", "command", "solver"]
"""The tables of a resolved counterbalance file, as before the choice of valve existed."""


def _error(doc: dict[str, Any]) -> str:
    with pytest.raises(ConfigError) as err:
        system_from_dict(doc)
    msg = str(err.value)
    assert "\n" not in msg and "\r" not in msg
    return msg


def _tables(text: str) -> list[str]:
    return re.findall(r"^\[(\w+)\]$", text, flags=re.M)


def _resolved(doc: dict[str, Any]) -> str:
    loaded = system_file_from_dict(doc)
    return resolved_toml(loaded.system, loaded.settings)


# 1. the choice ---------------------------------------------------------------------------------


def test_the_valves_are_the_registered_kinds_each_with_its_table() -> None:
    assert VALVES == tuple(KINDS) == ("counterbalance", "pilot_check") and LOAD_HOLDING_DEFAULT == "counterbalance"
    for valve in VALVES:
        assert config_keys._CLASSES[valve] is KINDS[valve] and set(SECTIONS[valve]) == {
            f.name for f in fields(KINDS[valve])
        }
    # the choice stands right before the valves' tables
    assert TOP_KEYS.index("load_holding") + 1 == TOP_KEYS.index("counterbalance") < TOP_KEYS.index("pilot_check")


def test_a_file_without_the_new_tables_is_todays_counterbalance_rig() -> None:
    sp = system_from_dict({})[0]
    assert sp.holding == "counterbalance" and sp.load_holding_valve is sp.counterbalance
    assert sp.pilot_check == PilotCheckParameters() and sp.counterbalance == CounterbalanceParameters()
    assert (pack(sp) == pack(paper_system(8, "F1"))).all()
    text = _resolved({})
    assert _tables(text) == TODAYS_TABLES and "load_holding" not in text and "pilot_check" not in text
    # saying the default, or giving an empty [pilot_check], resolves to the same file byte for byte
    assert _resolved({"load_holding": {"valve": "counterbalance"}, "pilot_check": {}}) == text
    assert _resolved({"load_holding": {}}) == text


def test_pilot_check_values_in_engineering_units() -> None:
    sp = system_from_dict(PILOT)[0]
    assert sp.holding == "pilot_check" and sp.load_holding_valve is sp.pilot_check
    pc, ref = sp.pilot_check, PilotCheckParameters()
    assert (pc.pilot_ratio, pc.p_spring, pc.tau_m) == (6.0, pytest.approx(0.3e6), pytest.approx(0.05))
    assert pc.q_main == pytest.approx(80e-3 / 60)
    assert (pc.dp_open, pc.dp_main, pc.p_ck, pc.k_c, pc.V_line, pc.p_tr) == (
        ref.dp_open,
        ref.dp_main,
        ref.p_ck,
        ref.k_c,
        ref.V_line,
        ref.p_tr,
    )
    assert sp.counterbalance == system_from_dict({})[0].counterbalance
    # the compiled model gets the pilot-check kind and its opening law
    p = pack(sp)
    assert p[packing.SLOT["holding_kind"]] == VALVES.index("pilot_check") == 1
    block = dict(zip(load_holding.names("pilot_check"), p[packing.HOLDING : packing.HOLDING + BLOCK], strict=True))
    law = [block[n] for n in ("pilot_ratio", "p_spring", "dp_open", "tau_m")]
    assert law == pytest.approx([6.0, 0.3e6, ref.dp_open, 0.05]) and block["K_m"] == pytest.approx(pc.K_m)


def test_pilot_check_resolved_file_writes_the_choice_and_reads_back_equal() -> None:
    loaded = system_file_from_dict(PILOT)
    text = resolved_toml(loaded.system, loaded.settings)
    tables = _tables(text)
    assert tables[tables.index("pdcv") + 1 :][:4] == ["load_holding", "counterbalance", "pilot_check", "cylinder"]
    assert '\n[load_holding]\nvalve = "pilot_check"\n' in text
    assert '# not used (load_holding.valve = "pilot_check")' in text.split("[counterbalance]")[0].splitlines()[-1]
    block = text.split("\n[pilot_check]\n")[1].split("\n\n")[0]
    assert 'pilot_ratio = 6.0\np_spring = "0.3 MPa"' in block and 'tau_m = "0.05 s"' in block
    assert [line.split(" = ")[0] for line in block.splitlines()] == list(SECTIONS["pilot_check"])
    again = system_file_from_dict(tomllib.loads(text))
    assert again.system == loaded.system and again.system.holding == "pilot_check"
    assert resolved_toml(again.system, again.settings) == text


def test_an_unused_table_is_checked_kept_where_given_and_takes_no_part() -> None:
    doc = {"pilot_check": {"pilot_ratio": 8}}
    loaded = system_file_from_dict(doc)
    assert loaded.system.holding == "counterbalance" and loaded.system.pilot_check.pilot_ratio == 8.0
    assert (pack(loaded.system) == pack(paper_system(8, "F1"))).all()
    text = resolved_toml(loaded.system, loaded.settings)
    assert "[load_holding]" not in text
    assert (
        '# not used (load_holding.valve = "counterbalance"); kept so the file reads back the same\n[pilot_check]\n'
        in text
    )
    assert system_file_from_dict(tomllib.loads(text)).system == loaded.system
    # checked although unused
    assert "pilot_check.p_spring: 50 MPa must lie in (0, 10] MPa" in _error({"pilot_check": {"p_spring": "50 MPa"}})
    assert "counterbalance.kappa" in _error({**PILOT, "counterbalance": {"kappa": -1}})


# 2. the example files ----------------------------------------------------------------------------


@pytest.mark.parametrize("stages", [2, 3])
def test_switching_an_example_to_pilot_check_is_one_line(stages: int) -> None:
    text = example_system_text(stages=stages)
    data = tomllib.loads(text)
    assert data["load_holding"] == {"valve": "counterbalance"} and data["pilot_check"] == {}
    assert "\n# pilot_ratio = 4.0 " in text and '\n# p_spring = "0.2 MPa" ' in text
    assert _tables(text)[_tables(text).index("pdcv") + 1 :][:3] == ["load_holding", "counterbalance", "pilot_check"]
    assert system_from_dict(data)[0].pilot_check == PilotCheckParameters()  # exactly: the resolved file leaves it out
    data["load_holding"]["valve"] = "pilot_check"
    sp = system_from_dict(data)[0]
    assert sp.holding == "pilot_check" and sp.pilot_check == PilotCheckParameters()


def test_the_commented_pilot_check_lines_are_its_defaults_in_units() -> None:
    text = example_system_text()
    block = text.split("\n[pilot_check]\n")[1].split("\n\n")[0]
    live = tomllib.loads("\n".join(line[2:] for line in block.splitlines()))
    assert list(live) == list(SECTIONS["pilot_check"])
    ref = PilotCheckParameters()
    for key, value in live.items():
        spec = SECTIONS["pilot_check"][key]
        assert isinstance(value, str) != spec.dimensionless, key
        assert read_value(value, spec, key) == pytest.approx(getattr(ref, key), rel=1e-12), key


# 3. one-line errors ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        (
            {"load_holding": {"valve": "pilot-check"}},
            'load_holding.valve: "pilot-check" is not a load-holding valve (choose "counterbalance" or "pilot_check"); '
            'did you mean "pilot_check"?',
        ),
        (
            {"load_holding": {"valve": "ball"}},
            'load_holding.valve: "ball" is not a load-holding valve (choose "counterbalance" or "pilot_check")',
        ),
        ({"load_holding": {"valve": "Counterbalance"}}, 'did you mean "counterbalance"?'),
        (
            {"load_holding": {"valve": 3}},
            'load_holding.valve: expected a string, "counterbalance" or "pilot_check", got 3',
        ),
        (
            {"load_holding": {"valves": "pilot_check"}},
            "load_holding.valves: unknown key; did you mean 'load_holding.valve'?",
        ),
        ({"load_holdng": {"valve": "pilot_check"}}, "load_holdng: unknown key; did you mean 'load_holding'?"),
        (
            {"load_holding": "pilot_check"},
            'load_holding: expected a table, such as [load_holding] valve = "pilot_check", got "pilot_check"',
        ),
        (
            {"pilot_check": {"pilot_ration": 4}},
            "pilot_check.pilot_ration: unknown key; did you mean 'pilot_check.pilot_ratio'?",
        ),
        ({"pilot_chek": {}}, "pilot_chek: unknown key; did you mean 'pilot_check'?"),
        ({"pilot_check": {"p_spring": 0.2}}, 'pilot_check.p_spring: give a unit, for example "0.2 MPa"'),
        ({"pilot_check": {"tau_m": "2 MPa"}}, 'pilot_check.tau_m: expected a time, got "2 MPa"'),
        ({"pilot_check": {"pilot_ratio": 0}}, "pilot_check.pilot_ratio: 0 must be greater than zero (range (0, 100])"),
        ({"pilot_check": {"q_main": "1e6 L/min"}}, "pilot_check.q_main: 1e6 L/min must lie in [0.01, 10000] L/min"),
    ],
)
def test_bad_choice_or_pilot_check_value_names_the_key(doc: dict[str, Any], message: str) -> None:
    msg = _error(doc)
    assert message in msg, msg
    if "did you mean" not in message and "valve:" in message:
        assert "did you mean" not in msg


def test_cli_refuses_a_bad_valve_in_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rig = tmp_path / "rig.toml"
    rig.write_text(example_system_text().replace('valve = "counterbalance"', 'valve = "pilot"'), encoding="utf-8")
    assert main(["simulate", str(rig), "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(
        'dathc: error: load_holding.valve: "pilot" is not a load-holding valve'
    )
    assert not (tmp_path / "run").exists()


# 4. specs and coverage ---------------------------------------------------------------------------


def test_every_pilot_check_key_has_a_unit_a_physical_range_and_says_why_assumed() -> None:
    ref = PilotCheckParameters()
    for f in fields(PilotCheckParameters):
        spec = SECTIONS["pilot_check"][f.name]
        assert re.search(r"; assumed: [^,;]+, \w", spec.doc), (f.name, spec.doc)  # the value, then the reason
        assert spec.low is not None and spec.high is not None and spec.high > spec.low, f.name
        assert spec.example == getattr(ref, f.name), f.name  # the example file shows the default
        assert spec.low < getattr(ref, f.name) <= spec.high, f.name
        assert spec.dimensionless == (f.name == "pilot_ratio"), f.name


def test_every_system_field_is_reached_and_a_missing_key_is_caught(monkeypatch: pytest.MonkeyPatch) -> None:
    assert all_fields_covered() == []
    keys = dict(SECTIONS["pilot_check"])
    del keys["p_spring"]
    with monkeypatch.context() as m:
        m.setitem(config_keys.SECTIONS, "pilot_check", keys)
        assert all_fields_covered() == ["pilot_check.p_spring"]
    with monkeypatch.context() as m:
        m.delitem(config_keys._CLASSES, "pilot_check")
        assert all_fields_covered() == ["pilot_check (no [pilot_check] table)"]
    with monkeypatch.context() as m:
        m.setattr(config_keys, "LOAD_HOLDING_KEYS", ())
        assert all_fields_covered() == ["holding (load_holding.valve)", "opening (load_holding.opening)"]
    with monkeypatch.context() as m:
        m.setattr(config_keys, "TOP_KEYS", tuple(k for k in TOP_KEYS if k != "load_holding"))
        assert all_fields_covered() == ["holding (load_holding.valve)", "opening (load_holding.opening)"]
    assert all_fields_covered() == []


def test_parameter_page_documents_the_pilot_check_valve_and_the_choice() -> None:
    from dathc.report.paramdoc import parameter_table_markdown

    md = parameter_table_markdown()
    assert "## `pilot_check` — `PilotCheckParameters`" in md
    assert "| `pilot_ratio` | 4.0 | (0, 100] | Pilot piston area over seat area R [-]. Assumed:" in md
    assert "| `p_spring` | 0.2 MPa | (0, 10] MPa |" in md and "| `tau_m` | 0.02 s | [0.0001, 100] s |" in md
    assert '| `load_holding.valve` | counterbalance | "counterbalance" or "pilot_check" |' in md


# 5. a run ----------------------------------------------------------------------------------------


def test_a_pilot_check_file_runs_and_its_run_keeps_the_choice(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rig = tmp_path / "rig.toml"
    assert main(["init", str(rig)]) == 0
    rig.write_text(rig.read_text().replace('valve = "counterbalance"', 'valve = "pilot_check"'), encoding="utf-8")
    assert main(["simulate", str(rig), "--out", str(tmp_path / "run"), "--t-end", "3"]) == 0
    capsys.readouterr()
    resolved = (tmp_path / "run" / "system.toml").read_text()
    assert '[load_holding]\nvalve = "pilot_check"' in resolved
    run = load_system_file(tmp_path / "run" / "system.toml").system
    assert run == load_system_file(rig).system and run.load_holding_valve == PilotCheckParameters()


# 3. the counterbalance valve's opening law (issue 20) ----------------------------------------------


def test_the_lagged_opening_is_a_named_option_never_the_default() -> None:
    assert system_from_dict({})[0].opening == "as_built"
    sp = system_from_dict({"load_holding": {"opening": "lagged"}})[0]
    assert sp.opening == "lagged" and sp.holding == "counterbalance"
    assert pack(sp)[packing.SLOT["holding_opening"]] == 1.0
    text = _resolved({"load_holding": {"opening": "lagged"}})
    assert '\n[load_holding]\nvalve = "counterbalance"\nopening = "lagged"' in text
    assert system_file_from_dict(tomllib.loads(text)).system == sp
    # saying the default changes nothing in the resolved file
    assert _resolved({"load_holding": {"opening": "as_built"}}) == _resolved({})


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        (
            {"load_holding": {"opening": "lag"}},
            'load_holding.opening: "lag" is not an opening law (choose "as_built" or "lagged"); did you mean "lagged"?',
        ),
        ({"load_holding": {"opening": 1}}, 'load_holding.opening: expected a string, "as_built" or "lagged", got 1'),
        (
            {"load_holding": {"valve": "pilot_check", "opening": "lagged"}},
            'load_holding.opening: "lagged" applies to load_holding.valve = "counterbalance" only',
        ),
    ],
)
def test_a_bad_opening_names_the_key(doc: dict[str, Any], message: str) -> None:
    assert _error(doc) == message
