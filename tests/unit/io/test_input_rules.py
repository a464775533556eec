"""One strict rule for every input: system files, requirements files and the CLI's diameters.

A value is exactly ``<number> [<unit>]`` (a regex for the number, pint's unit parser for the unit),
at most 64 characters, a decimal point, a unit of the key's kind, inside the key's physical range;
a dimensional value in a file needs its unit. Every failure is one ConfigError line naming the key.
"""

from __future__ import annotations

import copy
import math
import tomllib
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dathc.cli.main import main
from dathc.design import example_requirements_text, requirements_from_dict, write_example_requirements
from dathc.errors import ConfigError
from dathc.io.config import (
    SECTIONS,
    LoadedSystem,
    example_system_text,
    load_system,
    load_system_file,
    resolved_toml,
    system_file_from_dict,
    system_from_dict,
)
from dathc.model.system import pack
from dathc.paper import system as paper_system


def _req(section: str, key: str, value: Any) -> Any:
    data = tomllib.loads(example_requirements_text())
    data[section][key] = value
    return requirements_from_dict(data)


def _sys_error(doc: dict[str, Any]) -> str:
    with pytest.raises(ConfigError) as err:
        system_from_dict(doc)
    msg = str(err.value)
    assert "\n" not in msg and "\r" not in msg
    return msg


def _req_error(section: str, key: str, value: Any) -> str:
    with pytest.raises(ConfigError) as err:
        _req(section, key, value)
    msg = str(err.value)
    assert "\n" not in msg
    return msg


def _cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    out, err = capsys.readouterr()
    return rc, out, err


# 1. one unit rule for both file types ----------------------------------------------------------


_SPEEDS = [
    ("1500 rpm", 25.0),
    ("1500 r/min", 25.0),
    ("1500 rev/min", 25.0),
    ("25 rev/s", 25.0),
    ("25 r/s", 25.0),
    ("25 Hz", 25.0),
    ("1800 RPM", 30.0),
]


def test_rotational_speed_reads_alike_in_system_and_requirements_files() -> None:
    for text, rev_per_s in _SPEEDS:
        sp, _ = system_from_dict({"pump": {"speed": text}})
        req = _req("pump", "speed", text)
        assert sp.pump.speed == req.pump.speed == rev_per_s, text  # a revolution is one turn, not 2 pi


# 2. bare numbers ------------------------------------------------------------------------------


def test_bare_number_for_a_dimensional_key_needs_a_unit() -> None:
    assert _sys_error({"beam": {"G": 58379.8}}) == 'beam.G: give a unit, for example "58.4 kN"'
    assert _sys_error({"cylinder": {"d1": "220"}}) == 'cylinder.d1: give a unit, for example "220 mm"'
    assert _sys_error({"solver": {"t_end": 60}}) == 'solver.t_end: give a unit, for example "100 s"'
    assert (
        _sys_error({"cylinder": {"strokes": [911, "848 mm"]}})
        == 'cylinder.strokes[0]: give a unit, for example "911 mm"'
    )
    assert _sys_error({"cylinder": {"masses": ["1 kg", 60]}}) == 'cylinder.masses[1]: give a unit, for example "120 kg"'
    assert _req_error("stroke", "x1max", 911) == 'stroke.x1max: give a unit, for example "911 mm"'
    assert _req_error("force", "max_pressure", 21) == 'force.max_pressure: give a unit, for example "21 MPa"'
    # dimensionless keys and the [time in s, command] points keep bare numbers
    sp, s = system_from_dict(
        {
            "fluid": {"eps": 0.002},
            "counterbalance": {"kappa": 4},
            "pump": {"volumetric_efficiency": 0.9},
            "solver": {"rtol": 1e-9},
            "command": {"points": [[0, 1], [40, 1], [40, -0.3], [80, -0.3]]},
        }
    )
    assert (sp.fluid.eps, sp.counterbalance.kappa, sp.pump.volumetric_efficiency, s.rtol) == (0.002, 4.0, 0.9, 1e-9)
    assert sp.command.times == (0.0, 40.0, 40.0, 80.0)
    assert _req("walls", "safety_factor", 2).walls.safety_factor == 2.0


