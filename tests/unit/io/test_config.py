"""System files: units at the edge, defaults of the paper's rig, exact round trip, one-line errors."""

from __future__ import annotations

import math
import tomllib
from dataclasses import replace
from pathlib import Path

import pytest

from dathc.errors import ConfigError
from dathc.io.config import (
    SECTIONS,
    all_fields_covered,
    example_system_text,
    load_system,
    resolved_toml,
    system_from_dict,
)
from dathc.paper import system as paper_system
from dathc.solvers.driver import DEFAULT_RTOL


def _params(sp):  # type: ignore[no-untyped-def]
    from dathc.model.system import pack

    return pack(sp)


def test_every_parameter_has_a_key(monkeypatch: pytest.MonkeyPatch) -> None:
    assert all_fields_covered() == []
    assert "pilot_check" in SECTIONS  # the second load-holding valve kind (test_system_files_holding.py)
    # the cylinder's stage tuples are reached by their list keys, each with its two-stage keys
    from dathc.io import config_keys

    lists = dict(config_keys.STAGE_LISTS)
    stop = lists.pop("stop_damping")
    monkeypatch.setattr(config_keys, "STAGE_LISTS", lists)
    assert all_fields_covered() == ["cylinder.stop_damping"]
    lists["stop_damping"] = replace(stop, two_stage=("c01", "c23"))
    assert all_fields_covered() == ["cylinder.c23 (stop_damping)"]


def test_empty_file_is_the_paper_rig_case8_F1() -> None:
    sp, settings = system_from_dict({})
    assert (_params(sp) == _params(paper_system(8, "F1"))).all()
    assert settings.t_end is None and settings.rtol == DEFAULT_RTOL


def test_example_file_is_case8_F1_in_engineering_units() -> None:
    text = example_system_text()
    assert 'd1 = "220 mm"' in text and 'speed = "1500 rpm"' in text and 'displacement = "45 mL"' in text
    assert all(f"[{s}]" in text for s in SECTIONS)
    sp, _ = system_from_dict(tomllib.loads(text))
    ref = _params(paper_system(8, "F1"))
    assert _params(sp) == pytest.approx(ref, rel=1e-12)


def test_units_are_converted_to_si() -> None:
    sp, s = system_from_dict(
        {
            "cylinder": {"d1": "0.25 m", "d2": "200 mm", "d3": "14 cm", "d4": "80 mm"},
            "supply": {"p_k3": "210 bar"},
            "pump": {"speed": "25 rev/s", "displacement": "45 mL/rev"},
            "pdcv": {"q_rated": "120 L/min"},
            "beam": {"phi_max": "85 deg"},
            "command": {"points": [[0, 1.0], ["40 s", "100 %"], [40, "-30 %"], ["1.5 min", -0.3]]},
            "solver": {"t_end": "1 min", "dt_out": "5 ms"},
        }
    )
    assert sp.cylinder.diameters[:2] == pytest.approx((0.25, 0.2))
    assert sp.supply.p_k3 == pytest.approx(21e6)
    assert sp.pump.speed == pytest.approx(25.0) and sp.pump.displacement == pytest.approx(45e-6)
    assert sp.pdcv.q_rated == pytest.approx(2e-3)
    assert sp.beam.phi_max == pytest.approx(math.radians(85))
    assert sp.command.times == pytest.approx((0, 40, 40, 90)) and sp.command.values == pytest.approx((1, 1, -0.3, -0.3))
    assert s.t_end == pytest.approx(60.0) and s.dt_out == pytest.approx(0.005)


def test_resolved_text_reads_back_exactly() -> None:
    sp, s = system_from_dict(tomllib.loads(example_system_text()))
    text = resolved_toml(sp, s)
    assert "version" in text and "rtol" in text and 't_end = "100 s"' in text
    # the paper's counterbalance rig resolves as before the choice of valve: no [load_holding], no [pilot_check]
    assert "\n[counterbalance]\n" in text and "[load_holding]" not in text and "[pilot_check]" not in text
    sp2, s2 = system_from_dict(tomllib.loads(text))
    assert (_params(sp2) == _params(sp)).all()
    assert sp2.command == sp.command and s2.rtol == s.rtol and s2.dt_out == s.dt_out
    assert resolved_toml(sp2, s2) == text


