"""Input files are read only when they are regular files of sane size, and a sweep's plan only when it
is of sane size: each refused at once with one line (issue 18).

Every command's input file (``simulate``, ``check --rig``, ``design``, ``assess`` and its
``--uncertainty``, ``init --rig``, ``sweep`` and a sweep's ``base``) is refused, exit 2 and one line
naming the file and the rule, when it is ``/dev/zero``, a named pipe, a regular file past the 1 MiB
limit or a directory; a sweep past the run or store budget is refused with its estimate unless
``--allow-large``.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import pytest

from dathc.cli.main import main
from dathc.errors import ConfigError
from dathc.io.tomlfile import MAX_INPUT_BYTES, read_input, read_toml
from dathc.sweep.sampling import RUN_BUDGET
from dathc.sweep.spec import MAX_SWEEP_BYTES, STORE_BUDGET, check_size, estimate, load_sweep

HANG = 20.0
"""Seconds after which a reader blocked on a named pipe is released (the test then fails, not hangs)."""


def _sweep_text(base: str | None = None, samples: int = 4, keep: str = "none") -> str:
    head = f'base = "{base}"\n' if base is not None else ""
    return (
        f'{head}method = "lhs"\nsamples = {samples}\nseed = 1\nkeep = "{keep}"\n'
        '[factors]\n"beam.G" = { low = "40 kN", high = "80 kN" }\n'
    )


@pytest.fixture
def fifo(tmp_path: Path) -> Iterator[Path]:
    """A named pipe nobody writes; a watchdog opens it for writing after :data:`HANG` s, so that a reader
    that blocked on it is released (and the test fails on its assertions instead of hanging)."""
    path = tmp_path / "pipe.toml"
    os.mkfifo(path)
    done = threading.Event()

    def release() -> None:
        if done.wait(HANG):
            return
        try:
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)
        except OSError:
            return
        os.close(fd)

    t = threading.Thread(target=release, daemon=True)
    t.start()
    yield path
    done.set()
    t.join(5)


def _too_large(tmp_path: Path, limit: int) -> Path:
    """A file one byte past ``limit``: a valid TOML text (a comment), then zeros (sparse: no disk used)."""
    path = tmp_path / "large.toml"
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("# a comment line\n")
    os.truncate(path, limit + 1)
    return path


def _directory(tmp_path: Path) -> Path:
    path = tmp_path / "folder.toml"
    path.mkdir()
    return path


KINDS: dict[str, tuple[Callable[[Path, Path, int], Path], str]] = {
    "dev-zero": (lambda tmp, pipe, limit: Path("/dev/zero"), "is a character device, not a regular file"),
    "fifo": (lambda tmp, pipe, limit: pipe, "is a named pipe (FIFO), not a regular file"),
    "too-large": (lambda tmp, pipe, limit: _too_large(tmp, limit), "bytes, larger than the {limit:,} bytes"),
    "directory": (lambda tmp, pipe, limit: _directory(tmp), "is a directory, expected a"),
}


def _argv(command: str, bad: Path, tmp: Path) -> list[str]:
    """The command line that gives ``bad`` as the command's input file."""
    if command == "sweep base":
        sweep = tmp / "sweep.toml"
        sweep.write_text(_sweep_text(base=str(bad)), encoding="utf-8")
        return ["sweep", str(sweep), "--out", str(tmp / "store"), "--quiet"]
    return {
        "simulate": ["simulate", str(bad), "--out", str(tmp / "run")],
        "check --rig": ["check", "--rig", str(bad)],
        "design": ["design", str(bad)],
        "assess": ["assess", str(bad)],
        "assess --uncertainty": ["assess", "--case", "8", "--load", "F1", "--uncertainty", str(bad)],
        "init --rig": ["init", "--uncertainty", str(tmp / "u.toml"), "--rig", str(bad)],
        "sweep": ["sweep", str(bad), "--out", str(tmp / "store"), "--quiet"],
    }[command]


COMMANDS = (
    "simulate",
    "check --rig",
    "design",
    "assess",
    "assess --uncertainty",
    "init --rig",
    "sweep",
    "sweep base",
)


