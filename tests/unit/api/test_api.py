"""The Python API (dathc.api): a rig from its file, changed by the file's keys, simulated, checked, assessed;
one rule for values (a unit on every dimensional value, as in a system file)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

import dathc
from dathc import api
from dathc.io.config import example_system_text, load_system_file, system_file_from_dict


@pytest.fixture(scope="module")
def rig_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("api") / "rig.toml"
    path.write_text(example_system_text(), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def rig(rig_file: Path) -> api.System:
    return dathc.System.from_file(rig_file)


# --------------------------------------------------------------------------- System


def test_from_file_is_the_file_as_the_commands_read_it(rig: api.System, rig_file: Path) -> None:
    loaded = load_system_file(rig_file)
    assert rig.parameters == loaded.system and rig.settings == loaded.settings
    assert rig.name == str(rig_file) and rig.n_stages == 2 and rig.origin == loaded.origin
    assert rig.get("cylinder.d4") == pytest.approx(0.08) and rig.get("cylinder.diameters[3]") == rig.get("cylinder.d4")
    assert rig.get("cylinder.masses") == rig.parameters.cylinder.masses
    with pytest.raises(dataclasses.FrozenInstanceError):
        rig.name = "other"  # type: ignore[misc]


def test_with_takes_the_files_keys_and_builds_as_the_file_would(rig: api.System) -> None:
    changed = rig.with_(**{"cylinder.d4": "110 mm", "cylinder.m1": "150 kg", "counterbalance.kappa": 4})
    text = dict(rig.raw, cylinder={**rig.raw.get("cylinder", {}), "d4": "110 mm", "m1": "150 kg"})
    text["counterbalance"] = {**rig.raw.get("counterbalance", {}), "kappa": 4}
    assert changed.parameters == system_file_from_dict(text).system  # the SI route equals the text route
    assert changed.get("cylinder.d4") == pytest.approx(0.11) and changed.get("cylinder.masses")[0] == 150.0
    assert rig.get("cylinder.d4") == pytest.approx(0.08)  # the original is unchanged
    assert "cylinder.d4 = 110 mm" in repr(changed)
    again = changed.with_(**{"cylinder.coulomb_friction": ["900 N", "700 N"]})
    assert again.parameters.cylinder.coulomb_friction == (900.0, 700.0) and again.get("cylinder.d4") == 0.11


def test_with_keeps_derived_defaults_following_their_sources(rig: api.System) -> None:
    lower = rig.with_(**{"supply.p_k3": "18 MPa"})
    assert lower.parameters.supply.p_k3 == pytest.approx(18e6)
    assert lower.parameters.pump.rated_pressure == pytest.approx(18e6)  # derived: = supply.p_k3


def test_with_sets_solver_and_valve_keys_by_the_files_rules(rig: api.System) -> None:
    other = rig.with_(**{"solver.t_end": "2 s", "solver.rtol": 1e-7, "load_holding.valve": "pilot_check"})
    assert other.settings.t_end == 2.0 and other.settings.rtol == 1e-7 and other.parameters.holding == "pilot_check"
    with pytest.raises(dathc.ConfigError, match=r"^solver.rtol: 0.001 must lie in"):
        rig.with_(**{"solver.rtol": 1e-3})


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"cylinder.d4": 110}, r'^cylinder.d4: give a unit, for example "\d+ mm"$'),
        ({"cylinder.d4": "110"}, r'^cylinder.d4: give a unit, for example "\d+ mm"$'),
        ({"solver.t_end": 65}, r'^solver.t_end: give a unit, for example "100 s"$'),
        (
            {"cylinder.d44": "1 mm"},
            r'^cylinder.d44: not a key of \[cylinder\] in a system file; did you mean "cylinder.d4"',
        ),
        ({"cylinder.d4": "150 mm"}, r"^cylinder.d4: 150 mm must be smaller than d3 = 140 mm"),
        ({"beam.G": "21 MPa"}, r"^beam.G: expected a force"),
        ({"cylinder.diameters[7]": "1 mm"}, r"^cylinder.diameters\[7\]: index 7 is beyond"),
        ({"cylinder.masses": ["1 kg"]}, r"^cylinder.masses: expected 2 values for this cylinder, got 1$"),
    ],
)
def test_with_refuses_in_one_line_naming_the_key(rig: api.System, change: dict[str, object], message: str) -> None:
    with pytest.raises(dathc.ConfigError, match=message) as err:
        rig.with_(**change)
    assert "\n" not in str(err.value)


def test_the_paper_rig_is_its_case_and_load() -> None:
    rig = dathc.System.paper(3, "f1")
    assert rig.origin == {"case": 3, "load": "F1"} and rig.get("cylinder.d3") == pytest.approx(0.11)
    assert rig.to_toml().count("[cylinder]") == 1
    assert system_file_from_dict(__import__("tomllib").loads(rig.to_toml())).system == rig.parameters


# --------------------------------------------------------------------------- check


def test_check_any_n_with_units_and_the_clis_count_message(rig: api.System) -> None:
    two = dathc.check("220 mm", "200 mm", "140 mm", "80 mm")
    assert two.lam == pytest.approx(dathc.check(rig).lam) and two.meets_constraint  # type: ignore[union-attr]
    three = dathc.check("250 mm", "240 mm", "200 mm", "185 mm", "150 mm", "120 mm")
    assert isinstance(three, dathc.NStageResult) and three.n_stages == 3 and len(three.terms) == 2
    with pytest.raises(dathc.ConfigError, match=r"^check: expected four diameters .* got 5$"):
        dathc.check("250 mm", "240 mm", "200 mm", "185 mm", "150 mm")
    with pytest.raises(dathc.ConfigError, match=r'^d5: give a unit, for example "'):
        dathc.check("250 mm", "240 mm", "200 mm", "185 mm", 150, "120 mm")
    with pytest.raises(dathc.DesignError, match="d3"):
        dathc.check("220 mm", "200 mm", "210 mm", "80 mm")


# --------------------------------------------------------------------------- simulate, assess


def test_simulate_honours_the_files_solver_section(tmp_path: Path) -> None:
    path = tmp_path / "short.toml"
    text = example_system_text().replace('# t_end = "100 s"', 't_end = "1 s"').replace('"0.01 s"', '"0.005 s"')
    path.write_text(text, encoding="utf-8")
    res = dathc.simulate(str(path))
    assert res["t"][-1] == pytest.approx(1.0) and len(res["t"]) == 201  # t_end and dt_out of the file
    shorter = dathc.simulate(dathc.System.from_file(path), t_end="0.5 s")
    assert shorter["t"][-1] == pytest.approx(0.5) and len(shorter["t"]) == 101
    with pytest.raises(dathc.ConfigError, match=r'^solver.t_end: give a unit, for example "100 s"$'):
        dathc.simulate(path, t_end=0.5)
    with pytest.raises(dathc.ConfigError, match=r"^max_wall_time: give a unit"):
        dathc.simulate(path, max_wall_time=60)
    with pytest.raises(TypeError, match="a dathc.System or the path"):
        dathc.simulate(42)  # type: ignore[arg-type]


def test_assess_gives_the_commands_verdict() -> None:
    runaway = dathc.System.paper(3, "F1").with_(**{"solver.t_end": "65 s"})
    a = dathc.assess(runaway, samples=0)
    assert a.level == "runs away" and not a.safe and a.monte_carlo is None
    assert a.nominal["overspeed_descent"] and not a.constraint.meets
    with pytest.raises(dathc.ConfigError, match="jobs: 0 must be at least 1"):
        dathc.assess(runaway, samples=0, jobs=0)


# --------------------------------------------------------------------------- design, sweep, the callable packages


def test_design_ranks_the_requirements_designs(tmp_path: Path) -> None:
    from dathc.design import example_requirements_text

    path = tmp_path / "req.toml"
    path.write_text(example_requirements_text("req.toml"), encoding="utf-8")
    found = dathc.design(path, top=3)
    assert len(found.best) == 3 and all(v.feasible for v in found.best) and found.verified is None
    assert len(found.to_frame()) == len(found.screen)
    with pytest.raises(dathc.ConfigError, match="objective: 'cheapest' is not an objective"):
        api.design(path, objective="cheapest")


def test_the_packages_are_callable_entries(monkeypatch: pytest.MonkeyPatch) -> None:
    import dathc.sweep

    seen: list[tuple[object, ...]] = []
    monkeypatch.setattr(dathc.sweep, "run", lambda *a, **k: seen.append((*a, k)) or "frame")
    assert dathc.sweep("s.toml", "store", jobs=2) == "frame"  # type: ignore[operator]
    assert seen == [("s.toml", "store", {"scheduler": None, "jobs": 2, "allow_large": False})]
    import dathc.assess.verdict  # the package's modules import as ever

    assert callable(dathc.assess) and callable(dathc.design) and dathc.assess.verdict.LEVELS
