"""``dathc init --sweep PATH``: the example sweep file loads, names its factors, and is never written
over a user's file."""

from __future__ import annotations

from pathlib import Path

import pytest

from dathc.cli.main import main
from dathc.sweep.spec import load_sweep


def test_the_example_sweep_file_loads(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "sweep.toml"
    assert main(["init", "--sweep", str(path)]) == 0
    assert "run `dathc sweep" in capsys.readouterr().out
    sweep = load_sweep(path)
    assert sweep.method == "lhs" and sweep.samples == 8 and sweep.seed == 7
    assert [f.key for f in sweep.factors] == ["beam.G", "cylinder.d2", "cylinder.coulomb_friction"]


def test_init_sweep_refuses_a_users_file_and_mixed_options(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "mine.toml"
    mine.write_text("keep me\n")
    assert main(["init", "--sweep", str(mine)]) == 2
    assert mine.read_text() == "keep me\n"
    capsys.readouterr()
    assert main(["init", "--sweep", str(tmp_path / "s.toml"), "--stages", "3"]) == 2
    assert "--sweep PATH writes a sweep file alone" in capsys.readouterr().err
