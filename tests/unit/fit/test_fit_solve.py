"""The fit on measurements the model made with known parameters plus noise: the known values come
back inside their intervals, the noise is estimated, and parameters the data cannot tell apart are said."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dathc.fit import fit_files
from fittools import NOISE, TRUE, short_rig, synthetic


def test_a_known_friction_is_recovered_inside_its_interval(fit_case: tuple[Path, Path]) -> None:
    rig, measured = fit_case
    _, meas, res = fit_files(rig, measured, ["cylinder.F_coul1"], max_runs=40)
    (value,), ((lo, hi),) = res.values, res.ci95
    assert lo < TRUE["cylinder.F_coul1"] < hi
    assert abs(value - 2000.0) > 5 * (hi - lo) / 4  # it moved away from the file's 2000 N, and is sure of it
    for name, sigma in NOISE.items():  # the noise is read back from the residuals
        assert res.sigma[name] == pytest.approx(sigma, rel=0.25)
    assert res.warnings == ()
    assert res.correlation.shape == (1, 1) and res.runs <= 40
    assert [m.shape for m in res.model] == [c.t.shape for c in meas.channels]


def test_parameters_the_data_cannot_tell_apart_are_said(tmp_path: Path) -> None:
    # the pump's flow is displacement x speed (Eq. 10, its leakage too): only the product is seen
    rig = short_rig(tmp_path / "rig.toml")
    measured = synthetic(rig, tmp_path / "m.csv", {"pump.speed": 24.0}, {"x1": 0.2e-3, "p1": 0.05e6})
    _, _, res = fit_files(rig, measured, ["pump.displacement", "pump.speed"], max_runs=12)
    assert any("cannot be told apart" in w for w in res.warnings), res.warnings
    finite = np.isfinite(res.correlation[0, 1])
    assert not finite or abs(res.correlation[0, 1]) > 0.95


@pytest.mark.slow
def test_two_parameters_are_recovered_with_their_intervals(tmp_path: Path) -> None:
    rig = short_rig(tmp_path / "rig.toml")
    truth = {"cylinder.F_coul1": 3200.0, "pump.volumetric_efficiency": 0.90}
    measured = synthetic(rig, tmp_path / "m.csv", truth, NOISE, seed=7)
    _, _, res = fit_files(rig, measured, list(truth), workers=2)
    for (lo, hi), v in zip(res.ci95, truth.values(), strict=True):
        assert lo < v < hi
    assert abs(res.correlation[0, 1]) < 0.95 and res.warnings == ()