def test_shipped_examples_give_every_dimensional_value_a_unit() -> None:
    from dathc.io.config_keys import STAGE_LISTS

    for stages in (2, 3):
        system = tomllib.loads(example_system_text(stages=stages))
        for section, specs in SECTIONS.items():
            for key, value in system[section].items():
                if section == "cylinder" and key in STAGE_LISTS:
                    assert stages == 3 and value and all(isinstance(v, str) for v in value), (key, value)
                else:
                    assert isinstance(value, str) != specs[key].dimensionless, (section, key, value)
    req = tomllib.loads(example_requirements_text())
    for section, table in req.items():
        for key, value in table.items():
            assert not isinstance(value, int | float) or key in {
                "efficiency",
                "volumetric_efficiency",
                "safety_factor",
                "lambda_max",
                "top",
            }, (section, key, value)
    text = example_requirements_text()
    assert "bare number:" not in text.lower() and "bare numbers: mm" not in text.lower()
    assert requirements_from_dict(req).pump.speed == 25.0


def test_cli_diameters_keep_bare_millimetres(capsys: pytest.CaptureFixture[str]) -> None:
    rc, out, _ = _cli(capsys, "check", "220", "180", "140", "125")
    assert rc == 1 and "lambda = 1.06" in out  # read as mm; the design violates the constraint (exit 1)
    rc, _, err = _cli(capsys, "check", "220,5", "180", "140", "125")
    assert rc == 2 and err.count("\n") == 1 and 'd1: "220,5" contains a comma; use a decimal point ("220.5")' in err


# 3. silent misreadings ------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("doc", "fragment"),
    [
        (
            {"cylinder": {"d1": "220,5 mm"}},
            'cylinder.d1: "220,5 mm" contains a comma; use a decimal point ("220.5 mm")',
        ),
        ({"fluid": {"beta": "1,2 GPa"}}, 'fluid.beta: "1,2 GPa" contains a comma; use a decimal point ("1.2 GPa")'),
        ({"beam": {"phi_max": "90 %"}}, 'beam.phi_max: expected an angle (deg, degree, rad, radian or °), got "90 %"'),
        ({"fluid": {"eps": "5 deg"}}, 'fluid.eps: expected a plain number (no unit), got "5 deg"'),
        ({"counterbalance": {"kappa": "3 mm"}}, "counterbalance.kappa: expected a plain number (no unit)"),
        ({"cylinder": {"d1": "2**8"}}, 'no arithmetic), got "2**8"'),
        ({"cylinder": {"d1": "220 mm + 1 m"}}, 'no arithmetic), got "220 mm + 1 m"'),
        ({"cylinder": {"d1": "9**9**9"}}, 'no arithmetic), got "9**9**9"'),
        ({"cylinder": {"d1": "(220) mm"}}, "cylinder.d1: expected a length"),
        ({"cylinder": {"d1": "220 pi mm"}}, 'cylinder.d1: unknown unit "pi mm"'),
        ({"cylinder": {"d1": "1" * 100_000}}, "cylinder.d1: a text of 100000 characters is too long for a value"),
        ({"cylinder": {"d1": "0" * 61 + "1 mm"}}, "at most 64"),
        ({"supply": {"p_k3": "2,1"}}, 'supply.p_k3: "2,1" contains a comma'),
        (
            {"cylinder": {"diameters": ["220,5 mm", "200 mm", "140 mm", "80 mm"]}},
            'cylinder.diameters[0]: "220,5 mm" contains a comma; use a decimal point ("220.5 mm")',
        ),
        ({"cylinder": {"strokes": ["1 m", "0.5 m + 1 m"]}}, 'no arithmetic), got "0.5 m + 1 m"'),
        (
            {"cylinder": {"masses": ["1" * 100_000, "1 kg"]}},
            "cylinder.masses[0]: a text of 100000 characters is too long",
        ),
    ],
)
def test_misreadings_are_refused(doc: dict[str, Any], fragment: str) -> None:
    assert fragment in _sys_error(doc)  # refused by the text rules, before pint sees anything


