"""One exit-status convention for every command (issue 21 item 6; dathc.cli.exitcodes): 0 done and safe,
1 done with a finding, 2 bad input, 3 the computation failed. Every command is run in process, and its
help and ``dathc --help`` state the convention."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import pytest

from clitools import run_cli
from dathc.cli import exitcodes
from dathc.cli.main import build_parser


def _commands() -> list[str]:
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return sorted(sub.choices)


def _init(tmp_path: Path) -> Path:
    assert run_cli("init", "rig.toml", cwd=tmp_path).returncode == 0
    return tmp_path / "rig.toml"


def _simulate_run(tmp_path: Path) -> Path:
    r = run_cli("simulate", _init(tmp_path), "--out", tmp_path / "run", "--t-end", "20")
    assert r.returncode == exitcodes.OK, r.stderr  # cut short before the retract command: no finding
    return tmp_path / "run"


# command -> (arguments, expected status); each command at least once, each status of the convention once
CASES: dict[str, list[tuple[Callable[[Path], list[str]], int]]] = {
    "check": [
        (lambda p: ["220", "200", "140", "80"], exitcodes.OK),
        (lambda p: ["220", "180", "140", "125"], exitcodes.FINDING),
        (lambda p: ["220", "180"], exitcodes.BAD_INPUT),
    ],
    "simulate": [
        (lambda p: ["--case", "3", "--load", "F1"], exitcodes.FINDING),  # OVERSPEED DESCENT (item 6)
        (lambda p: ["--case", "3", "--load", "F2"], exitcodes.FINDING),  # stalled at the relief setting
        (lambda p: ["--case", "8", "--load", "F1", "--t-end", "5"], exitcodes.OK),  # cut short: not up yet
        (lambda p: ["--case", "8", "--load", "F1", "--max-time", "0.001"], exitcodes.FAILED),
        (lambda p: ["--case", "8", "--load", "F9"], exitcodes.BAD_INPUT),
    ],
    "assess": [
        (lambda p: ["--case", "5", "--load", "F1", "--samples", "0"], exitcodes.FINDING),
        (lambda p: ["--case", "8", "--load", "F1", "--samples", "0"], exitcodes.OK),
        (lambda p: ["--case", "8", "--load", "F1", "--threshold", "0"], exitcodes.BAD_INPUT),
    ],
    "explain": [(lambda p: [str(_simulate_run(p))], exitcodes.OK), (lambda p: [str(p / "none")], exitcodes.BAD_INPUT)],
    "plot": [(lambda p: [str(p / "none")], exitcodes.BAD_INPUT)],
    "init": [(lambda p: [str(p / "r.toml")], exitcodes.OK), (lambda p: [str(_init(p))], exitcodes.BAD_INPUT)],
    "design": [(lambda p: [str(p / "missing.toml")], exitcodes.BAD_INPUT)],
    "reproduce": [(lambda p: ["--out", str(p / "s"), "--cases", "13"], exitcodes.BAD_INPUT)],
    "sweep": [(lambda p: [str(p / "missing.toml"), "--out", str(p / "store")], exitcodes.BAD_INPUT)],
    "serve": [(lambda p: ["--port", "-1"], exitcodes.BAD_INPUT)],
    "fit": [
        (lambda p: [str(_init(p)), str(p / "none.csv"), "--fit", "beam.G", "--out", str(p / "f")], exitcodes.BAD_INPUT)
    ],
    "export-fmu": [(lambda p: [str(p / "missing.toml"), "--out", str(p / "r.fmu")], exitcodes.BAD_INPUT)],
}


def test_every_command_has_cases() -> None:
    assert sorted(CASES) == _commands()
    seen = {status for cases in CASES.values() for _, status in cases}
    assert {exitcodes.OK, exitcodes.FINDING, exitcodes.BAD_INPUT, exitcodes.FAILED} <= seen


@pytest.mark.parametrize(
    "command, index", [(c, i) for c, cases in sorted(CASES.items()) for i in range(len(cases))], ids=str
)
def test_command_exit_status(command: str, index: int, tmp_path: Path) -> None:
    build, want = CASES[command][index]
    args = build(tmp_path)
    r = run_cli(command, *args, cwd=tmp_path)
    assert r.returncode == want, (command, args, r.stdout[-600:], r.stderr[-600:])
    if want in (exitcodes.BAD_INPUT, exitcodes.FAILED):
        assert r.stderr.startswith("dathc: error:") and "Traceback" not in r.stderr, r.stderr


def test_top_level_help_lists_every_status() -> None:
    r = run_cli("--help")
    assert r.returncode == 0
    for code, _ in exitcodes.STATUSES:
        assert f"  {code:>3}  " in r.stdout, code


@pytest.mark.parametrize("command", _commands())
def test_each_command_help_states_the_convention(command: str) -> None:
    r = run_cli(command, "--help")
    text = " ".join(r.stdout.split())
    assert r.returncode == 0 and "exit status: 0 " in text, text[-400:]
    assert "2 bad input; 3 the computation failed" in text and "; 130 interrupted; 143 terminated" in text


def test_a_fault_of_dathc_itself_is_status_3(monkeypatch: pytest.MonkeyPatch) -> None:
    """An unexpected exception is a failed computation, never 1 (a finding) as Python's default would say."""
    import dathc.cli.check as check

    def broken(args: argparse.Namespace) -> int:
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(check, "run", broken)
    r = run_cli("check", "220", "200", "140", "80")
    assert r.returncode == exitcodes.FAILED and "ZeroDivisionError: a bug" in r.stderr