@pytest.mark.parametrize("kind", list(KINDS))
@pytest.mark.parametrize("command", COMMANDS)
def test_every_input_file_is_a_regular_file_of_sane_size(
    command: str, kind: str, tmp_path: Path, fifo: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    make, rule = KINDS[kind]
    limit = MAX_SWEEP_BYTES if command == "sweep" else MAX_INPUT_BYTES  # a sweep file lists runs: 256 MiB
    bad = make(tmp_path, fifo, limit)
    rule = rule.format(limit=limit)
    before = sorted(p.name for p in tmp_path.iterdir())
    argv = _argv(command, bad, tmp_path)
    t0 = time.monotonic()
    rc = main(argv)
    elapsed = time.monotonic() - t0
    out, err = capsys.readouterr()
    assert elapsed < HANG, f"{command} on {kind} blocked"
    assert rc == 2, (rc, out, err)
    assert err.startswith("dathc: error: ") and err.count("\n") == 1, err
    assert str(bad) in err and rule in err, err
    assert "Traceback" not in err and out == ""
    made = sorted(p.name for p in tmp_path.iterdir())
    assert made == sorted([*before, *(["sweep.toml"] if command == "sweep base" else [])])  # nothing written


def test_the_limit_is_the_size_not_the_name(tmp_path: Path) -> None:
    """A file of exactly the limit is read; one byte more is refused naming its size; missing is as before."""
    ok = tmp_path / "ok.toml"
    ok.write_bytes(b"#" * (MAX_INPUT_BYTES - 1) + b"\n")
    assert read_toml(ok, "system file", "dathc init ok.toml") == {}
    big = tmp_path / "big.toml"
    big.write_bytes(b"#" * MAX_INPUT_BYTES + b"\n")
    with pytest.raises(ConfigError, match=rf"big\.toml: {MAX_INPUT_BYTES + 1:,} bytes, larger than"):
        read_input(big, "system file", "dathc init big.toml")
    with pytest.raises(ConfigError, match=r"no such uncertainty file \(write an example with `dathc init"):
        read_input(tmp_path / "none.toml", "uncertainty file", "dathc init --uncertainty none.toml")
    with pytest.raises(ConfigError, match=r"no such system file"):
        read_input(ok / "below-a-file.toml", "system file", "dathc init x.toml")


def test_a_list_sweep_past_a_system_files_limit_is_read(tmp_path: Path) -> None:
    """A sweep file lists every run of a ``list`` sweep (the proof's samples: 15 MB for 10,000 designs):
    its limit is :data:`MAX_SWEEP_BYTES`, not a system file's 1 MiB."""
    n = 120_000
    values = ", ".join(f'"{40 + (i % 400) / 10:g} kN"' for i in range(n))
    text = f'method = "list"\n[factors]\n"beam.G" = {{ values = [{values}] }}\n'
    path = tmp_path / "list.toml"
    path.write_text(text, encoding="utf-8")
    assert path.stat().st_size > MAX_INPUT_BYTES
    assert load_sweep(path).samples == n


def test_a_fifo_opened_for_writing_is_still_refused(tmp_path: Path) -> None:
    """Even with a writer holding the pipe open (data waiting), the file is not a regular file: refused.
    (The writer lets go after :data:`HANG` s, so that a reader that waits for the end fails, not hangs.)"""
    path = tmp_path / "p.toml"
    os.mkfifo(path)
    rfd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # so that the writer's open does not block
    wfd = os.open(path, os.O_WRONLY)
    os.write(wfd, b"x = 1\n")
    lock = threading.Lock()
    open_fds = [wfd, rfd]

    def let_go() -> None:
        with lock:
            while open_fds:
                os.close(open_fds.pop())

    timer = threading.Timer(HANG, let_go)
    timer.start()
    try:
        t0 = time.monotonic()
        with pytest.raises(ConfigError, match="named pipe"):
            read_toml(path, "system file", "dathc init p.toml")
        assert time.monotonic() - t0 < HANG
    finally:
        timer.cancel()
        let_go()


# the size of a sweep's plan --------------------------------------------------------------------


def _sweep(tmp_path: Path, samples: int, keep: str) -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(_sweep_text(samples=samples, keep=keep), encoding="utf-8")
    return path


def test_estimate_counts_runs_and_the_stored_bytes_by_keep(tmp_path: Path) -> None:
    none = estimate(load_sweep(_sweep(tmp_path, 1000, "none")))
    every = estimate(load_sweep(_sweep(tmp_path, 1000, "all")))
    faults = estimate(load_sweep(_sweep(tmp_path, 1000, "faults")))
    assert none.runs == every.runs == 1000 and none.series_bytes == 0
    # the paper's rig: 100 s at 10 ms, about 1.4 MB of Parquet per run
    assert 1.0e9 < every.stored_bytes < 2.0e9 and every.plan_bytes > 0
    assert faults.stored_bytes == every.stored_bytes and "up to" in faults.text()
    assert none.stored_bytes < 1e6 and 'keep = "none"' in none.text()


@pytest.mark.parametrize(
    ("samples", "keep", "fragment"),
    [
        (10_000_000, "all", f"past the budget of {RUN_BUDGET:,} runs"),
        (RUN_BUDGET + 1, "none", f"past the budget of {RUN_BUDGET:,} runs"),
        (10_000, "all", f"past the budget of {STORE_BUDGET / 1e9:g} GB of store"),
        (10_000, "faults", "store of up to about"),
    ],
)
def test_a_sweep_past_the_budget_is_refused_before_planning(
    samples: int, keep: str, fragment: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = _sweep(tmp_path, samples, keep)
    t0 = time.monotonic()
    rc = main(["sweep", str(sweep), "--out", str(tmp_path / "store"), "--quiet"])
    elapsed = time.monotonic() - t0
    out, err = capsys.readouterr()
    assert rc == 2 and err.count("\n") == 1 and err.startswith("dathc: error: "), err
    assert fragment in err and f"{samples:,} runs" in err and "--allow-large" in err, err
    assert not (tmp_path / "store").exists() and out == ""
    assert elapsed < 30.0  # refused from the file alone: nothing planned (10 million runs: about 80 s)


def test_allow_large_lets_the_estimate_pass(tmp_path: Path) -> None:
    sweep = load_sweep(_sweep(tmp_path, 10_000, "all"))
    with pytest.raises(ConfigError, match=r"^keep: 10,000 runs: .*about 14 GB"):
        check_size(sweep)
    assert check_size(sweep, allow_large=True).runs == 10_000
    assert check_size(load_sweep(_sweep(tmp_path, 200, "all"))).runs == 200  # inside the budget


def test_allow_large_belongs_to_running_a_sweep(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    rc = main(["sweep", "summarize", str(tmp_path), "--allow-large"])
    _, err = capsys.readouterr()
    assert rc == 2 and "--allow-large runs a sweep" in err and err.count("\n") == 1
