"""The fit tests' shared case (tests/fittools.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from fittools import NOISE, TRUE, short_rig, synthetic


@pytest.fixture(scope="session")
def fit_case(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(system file, measurement file) of the short rig measured with :data:`TRUE` and :data:`NOISE`."""
    d = tmp_path_factory.mktemp("fitcase")
    rig = short_rig(d / "rig.toml")
    return rig, synthetic(rig, d / "measured.csv", TRUE, NOISE)