def test_requirements_file_refuses_the_same_misreadings() -> None:
    assert 'contains a comma; use a decimal point ("2.1 MPa")' in _req_error("force", "max_pressure", "2,1 MPa")
    assert "beam.phi_max: expected an angle" in _req_error("beam", "phi_max", "90 %")
    assert "no arithmetic" in _req_error("stroke", "x1max", "900 mm + 11 mm")
    assert "too long" in _req_error("stroke", "x1max", "9" * 10_000)


def test_percent_only_where_documented() -> None:
    sp, _ = system_from_dict(
        {"pump": {"volumetric_efficiency": "95 %"}, "command": {"points": [[0, "100 %"], [50, "100 %"], [50, "-20 %"]]}}
    )
    assert sp.pump.volumetric_efficiency == 0.95 and sp.command.values == (1.0, 1.0, -0.2)
    assert _req("force", "efficiency", "90 %").force.efficiency == 0.9
    assert "fluid.eps: expected a plain number (no unit)" in _sys_error({"fluid": {"eps": "0.1 %"}})


# 4. no tracebacks -----------------------------------------------------------------------------


def test_integers_beyond_float_range(tmp_path: Path) -> None:
    big = 10**400
    assert "cylinder.d1: an integer of 401 digits is too large" in _sys_error({"cylinder": {"d1": big}})
    assert "fluid.eps: an integer of 401 digits is too large" in _sys_error({"fluid": {"eps": big}})
    assert "cylinder.strokes[1]: an integer of 401 digits" in _sys_error({"cylinder": {"strokes": ["1 m", big]}})
    assert "force.efficiency: an integer of 401 digits is too large" in _req_error("force", "efficiency", big)
    assert "objective.top" in _req_error("objective", "top", big)
    path = tmp_path / "big.toml"
    path.write_text("[cylinder]\nd1 = 1" + "0" * 400 + "\n")
    with pytest.raises(ConfigError, match="cylinder.d1: an integer of 401 digits"):
        load_system(path)
    path.write_text("[cylinder]\nd1 = 1" + "0" * 5000 + "\n")  # beyond Python's int(str) digit limit
    with pytest.raises(ConfigError, match=r"big\.toml: malformed TOML: an integer has too many digits"):
        load_system(path)


def test_deep_nesting_is_one_line_naming_the_file(tmp_path: Path) -> None:
    path = tmp_path / "deep.toml"
    path.write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    with pytest.raises(ConfigError) as err:
        load_system(path)
    assert str(err.value) == f"{path}: malformed TOML: arrays or tables nested too deeply"


@pytest.mark.parametrize(
    ("diameters", "fragment"),
    [
        (("1e300", "1e299", "1e298", "1e297"), "d1 = 1e+300 mm must lie in [1, 5000] mm"),
        (("1e-300", "1e-301", "1e-302", "1e-303"), "d1 = 1e-300 mm must lie in [1, 5000] mm"),
        (("220 parsec", "180", "140", "125"), "mm must lie in [1, 5000] mm"),
        (("1" * 400, "180", "140", "125"), "too long"),
    ],
)
def test_cli_diameters_out_of_range(
    capsys: pytest.CaptureFixture[str], diameters: tuple[str, ...], fragment: str
) -> None:
    rc, out, err = _cli(capsys, "check", *diameters)
    assert rc == 2 and out == "" and err.startswith("dathc: error: ") and err.count("\n") == 1
    assert fragment in err


# 5. physical ranges ---------------------------------------------------------------------------


