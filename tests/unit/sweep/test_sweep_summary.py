"""``dathc sweep summarize``: the Wilson interval against worked numbers, grouping, rank correlations, the report."""

from __future__ import annotations

import base64
import contextlib
import io
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dathc.cli.main import main
from dathc.sweep.summary import by_factor, estimate, factor_keys, fault_map, influences, top_two, wilson

SMALL = """method = "lhs"
samples = 6
seed = 11
[factors]
"beam.G" = { low = "40 kN", high = "80 kN" }
"cylinder.d4" = { low = "80 mm", high = "125 mm" }
"cylinder.d2" = { values = ["180 mm", "200 mm"] }
[scenario]
t_end = "100 s"
"""


def _frame(n: int = 40, seed: int = 0) -> pd.DataFrame:
    """A store-shaped frame: fault when G > 60 kN; speed rising with G; friction irrelevant."""
    rng = np.random.default_rng(seed)
    g = np.linspace(40e3, 80e3, n)
    f = rng.permutation(np.linspace(2e3, 4e3, n))
    return pd.DataFrame(
        {
            "sample": np.arange(n),
            "run_id": [f"{i:016x}" for i in range(n)],
            "beam.G": g,
            "cylinder.coulomb_friction": f,
            "cylinder.d2": np.where(np.arange(n) % 2 == 0, 0.18, 0.2),
            "status": ["ok"] * n,
            "reason": [None] * n,
            "erected": [True] * n,
            "overspeed_descent": g > 60e3,
            "peak_retraction_speed": 0.05 + g * 1e-6,
        }
    )


def _run(argv: list[str]) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = main(argv)
    return status, out.getvalue()


def test_wilson_against_worked_numbers() -> None:
    # 5 of 10 at 95 %: centre 0.5, half-width 1.96/(1 + 0.38415) * sqrt(0.025 + 0.0096) = 0.2634
    low, high = wilson(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-4) and high == pytest.approx(0.7634, abs=1e-4)
    # none of 40: the upper bound is z^2 / (n + z^2) = 3.8415 / 43.8415
    assert wilson(0, 40) == (0.0, pytest.approx(3.841459 / 43.841459, rel=1e-6))
    assert wilson(40, 40)[1] == 1.0 and all(math.isnan(v) for v in wilson(0, 0))
    with pytest.raises(ValueError):
        wilson(3, 2)


@pytest.mark.parametrize(("k", "n"), [(0, 1), (1, 7), (13, 50), (81, 263), (999, 1000)])
def test_wilson_equals_scipy(k: int, n: int) -> None:
    from scipy.stats import binomtest

    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    assert wilson(k, n) == (pytest.approx(ci.low, abs=1e-12), pytest.approx(ci.high, abs=1e-12))


def test_estimate_counts_only_ok_erected_runs() -> None:
    frame = _frame(10)
    frame.loc[0, "status"] = "rejected"
    frame.loc[1, "status"] = "failed"
    frame.loc[2, "erected"] = False
    frame.loc[[0, 1, 2], "overspeed_descent"] = True  # not counted: these runs cannot show a fault
    e = estimate(frame)
    assert (e.faults, e.runs) == (int((frame["beam.G"] > 60e3).sum()), 7)
    assert e.low < e.p < e.high
    assert factor_keys(frame) == ["beam.G", "cylinder.coulomb_friction", "cylinder.d2"]


def test_groups_equal_width_bins_and_discrete_values() -> None:
    frame = _frame(40)
    groups = by_factor(frame, "beam.G", bins=4)
    assert [g.low for g in groups] == pytest.approx([40e3, 50e3, 60e3, 70e3]) and groups[-1].high == 80e3
    assert sum(g.estimate.runs for g in groups) == 40  # the largest value is in the last bin
    assert [g.estimate.p for g in groups][:2] == [0.0, 0.0] and groups[-1].estimate.p == 1.0
    values = by_factor(frame, "cylinder.d2", discrete=True)
    assert [(g.low, g.estimate.runs) for g in values] == [(0.18, 20), (0.2, 20)]
    with pytest.raises(ValueError, match="at least 1"):
        by_factor(frame, "beam.G", bins=0)


def test_influences_rank_the_factor_that_matters_first() -> None:
    frame = _frame(40)
    infl = influences(frame)
    assert infl[0].key == "beam.G" and infl[0].rho_fault > 0.8 and infl[0].rho_speed == pytest.approx(1.0)
    assert abs(next(i for i in infl if i.key == "cylinder.coulomb_friction").rho_fault) < 0.4
    assert top_two(frame)[0] == "beam.G"
    frame["overspeed_descent"] = False  # no fault at all: no correlation with it, the speed still ranks
    infl = influences(frame)
    assert all(math.isnan(i.rho_fault) for i in infl) and infl[0].key == "beam.G"


