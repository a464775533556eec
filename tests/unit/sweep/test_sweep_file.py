"""The sweep file: every class of bad file exits 2 with one line naming the key and the rule; the
factor keys reach the right system-file values (scalar, list element, whole list, N stages)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dathc.cli.main import main
from dathc.io.config import system_file_from_dict
from dathc.sweep.keys import apply
from dathc.sweep.plan import make_plan
from dathc.sweep.spec import load_sweep, resolved_text, sweep_from_dict

GOOD = 'method = "random"\nsamples = 2\n[factors]\n"beam.G" = { low = "40 kN", high = "80 kN" }\n'

BAD = [
    (
        'methd = "lhs"\n[factors]\n"beam.G" = { values = ["50 kN"] }',
        'methd: not a key of a sweep file; did you mean "method"?',
    ),
    ('method = "lhss"\n[factors]\n"beam.G" = { values = ["50 kN"] }', 'method: "lhss" is not a sampling method'),
    (
        '[factors]\n"beam.g" = { values = ["50 kN"] }',
        'factors."beam.g": not a key of [beam] in a system file; did you mean "beam.G"?',
    ),
    ('[factors]\n"bem.G" = { values = ["50 kN"] }', 'did you mean "beam.G"?'),
    ('[factors]\n"beam.G" = { values = ["50 MPa"] }', 'factors."beam.G".values[0]: expected a force'),
    ('[factors]\n"beam.G" = { values = [50] }', 'factors."beam.G".values[0]: give a unit, for example "58.4 kN"'),
    ('[factors]\n"beam.G" = { values = ["50,5 kN"] }', "contains a comma"),
    (
        '[factors]\n"cylinder.d2" = { values = ["2000 m"] }',
        'factors."cylinder.d2".values[0]: 2e6 mm must lie in [1, 5000] mm',
    ),
    (
        '[factors]\n"beam.G" = { low = "80 kN", high = "40 kN" }',
        'factors."beam.G": low "80 kN" must be below high "40 kN"',
    ),
    ('[factors]\n"beam.G" = { low = "40 kN" }', 'factors."beam.G": give high'),
    (
        '[factors]\n"beam.G" = { lo = "40 kN", high = "80 kN" }',
        'factors."beam.G".lo: not a key of a factor; did you mean "low"?',
    ),
    ('[factors]\n"beam.G" = { values = ["50 kN"], low = "40 kN" }', "give exactly one of values, low and high"),
    (
        '[factors]\n"beam.G" = { distribution = "normal", mean = "50 kN", sd = "5 kN" }',
        "a normal distribution has no grid",
    ),
    (
        'method = "lhs"\nsamples = 4\n[factors]\n"beam.G" = { distribution = "gauss", mean = "50 kN", sd = "5 kN" }',
        'factors."beam.G".distribution: "gauss" is not a distribution',
    ),
    (
        'method = "lhs"\nsamples = 4\n[factors]\n"beam.G" = { distribution = "normal", mean = "50 kN", sd = "-5 kN" }',
        'factors."beam.G".sd: "-5 kN" must be greater than zero',
    ),
    (
        '[factors]\n"beam.G" = { series = "GB/T 2348" }',
        'factors."beam.G".series: only one diameter takes a standard series',
    ),
    (
        '[factors]\n"cylinder.d1" = { series = "ISO 9999" }',
        'factors."cylinder.d1".series: "ISO 9999" is not a standard series',
    ),
    (
        '[factors]\n"cylinder.d2" = { values = ["190 mm"] }\n"cylinder.diameters[1]" = { values = ["190 mm"] }',
        "sets the same value",
    ),
    (
        '[factors]\n"cylinder.diameters[4]" = { values = ["100 mm"] }',
        "index 4 is beyond cylinder.diameters of the base cylinder",
    ),
    ('[factors]\n"beam.G[0]" = { values = ["50 kN"] }', "beam.G is not a list key"),
    ('method = "lhs"\n[factors]\n"beam.G" = { values = ["50 kN"] }', "samples: give the number of runs"),
    ('samples = 4\n[factors]\n"beam.G" = { values = ["50 kN"] }', "samples: a grid runs every combination"),
    ('method = "lhs"\nsamples = 0\n[factors]\n"beam.G" = { values = ["50 kN"] }', "samples: expected a whole number"),
    (
        'method = "lhs"\nsamples = 4\nseed = -1\n[factors]\n"beam.G" = { values = ["50 kN"] }',
        "seed: expected a whole number",
    ),
    ("[factors]\n", "factors: give at least one factor"),
    ('[factors]\n"beam.G" = "50 kN"', 'factors."beam.G": expected a table'),
    (
        '[scenario]\nt_ende = "20 s"\n[factors]\n"beam.G" = { values = ["50 kN"] }',
        'scenario.t_ende: not a key of [scenario]; did you mean "t_end"?',
    ),
    (
        '[scenario]\nt_end = "20"\n[factors]\n"beam.G" = { values = ["50 kN"] }',
        'scenario.t_end: give a unit, for example "100 s"',
    ),
    ('base = "missing.toml"\n[factors]\n"beam.G" = { values = ["50 kN"] }', "base: "),
    ('[factors\n"beam.G" = 1', "malformed TOML"),
    (
        'method = "list"\n[factors]\n"beam.G" = { values = ["50 kN", "60 kN"] }\n'
        '"pump.speed" = { values = ["1500 rpm"] }',
        'factors."pump.speed": 1 values, but factors."beam.G" has 2; a list sweep needs one value per run',
    ),
    (
        'method = "list"\nsamples = 2\n[factors]\n"beam.G" = { values = ["50 kN"] }',
        "samples: a list sweep runs the rows",
    ),
    (
        'method = "list"\n[factors]\n"beam.G" = { low = "40 kN", high = "80 kN" }',
        'factors."beam.G": a list sweep takes values = [...] for every factor',
    ),
]


@pytest.mark.parametrize(("text", "fragment"), BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_a_bad_sweep_file_is_one_line_and_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, fragment: str
) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(text)
    assert main(["sweep", str(f), "--out", str(tmp_path / "store"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("dathc: error: "), err
    assert fragment in err, err
    assert not (tmp_path / "store").exists()  # nothing written for a bad file


def test_a_bad_base_names_its_file_and_key(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "rig.toml").write_text('[cylinder]\nd4 = "250 mm"\n')
    f = tmp_path / "sweep.toml"
    f.write_text('base = "rig.toml"\n' + GOOD)
    assert main(["sweep", str(f), "--out", str(tmp_path / "store")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("dathc: error: base rig.toml: cylinder.d4:") and err.count("\n") == 1, err


def test_bad_options_are_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(GOOD)
    for extra, fragment in ((["--scheduler", "nowhere"], "--scheduler: expected local:N"), (["--jobs", "0"], "--jobs")):
        assert main(["sweep", str(f), "--out", str(tmp_path / "s"), *extra]) == 2
        err = capsys.readouterr().err
        assert fragment in err and err.count("\n") == 1


def test_the_base_is_relative_to_the_sweep_file(tmp_path: Path) -> None:
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "rig.toml").write_text('[beam]\nG = "50 kN"\n')
    f = tmp_path / "sub" / "sweep.toml"
    f.write_text('base = "rig.toml"\n[factors]\n"cylinder.d2" = { values = ["190 mm"] }\n')
    sweep = load_sweep(f)
    assert sweep.base_path == (tmp_path / "sub" / "rig.toml").resolve()
    assert sweep.base.loaded.system.beam.G == 50e3


def test_factor_values_reach_the_system() -> None:
    sweep = sweep_from_dict(
        {
            "factors": {
                "cylinder.diameters[1]": {"values": ["190 mm"]},
                "cylinder.coulomb_friction": {"values": ["2.5 kN"]},
                "supply.p_k3": {"values": ["23 MPa"]},
            }
        }
    )
    run = make_plan(sweep)[0]
    data = apply(sweep.base, {f.target: v for f, v in zip(sweep.factors, run.values, strict=True)})
    sp = system_file_from_dict(data).system
    assert sp.cylinder.diameters[1] == 0.19
    assert sp.cylinder.coulomb_friction == (2500.0, 2500.0)
    assert sp.supply.p_k3 == 23e6 and sp.pump.rated_pressure == 23e6  # a derived default follows its source


def test_three_stage_lists_and_two_stage_keys(tmp_path: Path) -> None:
    assert main(["init", "--stages", "3", str(tmp_path / "r3.toml")]) == 0
    base = {"base": "r3.toml"}
    sweep = load_sweep(_write(tmp_path, base, {"cylinder.diameters[5]": {"values": ["110 mm"]}}))
    run = make_plan(sweep)[0]
    sp = system_file_from_dict(apply(sweep.base, {sweep.factors[0].target: run.values[0]})).system
    assert sp.cylinder.diameters[5] == 0.11 and sp.cylinder.n_stages == 3
    with pytest.raises(
        ValueError, match=r'a two-stage key, but the base cylinder has 3 stages; use "cylinder.diameters\[3\]"'
    ):
        load_sweep(_write(tmp_path, base, {"cylinder.d4": {"values": ["110 mm"]}}))


def _write(tmp_path: Path, top: dict[str, str], factors: dict[str, dict[str, list[str]]]) -> Path:
    lines = [f'{k} = "{v}"' for k, v in top.items()] + ["[factors]"]
    for k, f in factors.items():
        values = ", ".join(json.dumps(x) for x in f["values"])
        lines.append(f'"{k}" = {{ values = [{values}] }}')
    p = tmp_path / "sweep.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


def test_a_list_sweep_runs_its_rows(tmp_path: Path) -> None:
    """method = "list": run i takes value i of every factor, and its resolved file gives the same plan."""
    p = tmp_path / "s.toml"
    p.write_text('method = "list"\n[factors]\n"beam.G" = { values = ["50 kN", "60 kN", "70 kN"] }\n'
                 '"cylinder.d4" = { values = ["70 mm", "80 mm", "90 mm"] }\n')  # fmt: skip
    sweep = load_sweep(p)
    plan = make_plan(sweep)
    assert sweep.samples == 3 and [r.values for r in plan] == [(5e4, 0.07), (6e4, 0.08), (7e4, 0.09)]
    again = tmp_path / "again.toml"
    again.write_text(resolved_text(sweep))
    assert [r.run_id for r in make_plan(load_sweep(again))] == [r.run_id for r in plan]


def test_the_resolved_file_gives_the_same_plan(tmp_path: Path) -> None:
    f = tmp_path / "sweep.toml"
    f.write_text(
        'method = "lhs"\nsamples = 9\nseed = 4\n[factors]\n"beam.G" = { low = "40 kN", high = "80 kN" }\n'
        '"cylinder.coulomb_friction" = { distribution = "normal", mean = "3 kN", sd = "0.4 kN" }\n'
        '"cylinder.d4" = { series = "GB/T 2348", low = "100 mm", high = "125 mm" }\n[scenario]\nt_end = "20 s"\n'
    )
    a = load_sweep(f)
    again = tmp_path / "again.toml"
    again.write_text(resolved_text(a))
    b = load_sweep(again)
    assert a.resolved() == b.resolved()
    assert make_plan(a) == make_plan(b)
