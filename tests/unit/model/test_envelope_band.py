"""The envelope's margin band (dathc.model.envelope_band): one declared value with its source, a margin read as a
pressure on its seat's bore, and three calls."""

from __future__ import annotations

import math

import pytest

from dathc import paper
from dathc.model.envelope import envelope
from dathc.model.envelope_band import BAND_SOURCE, MARGIN_BAND, classify, pressure_margin, seat_bore


def test_the_band_is_declared_once_with_the_proof_it_comes_from() -> None:
    assert 0.1e6 <= MARGIN_BAND <= 20e6  # a pressure [Pa], a fraction of the relief setting
    assert "dathc assess --proof" in BAND_SOURCE and "derive_band" in BAND_SOURCE


def test_the_pressure_margin_is_the_force_over_the_seated_stage_bore() -> None:
    sp = paper.system(8, "F1")
    env = envelope(sp)
    assert env.worst["retract"] is not None and env.worst["retract"].seated == 2  # two stages: stage 2's seat
    d3 = sp.cylinder.diameters[2]
    assert seat_bore(env, sp) == pytest.approx(math.pi / 4 * d3**2, rel=1e-12)
    assert pressure_margin(env, sp) == pytest.approx(env.margin / (math.pi / 4 * d3**2), rel=1e-12)


@pytest.mark.parametrize(
    ("pressure", "call"),
    [(-1.0, "may float"), (0.0, "may float"), (math.nan, "may float"), (1.0, "marginal"),
     (MARGIN_BAND * 0.999, "marginal"), (MARGIN_BAND, "cannot float"), (10 * MARGIN_BAND, "cannot float")],
)  # fmt: skip
def test_three_calls(pressure: float, call: str) -> None:
    assert classify(pressure) == call
    assert classify(pressure, band=0.5) == ("may float" if not pressure > 0 else "cannot float")