def test_fault_map_counts_every_run_once() -> None:
    frame = _frame(40)
    fmap = fault_map(frame, "beam.G", "cylinder.d2", bins=4)
    assert fmap.runs.shape == (2, 4) and fmap.runs.sum() == 40 and fmap.faults.sum() == 20
    assert np.nanmax(fmap.probability) == 1.0 and np.nanmin(fmap.probability) == 0.0


@pytest.fixture(scope="module")
def store(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A real 6-run store (t_end 100 s: the runs erect)."""
    d = tmp_path_factory.mktemp("summary")
    (d / "sweep.toml").write_text(SMALL)
    status, _ = _run(["sweep", str(d / "sweep.toml"), "--out", str(d / "store"), "--jobs", "2", "--quiet"])
    assert status == 0
    return d / "store"


def test_summarize_prints_probability_groups_and_correlations(store: Path) -> None:
    status, said = _run(["sweep", "summarize", str(store), "--by", "beam.G", "--bins", "3"])
    assert status == 0
    assert "fault probability (overspeed descent):" in said and "95 % Wilson interval" in said
    assert "by beam.G (3 equal-width bins):" in said and " kN - " in said
    assert "factors that matter most" in said and "cylinder.d4" in said
    status, said = _run(["sweep", "summarize", str(store), "--by", "cylinder.d2"])
    assert status == 0 and "by cylinder.d2 (each value):" in said and "180 mm" in said and "200 mm" in said


def test_report_is_self_contained_and_never_overwrites(store: Path, tmp_path: Path) -> None:
    import matplotlib

    backend = matplotlib.get_backend()
    status, said = _run(["sweep", "summarize", str(store), "--report", str(tmp_path / "rep")])
    assert status == 0 and "report:" in said and matplotlib.get_backend() == backend
    text = (tmp_path / "rep" / "report.html").read_text()
    images = text.split('src="data:image/png;base64,')[1:]
    assert len(images) == 2 and all(base64.b64decode(i.split('"')[0])[:4] == b"\x89PNG" for i in images)
    assert "Fault probability over" in text and "Peak retraction speed" in text and "<script" not in text
    assert main(["sweep", "summarize", str(store), "--report", str(tmp_path / "rep")]) == 2  # exists
    assert main(["sweep", "summarize", str(store), "--report", str(tmp_path / "rep"), "--force"]) == 0
    assert main(["sweep", "summarize", str(store), "--report", str(store / "rep")]) == 2  # inside the store
    assert not (store / "rep").exists()


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["sweep", "summarize", "{tmp}/nothing"], "no such store"),
        (["sweep", "summarize", "{tmp}"], "not a dathc sweep store"),
        (["sweep", "summarize", "{store}", "--by", "beam.g"], 'not a factor of this sweep; did you mean "beam.G"?'),
        (["sweep", "summarize", "{store}", "--bins", "0"], "--bins: 0 must be at least 1"),
        (["sweep", "summarize"], "give the store"),
        (["sweep", "summarize", "{store}", "--out", "x"], "--out runs a sweep"),
        (["sweep", "{tmp}/s.toml", "--out", "{tmp}/s", "--by", "beam.G"], "--by is an option of `dathc sweep summ"),
        (["sweep", "{tmp}/s.toml"], "required: --out"),
    ],
)
def test_summarize_errors_are_one_line(
    store: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], fragment: str
) -> None:
    (tmp_path / "other.txt").write_text("x")
    argv = [a.format(tmp=tmp_path, store=store) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and fragment in err, err


def test_the_map_names_its_axes_in_words() -> None:
    """The map's axes say what the factor is, with its key (the ticks carry the unit); a column that is
    no system-file key keeps its name."""
    from dathc.report.sweep_report import factor_words, map_figure

    ax = map_figure(fault_map(_frame(), "beam.G", "cylinder.d2")).axes[0]
    assert ax.get_xlabel() == "weight of beam plus load (beam.G)"
    assert ax.get_ylabel() == "rod-1 (tube) outer diameter (cylinder.d2)"
    assert factor_words("cylinder.coulomb_friction").startswith("Coulomb friction of each stage's seals")
    assert "Eqs." not in factor_words("cylinder.coulomb_friction") and factor_words("not_a_key") == "not_a_key"
