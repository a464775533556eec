"""A user's files are sacred: where dathc may write, what it refuses, and what survives a failed,
interrupted or concurrent run (issue 8, the blocker)."""

from __future__ import annotations

import fcntl
import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import pytest

import dathc.paper
import dathc.simulation
from dathc.cli.main import main
from dathc.errors import SimulationError
from dathc.io.outputs import MARKER

SHORT = ["--case", "8", "--load", "F1", "--t-end", "5"]


def _tree(d: Path) -> dict[str, bytes]:
    """Every file below ``d`` (names relative to it) with its content."""
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def _no_debris(parent: Path) -> None:
    left = [p.name for p in parent.iterdir() if ".partial-" in p.name or ".old-" in p.name or ".tmp-" in p.name]
    assert left == []


@pytest.fixture()
def no_simulation(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Fails the test if a simulation starts: refusals must come before any work."""
    calls: list[int] = []

    def forbidden(*a: object, **k: object) -> None:
        calls.append(1)
        raise AssertionError("simulated although the output was refused")

    import dathc.design.verify
    import dathc.report.three_stage

    # every module that holds its own reference to simulate, imported first so that none keeps the
    # stand-in after the test (the order of tests must not matter)
    for module in (dathc.simulation, dathc.report.three_stage, dathc.design.verify):
        monkeypatch.setattr(module, "simulate", forbidden)
    monkeypatch.setattr(dathc.paper, "run", forbidden)
    return calls


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.startswith("dathc: error: ") and err.count("\n") == 1, err
    return err


def test_a_directory_with_the_users_files_is_refused_before_simulating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_simulation: list[int]
) -> None:
    proj = tmp_path / "proj"
    proj.mkdir()
    (proj / "notes.txt").write_text("mine")
    (proj / "rig.toml").write_text("# my rig: every value the paper's\n")
    before = _tree(proj)
    for argv in (["simulate", str(proj / "rig.toml"), "--out", str(proj)], ["reproduce", "--out", str(proj)]):
        for extra in ([], ["--force"]):
            assert main([*argv, *extra]) == 2
            err = _error(capsys)
            assert str(proj) in err and ("not a dathc" in err or "holds the input file" in err)
    assert _tree(proj) == before and not no_simulation
    _no_debris(tmp_path)


def test_input_file_inside_a_previous_run_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = tmp_path / "run"
    assert main(["simulate", *SHORT, "--out", str(run)]) == 0
    before = _tree(run)
    assert main(["simulate", str(run / "system.toml"), "--out", str(run), "--force"]) == 2
    assert "holds the input file" in _error(capsys)
    assert _tree(run) == before


@pytest.mark.parametrize("command", ["simulate", "reproduce"])
def test_an_existing_file_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_simulation: list[int], command: str
) -> None:
    f = tmp_path / "afile"
    f.write_text("precious")
    argv = ["simulate", *SHORT] if command == "simulate" else ["reproduce"]
    assert main([*argv, "--out", str(f), "--force"]) == 2
    assert "is an existing file" in _error(capsys)
    assert f.read_text() == "precious" and sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


@pytest.mark.parametrize(
    ("out", "fragment"),
    [(".", "not a dathc run directory"), ("..", "not a dathc run directory"), ("", "the path is empty")],
)
def test_special_paths_get_one_plain_line(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    no_simulation: list[int],
    out: str,
    fragment: str,
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    (work / "thesis.tex").write_text("x")
    monkeypatch.chdir(work)
    assert main(["simulate", *SHORT, "--out", out]) == 2
    err = _error(capsys)
    assert fragment in err and "PosixPath" not in err and "Errno" not in err
    assert sorted(p.name for p in work.iterdir()) == ["thesis.tex"]


def test_the_current_directory_is_never_replaced(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    run = tmp_path / "run"
    assert main(["simulate", *SHORT, "--out", str(run)]) == 0
    monkeypatch.chdir(run)
    assert main(["simulate", *SHORT, "--out", ".", "--force"]) == 2
    assert "current directory" in _error(capsys)
    assert (run / "summary.json").is_file()


def test_dangling_link_is_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str], no_simulation: list[int]) -> None:
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "nowhere")
    assert main(["simulate", *SHORT, "--out", str(link)]) == 2
    assert "dangling symbolic link" in _error(capsys)
    assert link.is_symlink() and not (tmp_path / "nowhere").exists()


def test_a_link_to_a_run_directory_stays_a_link(tmp_path: Path) -> None:
    real = tmp_path / "real"
    assert main(["simulate", *SHORT, "--out", str(real)]) == 0
    first = json.loads((real / MARKER).read_text())["id"]
    link = tmp_path / "link"
    link.symlink_to(real)
    assert main(["simulate", *SHORT, "--out", str(link), "--force"]) == 0
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert json.loads((real / MARKER).read_text())["id"] != first  # the target was replaced
    _no_debris(tmp_path)


def _immutable(d: Path) -> bool:
    if os.geteuid() != 0:
        d.chmod(0o555)
        return True
    r = subprocess.run(["chattr", "+i", str(d)], capture_output=True)
    return r.returncode == 0


def test_read_only_place_is_refused_before_simulating(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], no_simulation: list[int]
) -> None:
    ro = tmp_path / "ro"
    ro.mkdir()
    if not _immutable(ro):
        pytest.skip("cannot make a directory read-only here (chattr needs root on ext2/3/4, xfs, btrfs)")
    try:
        assert main(["simulate", *SHORT, "--out", str(ro / "run")]) == 2
        err = _error(capsys)
        assert "cannot write" in err and "Errno" not in err
        assert main(["reproduce", "--out", str(ro / "study")]) == 2
        assert "cannot write" in _error(capsys)
        assert list(ro.iterdir()) == []
    finally:
        subprocess.run(["chattr", "-i", str(ro)], capture_output=True)
        ro.chmod(0o755)


def test_missing_parents_are_created_and_removed_again_on_failure(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    assert main(["simulate", *SHORT, "--out", str(tmp_path / "a" / "b" / "run")]) == 0
    assert (tmp_path / "a" / "b" / "run" / "timeseries.csv").is_file()

    def fail(*a: object, **k: object) -> None:
        raise SimulationError("integrator failed at t = 1 s")

    monkeypatch.setattr(dathc.simulation, "simulate", fail)
    assert main(["simulate", *SHORT, "--out", str(tmp_path / "x" / "y" / "run")]) == 3  # the computation failed
    assert not (tmp_path / "x").exists()


def test_a_previous_run_is_replaced_only_with_force_and_only_by_a_complete_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    run = tmp_path / "run"
    assert main(["simulate", *SHORT, "--out", str(run)]) == 0
    before = _tree(run)
    assert main(["simulate", *SHORT, "--out", str(run)]) == 2
    assert "add --force" in _error(capsys)
    real = dathc.simulation.simulate

    def fail(*a: object, **k: object) -> None:
        raise SimulationError("integrator failed at t = 1 s")

    def interrupt(*a: object, **k: object) -> None:
        raise KeyboardInterrupt

    for bad, status in ((fail, 3), (interrupt, 130)):
        monkeypatch.setattr(dathc.simulation, "simulate", bad)
        assert main(["simulate", *SHORT, "--out", str(run), "--force"]) == status
        assert _tree(run) == before
        _no_debris(tmp_path)
    monkeypatch.setattr(dathc.simulation, "simulate", real)
    assert main(["simulate", "--case", "8", "--load", "F1", "--t-end", "6", "--out", str(run), "--force"]) == 0
    assert _tree(run) != before and (run / "timeseries.csv").is_file()
    _no_debris(tmp_path)


def test_stale_staging_of_a_dead_process_is_cleaned_a_live_ones_is_kept(tmp_path: Path) -> None:
    dead = tmp_path / ".run.partial-0badcafe"
    dead.mkdir()
    (dead / ".dathc-staging").write_text('{"kind": "run"}')
    (dead / "timeseries.csv").write_text("t\n")
    live = tmp_path / ".run.partial-0000beef"
    live.mkdir()
    (live / ".dathc-staging").write_text('{"kind": "run"}')
    fd = os.open(live / ".dathc-staging", os.O_RDONLY)
    fcntl.flock(fd, fcntl.LOCK_EX)  # as the writing process holds it
    try:
        assert main(["simulate", *SHORT, "--out", str(tmp_path / "run")]) == 0
    finally:
        os.close(fd)
    assert not dead.exists() and live.exists()


def test_outputs_respect_the_umask(tmp_path: Path) -> None:
    old = os.umask(0o027)
    try:
        assert main(["simulate", *SHORT, "--out", str(tmp_path / "run")]) == 0
        assert (
            main(
                [
                    "reproduce",
                    "--out",
                    str(tmp_path / "st"),
                    "--cases",
                    "8",
                    "--loads",
                    "F1",
                    "--t-end",
                    "5",
                    "--quiet",
                    "--no-report",
                    "--jobs",
                    "1",
                ]
            )
            == 0
        )
    finally:
        os.umask(old)
    for d in (tmp_path / "run", tmp_path / "st"):
        assert stat.S_IMODE(d.stat().st_mode) == 0o750
        for f in d.iterdir():
            assert stat.S_IMODE(f.stat().st_mode) == 0o640, f


def _dathc(*args: str, cwd: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "dathc", *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


@pytest.mark.parametrize("force", [False, True])
def test_concurrent_writers_never_fail_obscurely_nor_leave_debris(tmp_path: Path, force: bool) -> None:
    """Two processes at once: without --force exactly one writes; with --force both may, one after the
    other, or the second is told. Never 'Directory not empty', never debris."""
    if force:
        assert main(["simulate", *SHORT, "--out", str(tmp_path / "run")]) == 0
    extra = ["--force"] if force else []
    procs = [_dathc("simulate", *SHORT, "--out", "run", *extra, cwd=tmp_path) for _ in range(2)]
    outs = [p.communicate(timeout=120) for p in procs]
    codes = sorted(p.returncode for p in procs)
    assert codes in ([0, 0], [0, 2]) if force else codes == [0, 2], outs
    for p, (_, err) in zip(procs, outs, strict=True):
        if p.returncode:  # on a busy machine the progress bar may come first: the error is the last line
            last = err.strip().splitlines()[-1]
            assert last.startswith("dathc: error: --out run: ") and err.count("dathc: error") == 1, err
            assert "Traceback" not in err
            assert "changed while this command ran" in last or "previous dathc run" in last
    assert (tmp_path / "run" / "timeseries.csv").is_file()
    _no_debris(tmp_path)


def test_the_second_of_two_overlapping_writers_is_told_and_discarded(tmp_path: Path) -> None:
    from dathc.errors import OutputError
    from dathc.io.outputs import prepare_dir

    target = tmp_path / "run"
    assert main(["simulate", *SHORT, "--out", str(target)]) == 0
    a = prepare_dir(target, kind="run", force=True)
    b = prepare_dir(target, kind="run", force=True)  # both saw the same previous run
    (a.path / "summary.json").write_text("{}")
    (b.path / "summary.json").write_text("{}")
    a.commit()
    a_id = json.loads((target / MARKER).read_text())["id"]
    with pytest.raises(OutputError, match="changed while this command ran"):
        b.commit()
    assert json.loads((target / MARKER).read_text())["id"] == a_id
    _no_debris(tmp_path)


def test_figures_that_are_the_users_or_a_link_make_a_study_foreign(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    st = tmp_path / "st"
    argv = ["reproduce", "--out", str(st), "--cases", "8", "--loads", "F1", "--t-end", "3", "--quiet", "--jobs", "1"]
    assert main(argv) == 0
    (st / "figures" / "annotated_for_thesis.png").write_bytes(b"mine")
    pics = tmp_path / "pics"
    pics.mkdir()
    (pics / "holiday.png").write_bytes(b"mine too")
    for attempt in ("user file", "link"):
        if attempt == "link":
            (st / "figures" / "annotated_for_thesis.png").unlink()
            for p in (st / "figures").iterdir():
                p.unlink()
            (st / "figures").rmdir()
            (st / "figures").symlink_to(pics)
        assert main([*argv[:-2], "--t-end", "4", "--force"]) == 2
        assert "a dathc study that also holds files dathc did not write" in _error(capsys)
    assert (pics / "holiday.png").read_bytes() == b"mine too"


def test_an_empty_directory_stays_the_users_directory(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    e = tmp_path / "e"
    e.mkdir()
    e.chmod(0o2770)
    ino = e.stat().st_ino
    monkeypatch.chdir(e)
    assert main(["simulate", *SHORT, "--out", "."]) == 0
    assert e.stat().st_ino == ino and stat.S_IMODE(e.stat().st_mode) == 0o2770
    assert (e / "timeseries.csv").is_file() and not (e / ".dathc-staging").exists()
    _no_debris(tmp_path)


def test_a_study_of_unknown_settings_is_not_resumed_without_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from dathc.io.outputs import JOURNAL

    st = tmp_path / "st"
    argv = ["reproduce", "--out", str(st), "--cases", "8", "--loads", "F1", "--t-end", "3", "--quiet", "--no-report"]
    assert main(argv) == 0
    (st / MARKER).unlink()  # as a study of dathc 0.1 looks
    (st / JOURNAL).unlink()
    before = _tree(st)
    assert main(argv) == 2
    assert "unknown settings; add --force" in _error(capsys)
    assert _tree(st) == before
    assert main([*argv, "--force"]) == 0


def test_force_never_swaps_out_a_study_being_resumed(tmp_path: Path) -> None:
    from dathc.errors import OutputError
    from dathc.io.outputs import prepare_dir

    st = tmp_path / "st"
    argv = ["reproduce", "--out", str(st), "--cases", "8", "--loads", "F1", "--t-end", "3", "--quiet", "--no-report"]
    assert main(argv) == 0
    settings = json.loads((st / MARKER).read_text())["settings"]
    resumer = prepare_dir(st, kind="study", settings=settings, in_place=True)  # holds the study's lock
    other = prepare_dir(st, kind="study", settings={**settings, "t_end": 60.0}, force=True, in_place=True)
    with pytest.raises(OutputError, match="changed while this command ran"):
        other.commit()
    resumer.commit()
    assert json.loads((st / MARKER).read_text())["settings"] == settings
    _no_debris(tmp_path)


def test_replacement_without_an_atomic_exchange_and_a_crash_between_its_renames(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import dathc.io.outputs

    run = tmp_path / "run"
    assert main(["simulate", *SHORT, "--out", str(run)]) == 0
    monkeypatch.setattr(dathc.io.outputs, "_exchange", lambda a, b: False)
    assert main(["simulate", "--case", "8", "--load", "F1", "--t-end", "4", "--out", str(run), "--force"]) == 0
    before = _tree(run)
    _no_debris(tmp_path)
    run.rename(tmp_path / ".run.old-0badf00d")  # the first rename of a replacement, then a crash
    assert main(["simulate", *SHORT, "--out", str(run)]) == 2
    assert "holds a previous dathc run" in _error(capsys)  # put back, and protected as before
    assert _tree(run) == before
    _no_debris(tmp_path)


def test_plot_writes_its_default_file_only_into_dathcs_own_directory(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run = tmp_path / "run"
    assert main(["simulate", *SHORT, "--out", str(run)]) == 0
    assert main(["plot", str(run)]) == 0 and (run / "plot.png").is_file()
    (run / "notes.txt").write_text("mine")
    (run / "plot.png").write_bytes(b"my own figure")
    assert main(["plot", str(run)]) == 2
    assert "give --out FILE" in _error(capsys)
    assert (run / "plot.png").read_bytes() == b"my own figure"
