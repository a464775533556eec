"""Reading a measurement file: units from the header into SI, one-line errors naming the column or row."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dathc.errors import ConfigError
from dathc.fit.measured import measurable, read_measured


def _csv(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "m.csv"
    p.write_text(text)
    return p


def test_units_are_read_into_si_and_each_channel_keeps_its_own_times(tmp_path: Path) -> None:
    p = _csv(tmp_path, "t [ms],x1 [mm],p1 [bar],phi [deg]\n0,1,10,\n500,2,,45\n1000,3,30,90\n1500,4,40,\n2000,,50,91\n")
    m = read_measured(p, 2)
    x1, p1, phi = m.channels
    np.testing.assert_allclose(x1.t, [0.0, 0.5, 1.0, 1.5])
    np.testing.assert_allclose(x1.y, [1e-3, 2e-3, 3e-3, 4e-3])
    np.testing.assert_allclose(p1.t, [0.0, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(p1.y, [1e6, 3e6, 4e6, 5e6])
    np.testing.assert_allclose(phi.y, np.radians([45.0, 90.0, 91.0]))
    assert (x1.si_unit, p1.si_unit, phi.si_unit) == ("m", "Pa", "rad")
    assert m.t_end == 2.0 and m.samples == 11


@pytest.mark.parametrize(
    ("text", "says"),
    [
        ("t,x1 [mm]\n0,1\n1,2\n2,3\n", "column 't' gives no unit; write the time with its unit"),
        ("t [s],x1\n0,1\n1,2\n2,3\n", "column 'x1' gives no unit"),
        ("t [s],x9 [mm]\n0,1\n1,2\n2,3\n", "x9 is not a quantity the model computes"),
        ("t [s],u [-]\n0,1\n1,2\n2,3\n", "u is not a quantity the model computes"),
        ("t [s],x1 [MPa]\n0,1\n1,2\n2,3\n", "column 'x1 [MPa]'"),
        ("t [s],x1 [mm]\n0,1\n1,nan\n2,3\n", "row 3 is 'nan'; give a finite number"),
        ("t [s],x1 [mm]\n0,1\n2,2\n1,3\n", "the time must increase from row to row (row 4 does not)"),
        ("t [s],x1 [mm]\n0,1\n1,\n2,\n3,4\n", "has 2 values; give at least 3"),
        ("t [s],x1 [mm],x1 [m]\n0,1,1\n1,2,2\n2,3,3\n", "x1 is given twice"),
        ("x1 [mm],t [s]\n0,1\n1,2\n2,3\n", "the first column must be the time"),
        ("t [s],x1 [mm]\n0,1\n", "at least 3 rows"),
    ],
)
def test_a_bad_file_is_one_line_naming_what_to_change(tmp_path: Path, text: str, says: str) -> None:
    with pytest.raises(ConfigError) as err:
        read_measured(_csv(tmp_path, text), 2)
    msg = str(err.value)
    assert says in msg and "\n" not in msg and "m.csv" in msg


def test_a_missing_file_or_a_directory_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="measurement file"):
        read_measured(tmp_path / "nope.csv", 2)
    with pytest.raises(ConfigError):
        read_measured(tmp_path, 2)


def test_the_channels_follow_the_number_of_stages() -> None:
    assert {"x1", "x2", "v2", "p1", "p2", "phi"} <= set(measurable(2))
    assert "x3" in measurable(3) and "x3" not in measurable(2)
    assert "u" not in measurable(2)