def test_every_key_has_a_physical_range() -> None:
    for section, specs in SECTIONS.items():
        for key, spec in specs.items():
            assert spec.low is not None or spec.high is not None, f"{section}.{key}"
            assert spec.range_text() != "any"


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        ({"fluid": {"p_tank": "1000 MPa"}}, "fluid.p_tank: 1000 MPa must lie in [-0.1, 1] MPa (gauge)"),
        ({"fluid": {"p_low": "0.05 MPa"}}, "fluid.p_low: 0.05 MPa must lie in (-0.101325, 0) MPa (gauge:"),
        ({"fluid": {"p_low": "-0.2 MPa"}}, "fluid.p_low: -0.2 MPa must lie in (-0.101325, 0) MPa"),
        ({"fluid": {"eps": 1000}}, "fluid.eps: 1000 must lie in (0, 1]"),
        ({"pump": {"volumetric_efficiency": 95}}, "pump.volumetric_efficiency: 95 must lie in (0, 1]"),
        ({"cylinder": {"d1": "220 parsec"}}, "mm must lie in [1, 5000] mm"),
        (
            {"cylinder": {"diameters": ["220 mm", "200 mm", "140 mm", "0.5 mm"]}},
            "cylinder.diameters[3]: 0.5 mm must lie in [1, 5000] mm",
        ),
        (
            {"cylinder": {"coulomb_friction": ["1 GN", "1 kN"]}},
            "cylinder.coulomb_friction[0]: 1e9 N must lie in (0, 1e7] N",
        ),
        ({"pump": {"speed": "1e6 rpm"}}, "pump.speed: 1e6 rpm must lie in [1, 20000] rpm"),
        ({"supply": {"p_k4": "5 MPa", "p_k3": "3 MPa"}}, "supply.p_k4: 5 MPa must be below supply.p_k3 = 3 MPa"),
        ({"beam": {"x_g": "1 km"}}, "beam.x_g: 1e6 mm must lie in [-100000, 100000] mm"),
        ({"dathc": {"version": "99.0"}}, "dathc.version: this file was written by dathc 99.0, newer than this dathc"),
        ({"dathc": {"version": "1.2.3,"}}, "dathc.version: expected a version"),
    ],
)
def test_nonsense_is_out_of_range(doc: dict[str, Any], message: str) -> None:
    assert message in _sys_error(doc)


def test_extreme_but_real_rig_passes() -> None:
    sp, _ = system_from_dict(
        {
            "fluid": {"beta": "2.2 GPa", "p_tank": "0.3 MPa", "p_low": "-0.1 MPa"},
            "pump": {"displacement": "500 mL/rev", "speed": "3000 rpm"},
            "supply": {"p_k3": "70 MPa", "p_k4": "0.5 MPa"},
            "counterbalance": {"p_mk": "75 MPa", "kappa": 10},
            "pdcv": {"q_rated": "1500 L/min"},
            "cylinder": {"d1": "900 mm", "d2": "850 mm", "d3": "700 mm", "d4": "500 mm", "x1max": "12 m"},
            "beam": {"x_o2": "20 m", "x_g": "40 m", "G": "5 MN"},
        }
    )
    assert sp.supply.p_k3 == 70e6 and sp.pump.rated_pressure == 70e6


# 6. derived defaults --------------------------------------------------------------------------


def test_derived_defaults_follow_their_source() -> None:
    loaded = system_file_from_dict(
        {"supply": {"p_k3": "30 MPa"}, "counterbalance": {"kappa": 4}, "pump": {"speed": "3000 rpm"}}
    )
    sp = loaded.system
    assert sp.pump.rated_pressure == 30e6
    assert sp.counterbalance.dp_open == pytest.approx(2.8e6)
    assert sp.supply.k_c4 == pytest.approx(2 * paper_system(8, "F1").supply.k_c4)
    assert sp.supply.k_r3 == pytest.approx(2 * paper_system(8, "F1").supply.k_r3)
    assert loaded.derived == ("pump.rated_pressure", "supply.k_c4", "supply.k_r3", "counterbalance.dp_open", "beam.J")
    given = system_file_from_dict({"supply": {"p_k3": "30 MPa"}, "pump": {"rated_pressure": "25 MPa"}})
    assert given.system.pump.rated_pressure == 25e6 and "pump.rated_pressure" not in given.derived
    # with nothing given, the derivations give the paper's rig exactly
    assert (pack(system_from_dict({})[0]) == pack(paper_system(8, "F1"))).all()


