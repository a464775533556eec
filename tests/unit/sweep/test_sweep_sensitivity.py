"""method = "saltelli" and the Sobol' indices of ``dathc sweep summarize``: SALib's design in the plan, the
indices of the Ishigami function against their analytic values, the reasons for none, one real sweep."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from clitools import run_cli
from dathc.errors import ConfigError
from dathc.sweep.plan import design_values, make_plan, planned_ids
from dathc.sweep.sampling import saltelli_points
from dathc.sweep.sensitivity import Sensitivity, sensitivities, sobol_indices
from dathc.sweep.spec import load_sweep, resolved_text, sweep_from_dict

RANGES = {
    "beam.G": {"low": "40 kN", "high": "80 kN"},
    "cylinder.coulomb_friction": {"low": "2 kN", "high": "4 kN"},
    "pump.speed": {"low": "1200 rpm", "high": "1800 rpm"},
}


def _saltelli(n: int, factors: dict[str, dict[str, str]] = RANGES, seed: int = 5) -> object:
    return sweep_from_dict({"method": "saltelli", "samples": n, "seed": seed, "factors": factors})


def test_the_design_is_salib_s_blocks_of_a_ab_and_b() -> None:
    """Each block of d + 2 runs: A, then A with factor j from B (j = 0 .. d-1), then B: the order
    SALib.analyze.sobol reads."""
    n, d = 8, 3
    u = saltelli_points(n, d, seed=2)
    assert u.shape == (n * (d + 2), d) and np.all((u >= 0) & (u < 1))
    for block in u.reshape(n, d + 2, d):
        a, b = block[0], block[-1]
        for j in range(d):
            expect = a.copy()
            expect[j] = b[j]
            assert np.array_equal(block[1 + j], expect)
    assert np.array_equal(u, saltelli_points(n, d, seed=2)) and not np.array_equal(u, saltelli_points(n, d, seed=3))


def test_a_saltelli_sweep_plans_base_points_times_factors_plus_two(tmp_path: Path) -> None:
    sweep = _saltelli(16)
    assert sweep.samples == 16 * 5  # type: ignore[attr-defined]
    values = design_values(sweep)  # type: ignore[arg-type]
    u = saltelli_points(16, 3, seed=5)
    assert np.allclose(values[:, 0], 40e3 + u[:, 0] * 40e3)
    # the resolved file (samples = base points) plans the same runs, and so does the store's marker
    p = tmp_path / "again.toml"
    p.write_text(resolved_text(sweep))  # type: ignore[arg-type]
    text = p.read_text()
    assert "samples = 16\n" in text and "# runs: 80" in text
    plan = make_plan(sweep)  # type: ignore[arg-type]
    assert make_plan(load_sweep(p)) == plan
    assert planned_ids(sweep.resolved()) == {r.sample: r.run_id for r in plan}  # type: ignore[attr-defined]


@pytest.mark.parametrize(
    ("samples", "says"),
    [
        (None, "samples: give the base points, e.g. samples = 64"),
        (12, "samples: 12 is not a power of two from 2"),
        (1, "samples: 1 is not a power of two from 2"),
        (True, "samples: true is not a power of two"),
        (2**22, "samples: 4194304 base points make 20971520 runs, at most 10000000"),
    ],
)
def test_saltelli_samples_errors_are_one_line(samples: object, says: str) -> None:
    data: dict[str, object] = {"method": "saltelli", "factors": RANGES}
    if samples is not None:
        data["samples"] = samples
    with pytest.raises(ConfigError) as err:
        sweep_from_dict(data)
    assert str(err.value).startswith(says) and "\n" not in str(err.value)
    assert "runs = samples x (factors + 2)" in str(err.value)


def _ishigami_analytic(a: float = 7.0, b: float = 0.1) -> tuple[list[float], list[float]]:
    """First-order and total indices of sin x1 + a sin^2 x2 + b x3^4 sin x1 over [-pi, pi]^3."""
    pi4 = math.pi**4
    v1 = 0.5 * (1 + b * pi4 / 5) ** 2
    v2 = a * a / 8
    v13 = b * b * pi4 * pi4 * (1 / 18 - 1 / 50)
    v = v1 + v2 + v13
    return [v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v]


def _frame_of(sweep: object, speed: np.ndarray) -> pd.DataFrame:
    values = design_values(sweep)  # type: ignore[arg-type]
    n = len(values)
    cols: dict[str, object] = {"sample": np.arange(n), "run_id": [f"{i:016x}" for i in range(n)]}
    for j, k in enumerate(sweep.keys):  # type: ignore[attr-defined]
        cols[k] = values[:, j]
    cols |= {
        "status": ["ok"] * n,
        "reason": [None] * n,
        "erected": [True] * n,
        "overspeed_descent": [False] * n,
        "peak_retraction_speed": speed,
    }
    return pd.DataFrame(cols)


def test_ishigami_indices_hold_the_analytic_values_within_their_intervals() -> None:
    """The store's path end to end, the outcome injected: the plan's factor values mapped to [-pi, pi]^3,
    the Ishigami function as the "speed"; each index within its 95 % interval of the analytic value."""
    from SALib.test_functions import Ishigami

    sweep = _saltelli(512)
    values = design_values(sweep)  # type: ignore[arg-type]
    lows = np.array([f.low for f in sweep.factors])  # type: ignore[attr-defined]
    highs = np.array([f.high for f in sweep.factors])  # type: ignore[attr-defined]
    x = -math.pi + 2 * math.pi * (values - lows) / (highs - lows)
    found = sensitivities(_frame_of(sweep, Ishigami.evaluate(x)), sweep.resolved())  # type: ignore[attr-defined]
    assert found is not None
    fault, speed = found
    assert fault == Sensitivity("overspeed_descent", reason="the same in every run: no variance to share out")
    first, total = _ishigami_analytic()
    by_key = {i.key: i for i in speed.indices}
    assert [i.key for i in speed.indices] == list(RANGES)  # strongest ST first: 0.56, 0.44, 0.24
    for j, key in enumerate(RANGES):
        i = by_key[key]
        assert abs(i.first - first[j]) <= i.first_conf, (key, i)
        assert abs(i.total - total[j]) <= i.total_conf, (key, i)
        assert 0 < i.first_conf < 0.2 and 0 < i.total_conf < 0.2
    # the same seed gives the same intervals; the outcomes shuffled out of the design's order lose
    # the first-order indices (the check can fail: the order is what the estimators read)
    again = sensitivities(_frame_of(sweep, Ishigami.evaluate(x)), sweep.resolved())  # type: ignore[attr-defined]
    assert again == found
    shuffled = sobol_indices(np.random.default_rng(0).permutation(Ishigami.evaluate(x)), list(RANGES), 5)
    assert not isinstance(shuffled, str) and all(abs(i.first) < 0.2 for i in shuffled)


def test_indices_are_left_out_with_the_reason() -> None:
    sweep = _saltelli(4, {k: RANGES[k] for k in ("beam.G", "pump.speed")})
    n = 16
    speed = np.linspace(0.1, 0.2, n)
    resolved = sweep.resolved()  # type: ignore[attr-defined]
    frame = _frame_of(sweep, speed)

    unfinished = sensitivities(frame.iloc[:10], resolved)
    assert unfinished is not None
    assert all(s.reason.startswith("the store holds 10 of 16 planned runs") and not s.indices for s in unfinished)

    bad = frame.copy()
    bad.loc[3, "status"], bad.loc[5, "status"] = "rejected", "failed"
    assert {s.reason for s in sensitivities(bad, resolved) or []} == {
        "1 rejected and 1 failed of 16 runs; the Saltelli design needs every run's outcome (narrow the factors "
        "so that every design is valid)"
    }

    low = frame.copy()
    low.loc[[0, 7], "erected"] = False
    low["overspeed_descent"] = low["beam.G"] > 60e3
    fault, by_speed = sensitivities(low, resolved) or []
    assert fault.reason.startswith("2 of 16 runs did not erect the beam") and not fault.indices
    assert by_speed.reason == "" and len(by_speed.indices) == 2

    erected = frame.copy()
    erected["overspeed_descent"] = erected["beam.G"] > 60e3
    fault, _ = sensitivities(erected, resolved) or []
    assert fault.reason == "" and fault.indices[0].key == "beam.G" and fault.indices[0].total > 0.5

    blank = frame.copy()
    blank.loc[2, "peak_retraction_speed"] = np.nan
    assert (sensitivities(blank, resolved) or [])[1].reason == "1 of 16 runs hold no value of peak_retraction_speed"

    lhs = dict(resolved, method="sobol")  # a plain Sobol' sequence is no Saltelli design
    assert sensitivities(frame, lhs) is None


def test_a_real_saltelli_sweep_summarizes_its_sobol_indices(tmp_path: Path) -> None:
    """16 short runs (extend 3 s, retract 3 s): the beam never erects, so no fault indices; the peak
    retraction speed's indices rank the load first."""
    f = tmp_path / "sweep.toml"
    f.write_text(
        'method = "saltelli"\nsamples = 4\nseed = 3\nenvelope = false\n[factors]\n'
        '"beam.G" = { low = "40 kN", high = "80 kN" }\n"cylinder.coulomb_friction" = { low = "2 kN", high = "4 kN" }\n'
        '[scenario]\nt_end = "6 s"\ncommand = [[0, 1.0], [3, -1.0]]\n'
    )
    store = tmp_path / "store"
    ran = run_cli("sweep", f, "--out", store, "--quiet", "--jobs", "1")
    assert ran.returncode == 0, ran.stderr
    assert "16 of 16 runs" in ran.stdout
    again = run_cli("sweep", f, "--out", store, "--quiet", "--jobs", "1")  # the store's plan is the file's
    assert again.returncode == 0 and "nothing to run: all 16 runs had finished" in again.stdout, again.stderr
    out = run_cli("sweep", "summarize", store, "--report", tmp_path / "summary")
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "Sobol' indices (SALib; Saltelli design of 4 x 4 = 16 runs)" in text
    assert "with the fault: not computed: 16 of 16 runs did not erect the beam" in text
    rows = re.findall(r"^    (\S+)\s+([+-]\d\.\d+) ± (\d\.\d+)\s+([+-]\d\.\d+) ± (\d\.\d+)$", text, re.M)
    assert [r[0] for r in rows] == ["beam.G", "cylinder.coulomb_friction"], text
    g, friction = ({"S1": float(r[1]), "ST": float(r[3])} for r in rows)
    assert g["ST"] > 0.5 > friction["ST"]
    # the report shows the same indices
    page = (tmp_path / "summary" / "report.html").read_text(encoding="utf-8")
    assert "<h2>Sobol' sensitivity indices</h2>" in page and "With the fault: not computed: 16 of 16 runs" in page
    assert f"<td>{rows[0][1]} &plusmn; {rows[0][2]}</td>" in page
    # docs/sweep.md shows this very output
    block = text[text.index("Sobol' indices") : text.index("\nreport: ")]
    assert block in (Path(__file__).resolve().parents[3] / "docs" / "sweep.md").read_text(encoding="utf-8")
