"""The minimum wall applies to system files (issue 18): a 0.05 mm wall is refused in one line.

``d1 = 220 mm, d2 = 219.9 mm`` left a 0.05 mm gland between the barrel bore and the stage-1 tube;
it was accepted, "met the constraint" and ran away. Every radial wall of a system file's cylinder,
``(d(i) - d(i+1))/2``, must be at least ``WALL_MIN`` (5 mm, the design screen's ``walls.tube_min``).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dathc.cli.main import main
from dathc.errors import ConfigError
from dathc.io.config import example_system_text, load_system
from dathc.model import tables
from dathc.model.nstage import WALL_MIN, thin_walls


def _rig(tmp_path: Path, **cylinder: str) -> Path:
    text = example_system_text("rig.toml")
    for key, value in cylinder.items():
        (line,) = [ln for ln in text.splitlines() if ln.startswith(f"{key} = ")]
        text = text.replace(line, f'{key} = "{value}"')
    path = tmp_path / "rig.toml"
    path.write_text(text)
    return path


def test_a_thin_gland_is_refused_naming_both_keys(tmp_path: Path) -> None:
    with pytest.raises(ConfigError) as err:
        load_system(_rig(tmp_path, d2="219.9 mm"))
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith("cylinder.d1, cylinder.d2: the radial wall (d1 - d2)/2 = 0.05 mm")
    assert "at least 5 mm" in msg and "make d2 at most 210 mm or d1 at least 229.9 mm" in msg


def test_a_thin_tube_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match=r"^cylinder\.d2, cylinder\.d3: the radial wall \(d2 - d3\)/2 = 2 mm"):
        load_system(_rig(tmp_path, d3="196 mm"))


def test_the_cli_refuses_it_with_exit_2_and_no_traceback(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["simulate", str(_rig(tmp_path, d2="219.9 mm"))]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1
    assert err.startswith("dathc: error: cylinder.d1, cylinder.d2: ") and "Traceback" not in err


def test_the_list_form_names_its_items(tmp_path: Path) -> None:
    text = example_system_text("rig.toml", stages=3)
    (line,) = [ln for ln in text.splitlines() if ln.startswith("diameters = ")]
    path = tmp_path / "rig3.toml"
    path.write_text(text.replace(line, 'diameters = ["250 mm", "240 mm", "200 mm", "180 mm", "176 mm", "110 mm"]'))
    pattern = r"^cylinder\.diameters\[3\], cylinder\.diameters\[4\]: .* = 2 mm \(stage-2 tube\)"
    with pytest.raises(ConfigError, match=pattern):
        load_system(path)
    path.write_text(text)
    load_system(path)  # the three-stage rig as shipped


def test_the_papers_rigs_pass() -> None:
    for case in tables.cases().values():
        assert thin_walls((case.d1, case.d2, case.d3, case.d4)) == [], case
    assert thin_walls(tables.THREE_STAGE.diameters) == []  # its 250/240 mm gland is 5 mm exactly
    assert thin_walls((0.220, 0.2199, 0.140, 0.080)) == [(0, pytest.approx(0.05e-3))]
    assert WALL_MIN == 5e-3
