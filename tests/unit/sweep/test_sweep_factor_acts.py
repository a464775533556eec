"""A factor that cannot change a run (a key of a component the rig does not use) is said, not swept in silence.

``pilot_check.pilot_ratio`` on a counterbalance rig (or ``counterbalance.kappa`` on a pilot-check rig)
gives the same run at every value; ``dathc sweep`` prints a warning line when the plan is made and
``dathc assess`` says it in its Monte Carlo line, instead of a count "over" a factor that did nothing.
"""

from __future__ import annotations

import contextlib
import io
from pathlib import Path
from types import SimpleNamespace

import pytest

from dathc.assess.uncertainty import case_system, monte_carlo
from dathc.assess.words import monte_carlo_line
from dathc.cli.main import main
from dathc.io.config import system_file_from_dict
from dathc.sweep.factors import not_acting, read_factor
from dathc.sweep.keys import Base, parse_key

COUNTERBALANCE = "pilot_check.pilot_ratio does not act on this rig: its load-holding valve is a counterbalance valve"


def _base(raw: dict[str, object]) -> Base:
    return Base(raw, system_file_from_dict(raw))


def _factors(*keys: str) -> list[object]:
    specs = {
        "pilot_check.pilot_ratio": {"low": "3", "high": "5"},
        "counterbalance.kappa": {"low": "3", "high": "4"},
        "beam.G": {"low": "40 kN", "high": "80 kN"},
    }
    return [read_factor(parse_key(k), specs[k]) for k in keys]


def test_a_key_of_the_valve_not_chosen_is_named() -> None:
    counterbalance = _base({})
    pilot = _base({"load_holding": {"valve": "pilot_check"}})
    both = _factors("pilot_check.pilot_ratio", "counterbalance.kappa", "beam.G")
    said = not_acting(both, counterbalance)  # type: ignore[arg-type]
    assert len(said) == 1 and said[0].startswith(COUNTERBALANCE) and 'load_holding.valve = "counterbalance"' in said[0]
    said = not_acting(both, pilot)  # type: ignore[arg-type]
    assert len(said) == 1 and said[0].startswith(
        "counterbalance.kappa does not act on this rig: its load-holding valve is a pilot-operated check valve"
    )
    assert not_acting(_factors("beam.G"), counterbalance) == []  # type: ignore[arg-type]


def test_sweep_warns_when_the_plan_is_made(tmp_path: Path) -> None:
    f = tmp_path / "s.toml"
    f.write_text(
        'method = "lhs"\nsamples = 2\n[factors]\n"pilot_check.pilot_ratio" = { low = "3", high = "5" }\n'
        '"beam.G" = { low = "40 kN", high = "80 kN" }\n[scenario]\nt_end = "2 s"\n'
    )
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["sweep", str(f), "--out", str(tmp_path / "st"), "--jobs", "1", "--quiet"]) == 0
    lines = out.getvalue().splitlines()
    assert [ln for ln in lines if ln.startswith("warning:")] == [ln for ln in lines if COUNTERBALANCE in ln]
    assert len([ln for ln in lines if COUNTERBALANCE in ln]) == 1 and lines[0].startswith(f"warning: {COUNTERBALANCE}")
    out = io.StringIO()
    f.write_text(f.read_text().replace('"pilot_check.pilot_ratio" = { low = "3", high = "5" }\n', ""))
    with contextlib.redirect_stdout(out):
        assert main(["sweep", str(f), "--out", str(tmp_path / "st2"), "--jobs", "1", "--quiet"]) == 0
    assert "warning:" not in out.getvalue()  # a factor that acts: nothing said


def test_the_monte_carlo_says_which_factor_did_nothing(tmp_path: Path) -> None:
    system = case_system(8, "F1")
    system["solver"] = {"t_end": "2 s"}
    table = {
        "method": "lhs",
        "samples": 2,
        "seed": 0,
        "factors": {"pilot_check.pilot_ratio": {"low": "3", "high": "5"}, "beam.G": {"low": "50 kN", "high": "60 kN"}},
    }
    mc = monte_carlo(system, table, jobs=1)
    assert len(mc.warnings) == 1 and mc.warnings[0].startswith(COUNTERBALANCE)
    line = monte_carlo_line(SimpleNamespace(monte_carlo=mc))  # type: ignore[arg-type]
    assert line is not None and f"warning: {COUNTERBALANCE}" in line
    table["factors"] = {"beam.G": {"low": "50 kN", "high": "60 kN"}}
    mc = monte_carlo(system, table, jobs=1)
    assert mc.warnings == () and "warning" not in (monte_carlo_line(SimpleNamespace(monte_carlo=mc)) or "")  # type: ignore[arg-type]


@pytest.mark.parametrize("json_out", [False, True])
def test_assess_prints_it(tmp_path: Path, json_out: bool) -> None:
    u = tmp_path / "u.toml"
    u.write_text('samples = 2\n[factors]\n"pilot_check.pilot_ratio" = { low = "3", high = "5" }\n')
    out = io.StringIO()
    argv = ["assess", "--case", "8", "--load", "F1", "--uncertainty", str(u), "--jobs", "1"]
    with contextlib.redirect_stdout(out):
        main(argv + (["--json"] if json_out else []))
    text = out.getvalue()
    if json_out:
        import json

        mc = json.loads(text)["monte_carlo"]
        assert len(mc["warnings"]) == 1 and mc["warnings"][0].startswith(COUNTERBALANCE)
    else:
        mc_line = next(ln for ln in text.splitlines() if ln.lstrip().startswith("monte carlo"))
        assert f"warning: {COUNTERBALANCE}" in mc_line