def test_resolved_file_marks_derived_values_and_round_trips() -> None:
    loaded = system_file_from_dict({"supply": {"p_k3": "30 MPa"}, "counterbalance": {"kappa": 4}})
    text = resolved_toml(loaded.system, loaded.settings)
    assert 'rated_pressure = "30 MPa"  # derived: = supply.p_k3' in text
    assert "dp_open = " in text and "# derived: = counterbalance.kappa x 0.7 MPa" in text
    assert "# derived: (4/3) (G/g) l_g^2" in text
    again = system_file_from_dict(tomllib.loads(text))
    assert again.system == loaded.system
    assert resolved_toml(again.system, again.settings) == text


def test_example_file_leaves_derived_values_to_follow() -> None:
    text = example_system_text()
    assert '# rated_pressure = "21 MPa"' in text and "derived: = supply.p_k3" in text
    data = tomllib.loads(text)
    data["supply"]["p_k3"] = "28 MPa"
    assert system_from_dict(data)[0].pump.rated_pressure == 28e6


# 7. resolved file without float noise --------------------------------------------------------


def test_resolved_values_in_display_units_without_noise() -> None:
    sp, s = system_from_dict({})
    text = resolved_toml(sp, s)
    for line in (
        'displacement = "45 mL"',
        'speed = "1500 rpm"',
        'd1 = "220 mm"',
        'p_k3 = "21 MPa"',
        'q_rated = "100 L/min"',
        'phi_max = "90 deg"',
        "eps = 0.001",
        'G = "58.3798 kN"',
    ):
        assert line in text, line
    assert "4.500000000000001e-05" not in text


_KEYS = [(s, k) for s, specs in SECTIONS.items() for k in specs]


@given(st.sampled_from(_KEYS), st.floats(0.0, 1.0))
@settings(max_examples=300, deadline=None)
def test_every_written_value_reads_back_to_the_identical_float(key: tuple[str, str], u: float) -> None:
    from dathc.units import format_value, read_value

    spec = SECTIONS[key[0]][key[1]]
    lo = spec.low if spec.low is not None else -1e6
    hi = spec.high if spec.high is not None else 1e6
    v = lo + (hi - lo) * u
    if not (spec.low is None or v > spec.low) or not (spec.high is None or v < spec.high):
        return
    text = format_value(v, spec)
    assert read_value(text, spec, "k") == v
    assert len(text) <= 64


def test_parameter_page_uses_the_init_files_units() -> None:
    from dathc.report.paramdoc import parameter_table_markdown

    md = parameter_table_markdown()
    assert "| `displacement` | 45 mL |" in md and "| `speed` | 1500 rpm |" in md
    assert "| `p_tank` | 0 MPa | [-0.1, 1] MPa (gauge) |" in md


# 8. injection ---------------------------------------------------------------------------------


def test_source_name_cannot_inject_lines() -> None:
    sp, s = system_from_dict({})
    evil = 'rig.toml\n[cylinder]\nd1 = "1 m"\u2028x'
    text = resolved_toml(sp, s, source=evil)
    assert text.count("\n[cylinder]") == 1 and "\u2028" not in text
    assert system_from_dict(tomllib.loads(text))[0] == sp
    example = example_system_text("a\nb = 1.toml")
    assert "\nb = 1" not in example
    tomllib.loads(example)


def test_keys_with_odd_characters_are_quoted_in_one_line() -> None:
    assert _sys_error({"cylinder": {"d\n1": "1 mm"}}).startswith('cylinder."d\\n1": unknown key')
    assert _sys_error({"a b\nc": {}}).startswith('"a b\\nc": unknown key')
    data = tomllib.loads(example_requirements_text())
    data["beam"]["x\ny"] = 1
    with pytest.raises(ConfigError, match=r'^beam\."x\\ny": unknown key'):
        requirements_from_dict(data)