@pytest.mark.parametrize(
    ("doc", "message"),
    [
        ({"cylinder": {"d9": "1 mm"}}, "cylinder.d9: unknown key; did you mean 'cylinder.d4'?"),
        ({"cylindr": {}}, "cylindr: unknown key; did you mean 'cylinder'?"),
        ({"cylinder": {"d4": "21 MPa"}}, 'cylinder.d4: expected a length, got "21 MPa"'),
        ({"cylinder": {"d4": "150 mm", "d3": "140 mm"}}, "cylinder.d4: 150 mm must be smaller than d3 = 140 mm"),
        ({"cylinder": {"d1": float("nan")}}, "cylinder.d1: nan is not finite"),
        ({"supply": {"p_k3": "inf MPa"}}, "supply.p_k3"),
        ({"pump": {"speed": "fast"}}, "pump.speed: expected a shaft speed"),
        ({"cylinder": {"d1": True}}, "cylinder.d1: expected a number"),
        ({"cylinder": {"d1": ["220 mm"]}}, "cylinder.d1: expected a number or a string with a unit"),
        (
            {"cylinder": {"diameters": ["220 mm", "200 mm", "140 mm", "21 MPa"]}},
            "cylinder.diameters[3]: expected a length",
        ),
        (
            {"cylinder": {"diameters": ["220 mm", "200 mm", "140 mm", "150 mm"]}},
            "cylinder.diameters: d4 = 150 mm must be",
        ),
        ({"cylinder": {"strokes": "911 mm"}}, "cylinder.strokes: expected a list, one value per stage"),
        ({"cylinder": {"masses": ["1 kg"]}}, "cylinder.masses: expected 2 values (one per stage), got 1"),
        ({"cylinder": {"masses": ["1 kg", "2 kg"], "m2": "2 kg"}}, "cylinder.m2 and cylinder.masses: give the masses"),
        ({"beam": {"G": "-5 kN"}}, "beam.G"),
        ({"command": {"points": [[0, 1.0], [10, 2.0]]}}, "command.points[1]: value 2 must lie in [-1, 1]"),
        ({"solver": {"rtol": 0.5}}, "solver.rtol"),
    ],
)
def test_bad_values_name_the_key(doc: dict, message: str) -> None:  # type: ignore[type-arg]
    with pytest.raises(ConfigError) as err:
        system_from_dict(doc)
    text = str(err.value)
    assert message in text and "\n" not in text


def test_three_stage_example_resolves_and_reads_back_exactly() -> None:
    sp, s = system_from_dict(tomllib.loads(example_system_text(stages=3)))
    assert sp.cylinder.n_stages == 3 and (sp.beam.x_o1, sp.beam.y_o1) == (1.2, -0.6)
    text = resolved_toml(sp, s)
    assert 'diameters = ["250 mm", "240 mm", "200 mm", "180 mm", "160 mm", "110 mm"]' in text
    assert 'x_o1 = "1200 mm"' in text and "\nd1 = " not in text
    assert 't_end = "200 s"' in text and "points = [[0.0, 1.0], [80.0, 1.0], [80.0, -0.2], [200.0, -0.2]]" in text
    sp2, s2 = system_from_dict(tomllib.loads(text))
    assert sp2 == sp and (s2.rtol, s2.dt_out, s2.t_end) == (s.rtol, s.dt_out, sp.command.t_end)
    assert resolved_toml(sp2, s2) == text


def test_missing_and_malformed_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="no such system file"):
        load_system(tmp_path / "nope.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[cylinder]\nd1 = = 3\n")
    with pytest.raises(ConfigError, match=r"line 2, column \d+"):
        load_system(bad)
