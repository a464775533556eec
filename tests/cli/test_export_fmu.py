"""``dathc export-fmu``: the FMU builds, passes FMPy's validation and simulates as ``dathc simulate``."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from clitools import run_cli

fmpy = pytest.importorskip("fmpy")
fmpy_validation = pytest.importorskip("fmpy.validation")
pytest.importorskip("pythonfmu")

TOLERANCE = {"x1": 5e-6, "x2": 5e-6, "phi": 5e-6, "v1": 2e-3, "v2": 2e-3, "p1": 2e4, "p2": 2e4}
"""Largest difference FMU - dathc simulate on the same 10 ms samples [SI: m, rad, m/s, Pa] (docs/fmu.md)."""

PROFILE = np.array([(0.0, 1.0), (50.0, 1.0), (50.0, -0.2), (100.0, -0.2)], dtype=[("time", float), ("command", float)])
"""The paper's command (extend until 50 s, then retract at -20 %) as an FMPy input signal."""


def _fmpy(fmu: Path, tmp: Path, **kwargs: object) -> np.ndarray:
    """``fmpy.simulate_fmu(fmu, **kwargs)`` in a fresh Python process (the FMU declares
    canBeInstantiatedOnlyOncePerProcess: pythonfmu loads its slave once per process), its result back."""
    args, result = tmp / "args.npy", tmp / "result.npy"
    np.save(args, np.array([kwargs], dtype=object), allow_pickle=True)
    code = (
        "import sys, numpy as np, fmpy\n"
        f"kw = np.load({str(args)!r}, allow_pickle=True)[0]\n"
        f"r = fmpy.simulate_fmu({str(fmu)!r}, **kw)\n"
        f"np.save({str(result)!r}, r)\n"
        "sys.stdout.flush(); import os; os._exit(0)\n"  # pythonfmu's binary may crash at the interpreter's exit
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    return np.load(result)


def _case_file(tmp: Path, case: int) -> Path:
    """The resolved system file of Table 3 case ``case`` under load F1, as `dathc simulate` writes it."""
    r = run_cli("simulate", "--case", str(case), "--load", "F1", "--t-end", "0.01", "--out", tmp / f"run{case}")
    assert r.returncode == 0, r.stderr
    text = (tmp / f"run{case}" / "system.toml").read_text()
    path = tmp / f"case{case}.toml"
    path.write_text(text.replace('t_end = "0.01 s"', 't_end = "100 s"'))
    return path


@pytest.fixture(scope="module")
def fmu8(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    tmp = tmp_path_factory.mktemp("fmu8")
    system = _case_file(tmp, 8)
    out = tmp / "rig8.fmu"
    r = run_cli("export-fmu", system, "--out", out)
    assert r.returncode == 0, r.stderr
    assert f"wrote {out}" in r.stdout
    return system, out


def test_the_fmu_validates_and_declares_its_variables(fmu8: tuple[Path, Path]) -> None:
    _, out = fmu8
    assert fmpy_validation.validate_fmu(str(out)) == []
    md = fmpy.read_model_description(str(out), validate=True)
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    by = {v.name: v for v in md.modelVariables}
    assert {by[n].causality for n in ("command", "pump_speed")} == {"input"}
    outputs = {v.name for v in md.modelVariables if v.causality == "output"}
    assert {"x1", "x2", "v1", "v2", "p1", "p2", "phi", "overspeed"} <= outputs
    assert by["overspeed"].type == "Boolean"
    assert by["cylinder.d1"].causality == "parameter" and float(by["cylinder.d1"].start) == pytest.approx(0.22)
    assert "[m]" in by["cylinder.d1"].description
    assert "pump.speed" not in by  # the input, not a parameter
    assert float(md.defaultExperiment.stopTime) == 100.0 and float(md.defaultExperiment.stepSize) == 0.01


def test_fmpy_simulates_the_first_seconds_as_dathc_does(fmu8: tuple[Path, Path]) -> None:
    from dathc.io.config import load_system
    from dathc.simulation import simulate

    system, out = fmu8
    r = _fmpy(out, system.parent, stop_time=2.0, step_size=0.01, output_interval=0.01, input=PROFILE)
    frame = simulate(load_system(system)[0], t_end=2.0).to_frame()
    diff = {k: float(np.max(np.abs(r[k] - frame[k].to_numpy()))) for k in TOLERANCE}
    assert all(diff[k] <= TOLERANCE[k] for k in TOLERANCE), diff
    assert r["x2"][-1] > 0.01 and not r["overspeed"].any()


@pytest.mark.slow
def test_a_changed_parameter_and_the_pump_speed_input_act(fmu8: tuple[Path, Path]) -> None:
    system, out = fmu8
    tmp = system.parent
    base = _fmpy(out, tmp, stop_time=1.0, step_size=0.05, input=PROFILE)
    slow_inp = np.array(
        [(0.0, 1.0, 12.5), (1.0, 1.0, 12.5)], dtype=[("time", float), ("command", float), ("pump_speed", float)]
    )
    slow = _fmpy(out, tmp, stop_time=1.0, step_size=0.05, input=slow_inp)
    assert 0.3 < slow["x1"][-1] / base["x1"][-1] < 0.7  # half the pump's flow, about half the stroke
    light = _fmpy(out, tmp, stop_time=1.0, step_size=0.05, input=PROFILE, start_values={"pump.displacement": 22.5e-6})
    assert light["x1"][-1] == pytest.approx(slow["x1"][-1], rel=0.05)  # same flow, by the other route


AVERAGED = {"x1": 2e-3, "x2": 2e-3, "phi": 5e-3, "p1": 1e6, "p2": 1e6}
"""Largest difference of the 1 s moving averages [SI] over 100 s with the raising's limit cycle, whose
phase drifts with the communication steps (measured: 1.5 mm, 0.16 deg, 0.63 MPa on 3/F1 and 8/F1)."""


def _mean_1s(a: np.ndarray) -> np.ndarray:
    return np.convolve(np.asarray(a, dtype=float), np.ones(100) / 100, mode="valid")


@pytest.mark.slow
@pytest.mark.parametrize("case", [3, 8])
def test_fmpy_runs_the_papers_case_as_dathc_simulate(tmp_path: Path, case: int) -> None:
    from dathc.io.config import load_system
    from dathc.simulation import simulate

    system = _case_file(tmp_path, case)
    out = tmp_path / f"rig{case}.fmu"
    assert run_cli("export-fmu", system, "--out", out).returncode == 0
    r = _fmpy(out, tmp_path, stop_time=100.0, step_size=0.01, output_interval=0.01, input=PROFILE)
    res = simulate(load_system(system)[0])
    frame = res.to_frame()
    assert r.size == len(frame)
    # the raising holds a limit cycle (the valve as built): compared averaged over 1 s (test_stepper.py)
    diff = {k: float(np.max(np.abs(_mean_1s(r[k]) - _mean_1s(frame[k].to_numpy())))) for k in AVERAGED}
    assert all(diff[k] <= AVERAGED[k] for k in AVERAGED), diff
    assert bool(r["overspeed"][-1]) == res.summary.overspeed_descent
    if res.summary.onset_time is not None:
        assert r["overspeed_onset"][-1] == pytest.approx(res.summary.onset_time, abs=0.011)
    follow = _fmpy(
        out, tmp_path, stop_time=100.0, step_size=0.01, output_interval=0.01, start_values={"follow_profile": True}
    )
    assert float(np.max(np.abs(_mean_1s(follow["x2"]) - _mean_1s(r["x2"])))) <= AVERAGED["x2"]


def test_bad_input_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text('[cylinder]\nd1 = "21 MPa"\n')
    r = run_cli("export-fmu", bad, "--out", tmp_path / "a.fmu")
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "cylinder.d1" in r.stderr
    assert not (tmp_path / "a.fmu").exists()
    r = run_cli("export-fmu", tmp_path / "missing.toml", "--out", tmp_path / "a.fmu")
    assert r.returncode == 2 and r.stderr.startswith("dathc: error:")
    r = run_cli("export-fmu", bad, "--out", tmp_path / "a.zip")
    assert r.returncode == 2 and ".fmu" in r.stderr


def test_a_file_dathc_did_not_write_is_never_replaced(tmp_path: Path) -> None:
    mine = tmp_path / "mine.fmu"
    mine.write_text("the user's")
    run_cli("init", tmp_path / "rig.toml")
    r = run_cli("export-fmu", tmp_path / "rig.toml", "--out", mine, "--force")
    assert r.returncode == 2 and "never replaces it" in r.stderr
    assert mine.read_text() == "the user's"
    before = (tmp_path / "rig.toml").read_text()
    r = run_cli("export-fmu", tmp_path / "rig.toml", "--out", tmp_path / "rig.toml", "--force")
    assert r.returncode == 2 and (tmp_path / "rig.toml").read_text() == before


def test_dathc_and_its_help_load_neither_pythonfmu_nor_numpy() -> None:
    code = (
        "import sys, contextlib, io; import dathc; from dathc.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    for argv in (['--help'], ['export-fmu', '--help']):\n"
        "        try:\n            main(argv)\n        except SystemExit:\n            pass\n"
        "print(sorted(m for m in ('pythonfmu', 'numpy', 'fmpy') if m in sys.modules))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip().splitlines()[-1] == "[]"


def test_the_slave_refuses_a_bad_parameter_and_a_bad_input_in_one_line(fmu8: tuple[Path, Path], tmp_path: Path) -> None:
    """The slave class itself, as pythonfmu's binary drives it (no FMPy: it loads once per process)."""
    from dathc.errors import ConfigError
    from dathc.fmu.slave import ErectingSystemSlave

    system, _ = fmu8
    (tmp_path / "system.toml").write_text(system.read_text())
    slave = ErectingSystemSlave(instance_name="a", resources=str(tmp_path))
    ref = {v.name: v.value_reference for v in slave.vars.values()}
    slave.set_real([ref["cylinder.d1"]], [-1.0])
    with pytest.raises(ConfigError, match=r"cylinder.d1: -1000 mm must lie in"):
        slave.exit_initialization_mode()
    assert "cylinder.d1" in slave.log_queue[-1].msg
    slave = ErectingSystemSlave(instance_name="b", resources=str(tmp_path))
    slave.set_real([ref["command"]], [3.0])
    slave.exit_initialization_mode()
    with pytest.raises(ValueError, match=r"command = 3 must lie in \[-1, 1\]"):
        slave.do_step(0.0, 0.01)
    slave.set_real([ref["command"]], [1.0])
    assert slave.do_step(0.0, 0.01) is True  # the refused step left the state as it was
    assert slave.get_real([ref["x_spool"]])[0] > 0.0
    assert slave.do_step(0.5, 0.01) is False  # only forward from the time reached
    slave.terminate()


def test_a_three_stage_rig_has_its_stages_and_list_parameters(tmp_path: Path) -> None:
    from dathc.fmu.slave import ErectingSystemSlave

    assert run_cli("init", "--stages", "3", tmp_path / "system.toml").returncode == 0
    slave = ErectingSystemSlave(instance_name="c", resources=str(tmp_path))
    ref = {v.name: v.value_reference for v in slave.vars.values()}
    assert {"x3", "v3", "cylinder.diameters[5]", "cylinder.masses[2]"} <= set(ref)
    assert "cylinder.d1" not in ref  # a two-stage key
    slave.set_real([ref["cylinder.masses[2]"]], [90.0])
    slave.exit_initialization_mode()
    assert slave._stepper.sp.cylinder.masses[2] == 90.0
    assert slave.do_step(0.0, 0.5) and slave.get_real([ref["x3"]])[0] > 0.001
    slave.terminate()