# 9. load names --------------------------------------------------------------------------------


def test_load_names_are_case_insensitive() -> None:
    from dathc.model.tables import canonical_load, load_geometry

    assert canonical_load("f1") == canonical_load(" F1 ") == "F1"
    assert load_geometry("f3") == load_geometry("F3")
    with pytest.raises(ValueError, match="choose one of F1, F2, F3, F4"):
        canonical_load("F9")
    assert pack(paper_system(3, "f1")) == pytest.approx(pack(paper_system(3, "F1")))


# 10. command points ---------------------------------------------------------------------------


def test_command_points_are_bounded_before_validation() -> None:
    pts = [[i * 0.01, 1.0] for i in range(10_001)]
    msg = _sys_error({"command": {"points": pts}})  # refused on the count, before any point is validated
    assert msg.startswith("command.points: 10001 points, at most 10000")
    ok = [[i * 0.01, 1.0] for i in range(10_000)]
    assert len(system_from_dict({"command": {"points": ok}})[0].command.times) == 10_000
    retract = system_from_dict({"command": {"points": [[0, -0.2], [100, -0.2]]}})[0]
    assert retract.command.values == (-0.2, -0.2)


# 11. generated files name themselves ----------------------------------------------------------


def test_generated_files_name_themselves(tmp_path: Path) -> None:
    assert "# Run it with:   dathc simulate rig.toml --out run" in example_system_text("rig.toml")
    assert "dathc simulate 'my rig.toml'" in example_system_text("my rig.toml")
    assert "dathc design req2.toml --why" in example_requirements_text("req2.toml")
    path = write_example_requirements(tmp_path / "mine.toml")
    assert "# Run:  dathc design mine.toml " in path.read_text()


# 12. case and load survive a re-run -----------------------------------------------------------


def test_origin_is_written_and_read_back(tmp_path: Path) -> None:
    sp = paper_system(3, "F1")
    _, settings = system_from_dict({})
    text = resolved_toml(sp, settings, source="case 3, F1", origin={"case": 3, "load": "f1"})
    assert "\n[dathc]\nversion = " in text and "\ncase = 3\n" in text and '\nload = "F1"\n' in text
    path = tmp_path / "system.toml"
    path.write_text(text)
    loaded = load_system_file(path)
    assert isinstance(loaded, LoadedSystem)
    assert loaded.origin == {"case": 3, "load": "F1"} and loaded.system == sp
    assert load_system(path) == (loaded.system, loaded.settings)
    with pytest.raises(AttributeError):
        loaded.origin = {}  # type: ignore[misc]  # frozen
    assert "dathc.case: 13 is not a case of Table 3 (choose 1-12)" in _sys_error({"dathc": {"case": 13}})
    assert "dathc.load" in _sys_error({"dathc": {"load": "F9"}})
    assert "dathc.case" in _sys_error({"dathc": {"case": "3"}})
    # a hand-written file naming a case takes that case's diameters by default
    d = system_from_dict({"dathc": {"case": 3}})[0].cylinder
    ref = paper_system(3, "F1").cylinder
    assert d.diameters == ref.diameters


# 13. solver tolerance -------------------------------------------------------------------------


def test_rtol_is_the_solvers_converged_range() -> None:
    from dathc.solvers.driver import RTOL_MAX, RTOL_MIN

    for bad in (1e-3, 1e-12):
        msg = _sys_error({"solver": {"rtol": bad}})
        assert f"must lie in [{RTOL_MIN:g}, {RTOL_MAX:g}]" in msg and "see docs/solver.md" in msg
    assert system_from_dict({"solver": {"rtol": RTOL_MAX}})[1].rtol == RTOL_MAX


def test_loaded_system_defaults() -> None:
    data = copy.deepcopy(tomllib.loads(example_system_text()))
    loaded = system_file_from_dict(data)
    assert loaded.origin == {} and "pump.rated_pressure" in loaded.derived
    assert math.isclose(loaded.system.pump.speed, 25.0)
