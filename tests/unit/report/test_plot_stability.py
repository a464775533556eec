"""The stability figure (report/plot_stability.py): one line per phase, the zero line, files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from dathc.report.plotting import plot_stability


def _summary() -> dict[str, object]:
    pts = [
        {"phase": ph, "t": 0.0, "phi": math.radians(d), "frequency": 5.0, "damping": z, "growth": 0.0}
        for ph, d, z in (("raising", 5, -0.1), ("raising", 20, -0.05), ("lowering", 20, 0.06), ("lowering", 5, 0.1))
    ]
    osc = {"phase": "raising", "phi_start": 0.05, "phi_end": 0.5, "t_start": 1.0, "t_end": 9.0}
    return {"stability": pts, "oscillations": [osc]}


def test_damping_and_frequency_against_angle_for_both_phases(tmp_path: Path) -> None:
    fig = plot_stability(_summary(), tmp_path / "s.svg")
    ax_z, ax_f = fig.axes[:2]
    lines = {ln.get_label(): ln for ln in ax_z.get_lines() if not ln.get_label().startswith("_")}
    assert set(lines) == {"raising", "lowering"}
    assert list(lines["raising"].get_xdata()) == pytest.approx([5.0, 20.0])
    assert list(lines["lowering"].get_ydata()) == pytest.approx([0.1, 0.06])  # sorted by angle
    assert ax_z.get_ylabel() == "damping ratio [-]" and ax_f.get_xlabel() == "beam angle [deg]"
    assert (tmp_path / "s.svg").read_text(encoding="utf-8").lstrip().startswith("<?xml")
    with pytest.raises(ValueError, match="must end in one of"):
        plot_stability(_summary(), tmp_path / "s.txt")
