"""The fitted parameters: system-file keys, bounds in engineering units, one-line errors."""

from __future__ import annotations

import numpy as np
import pytest

from dathc.errors import ConfigError
from dathc.fit import load_base, parse_parameters
from dathc.fit.problem import Channels, end_time, simulate_channels
from fittools import short_rig


@pytest.fixture(scope="module")
def base(tmp_path_factory: pytest.TempPathFactory):  # type: ignore[no-untyped-def]
    return load_base(short_rig(tmp_path_factory.mktemp("rig") / "rig.toml"))


def test_default_bounds_are_a_factor_of_ten_inside_the_declared_range(base) -> None:  # type: ignore[no-untyped-def]
    f, eta = parse_parameters(["cylinder.F_coul1", "pump.volumetric_efficiency"], base)
    assert (f.start, f.low, f.high) == (2000.0, 200.0, 20000.0)
    assert eta.start == 0.95 and eta.low == pytest.approx(0.095) and eta.high == 1.0  # (0, 1]: capped at 1


def test_bounds_are_read_in_engineering_units(base) -> None:  # type: ignore[no-untyped-def]
    (f,) = parse_parameters(["cylinder.F_coul1=0.5 kN..5 kN"], base)
    assert (f.low, f.high) == (500.0, 5000.0)
    (d,) = parse_parameters(["cylinder.coulomb_friction[1]=1 kN..2 kN"], base)
    assert d.start == 1500.0 and d.key == "cylinder.coulomb_friction[1]"


@pytest.mark.parametrize(
    ("keys", "says"),
    [
        (["beam.g"], 'did you mean "beam.G"'),
        (["cylinder.F_coul1=3 kN..5 kN"], "outside the bounds"),
        (["cylinder.F_coul1=5 kN..3 kN"], "low bound must be below"),
        (["cylinder.F_coul1=1 kN"], "write the bounds as LOW..HIGH"),
        (["cylinder.F_coul1=1 MPa..2 MPa"], "cylinder.F_coul1"),
        (["cylinder.F_coul1", "cylinder.coulomb_friction[0]"], "sets what --fit cylinder.F_coul1 sets"),
        (["cylinder.coulomb_friction"], "its stages differ in the system file"),
        ([], "name at least one parameter"),
    ],
)
def test_a_bad_parameter_is_one_line(base, keys: list[str], says: str) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(ConfigError) as err:
        parse_parameters(keys, base)
    assert says in str(err.value) and "\n" not in str(err.value)


def test_the_model_channels_change_with_the_parameter(base) -> None:  # type: ignore[no-untyped-def]
    (f,) = parse_parameters(["cylinder.F_coul1"], base)
    t = np.linspace(1.5, 2.5, 5)
    ch = Channels(("p1", "p2"), (t, t))
    low = simulate_channels(base, (f.target,), (1000.0,), ch, 3.0)
    high = simulate_channels(base, (f.target,), (4000.0,), ch, 3.0)
    # stage 1 moving at the pump's steady speed: the pressure force carries 3 kN more friction
    # (quasi-static force balance on stage 1: cap area d1, annulus between d1 and d2)
    d1, d2 = base.loaded.system.cylinder.diameters[:2]
    cap, annulus = np.pi / 4 * d1**2, np.pi / 4 * (d1**2 - d2**2)
    force = (high[0] - low[0]) * cap - (high[1] - low[1]) * annulus
    np.testing.assert_allclose(force, 3000.0, rtol=0.05)


def test_the_run_ends_on_the_output_grid_at_the_last_sample(base) -> None:  # type: ignore[no-untyped-def]
    assert end_time(2.996, base.loaded.settings) == pytest.approx(3.0)
    assert end_time(3.0, base.loaded.settings) == pytest.approx(3.0)
