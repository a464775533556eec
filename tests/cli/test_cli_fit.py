"""``dathc fit`` in process: the files it writes, the files it never touches, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from clitools import run_cli
from fittools import NOISE, TRUE, short_rig, synthetic


@pytest.fixture(scope="module")
def case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("clifit")
    synthetic(short_rig(d / "rig.toml"), d / "measured.csv", TRUE, NOISE)
    return d


def test_a_fit_writes_its_folder_and_the_fitted_file_beside_the_input(case: Path) -> None:
    r = run_cli("fit", "rig.toml", "measured.csv", "--fit", "cylinder.F_coul1=500 N..10 kN", "--out", "fit", cwd=case)
    assert r.returncode == 0, r.stderr
    assert "cylinder.F_coul1 = " in r.stdout and "95 % interval" in r.stdout
    data = json.loads((case / "fit" / "fit.json").read_text())
    (p,) = data["parameters"]
    assert p["key"] == "cylinder.F_coul1" and p["ci95"][0] < TRUE["cylinder.F_coul1"] < p["ci95"][1]
    assert (case / "fit" / "residuals.png").read_bytes()[:4] == b"\x89PNG"
    fitted = (case / "rig.fitted.toml").read_text()
    assert "F_coul1 = " in fitted
    again = run_cli("fit", "rig.toml", "measured.csv", "--fit", "cylinder.F_coul1", "--out", "fit", cwd=case)
    assert again.returncode == 2 and "--force" in again.stderr  # its own previous fit: only with --force


def test_a_users_file_of_the_fitted_name_is_never_replaced(tmp_path: Path, case: Path) -> None:
    for name in ("rig.toml", "measured.csv"):
        (tmp_path / name).write_bytes((case / name).read_bytes())
    (tmp_path / "rig.fitted.toml").write_text("# mine\n")
    r = run_cli("fit", "rig.toml", "measured.csv", "--fit", "cylinder.F_coul1", "--out", "fit", "--force", cwd=tmp_path)
    assert r.returncode == 2 and "is not a file dathc wrote" in r.stderr
    assert (tmp_path / "rig.fitted.toml").read_text() == "# mine\n" and not (tmp_path / "fit").exists()


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--fit", "beam.g"], 'did you mean "beam.G"'),
        (["--fit", "cylinder.F_coul1", "--jobs", "0"], "--jobs"),
        (["--fit", "cylinder.F_coul1", "--max-runs", "1"], "--max-runs"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(case: Path, args: list[str], says: str, tmp_path: Path) -> None:
    r = run_cli("fit", case / "rig.toml", case / "measured.csv", *args, "--out", tmp_path / "f", cwd=tmp_path)
    assert r.returncode == 2 and says in r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
