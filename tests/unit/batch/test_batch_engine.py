"""One batch engine, sweeps without text, the paper's rigs built in one place (issue 19).

Every batch user (the sweep, the Monte Carlo, the proof, the paper's study, ``dathc reproduce``,
``dathc design --verify``, the report's figures) submits its work to :func:`dathc.batch.run_pool`;
a sweep's run set on the base's SI values is the run its system-file text gives, exactly; the
paper's rigs of the study, the web page and ``dathc init`` are the ones :mod:`dathc.model.rigs` builds.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import pytest

from dathc.batch import executor
from dathc.errors import ConfigError


class _Seen(Exception):
    """Raised by the stand-in executor once a caller reached it."""


@pytest.fixture
def seen(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """The one executor replaced by a stand-in that records the function it was given and stops the caller."""
    calls: list[str] = []

    def stand_in(fn: Any, tasks: Any, workers: int, on_done: Any, **kw: Any) -> None:
        calls.append(f"{fn.__module__}.{fn.__name__}")
        raise _Seen(fn.__name__)

    monkeypatch.setattr(executor, "run_pool", stand_in)
    return calls


def test_the_paper_study_uses_the_one_executor(seen: list[str]) -> None:
    from dathc.paper import study

    with pytest.raises(_Seen):
        study(jobs=2, cases_=[1], loads=["F1"])
    assert seen == ["dathc.paper._job"]


def test_reproduce_uses_the_one_executor(seen: list[str], tmp_path: Path) -> None:
    from dathc.cli import reproduce

    with pytest.raises(_Seen):
        reproduce._execute([(1, "F1"), (2, "F1")], 2, 1.0, "csv", tmp_path, True, set())
    assert seen == ["dathc.paper.reproduce.run_into"]


def test_design_verify_uses_the_one_executor(seen: list[str], monkeypatch: pytest.MonkeyPatch) -> None:
    from dathc.design import verify as v

    monkeypatch.setattr(v, "rig", lambda req, *d: None)
    with pytest.raises(_Seen):
        v.verify([SimpleNamespace(diameters=(0.2, 0.18, 0.14, 0.125))] * 2, None, workers=2)  # type: ignore[list-item, arg-type]
    assert seen == ["dathc.design.verify._simulate_task"]


def test_report_figures_use_the_one_executor(seen: list[str], monkeypatch: pytest.MonkeyPatch) -> None:
    from dathc.report import builder

    jobs = [(f"f{i}", "plot_family", (), {"path": Path(f"f{i}.png")}) for i in range(2)]
    monkeypatch.setattr(builder, "_figure_jobs", lambda runs, d: jobs)
    with pytest.raises(_Seen):
        builder._figures({}, Path("."), jobs=2)
    assert seen == ["dathc.report.builder._draw"]


def test_sweep_monte_carlo_and_proof_use_the_one_executor(seen: list[str], tmp_path: Path) -> None:
    from dathc.assess import proof
    from dathc.assess.uncertainty import case_system, monte_carlo
    from dathc.sweep import run as run_sweep

    sweep = tmp_path / "s.toml"
    sweep.write_text('method = "lhs"\nsamples = 2\n[factors]\n"beam.G" = { low = "40 kN", high = "80 kN" }\n')
    with pytest.raises(_Seen):
        run_sweep(sweep, tmp_path / "store", jobs=2)
    table = {"method": "lhs", "samples": 2, "seed": 0, "factors": {"beam.G": {"low": "50 kN", "high": "60 kN"}}}
    with pytest.raises(_Seen):
        monte_carlo(case_system(8, "F1"), table, jobs=2)
    with pytest.raises(_Seen):
        proof.run(2, 1, tmp_path / "proof", jobs=2)
    assert seen == ["dathc.sweep.worker.run_batch"] * 3


def test_the_executor_runs_here_or_in_workers_alike() -> None:
    tasks = [(i,) for i in range(7)]
    assert executor.pool_map(math.factorial, tasks, 1) == [math.factorial(i) for i in range(7)]
    assert executor.pool_map(math.factorial, tasks, 2) == [math.factorial(i) for i in range(7)]
    with pytest.raises(ValueError):
        executor.pool_map(math.factorial, [(3,), (-1,)], 2)  # a task's error is the caller's


# --------------------------------------------------------------------------- sweeps without text

THREE = {
    "cylinder": {
        "diameters": ["250 mm", "240 mm", "200 mm", "180 mm", "150 mm", "130 mm"],
        "strokes": ["1.2 m", "1.2 m", "1.2 m"],
        "masses": ["180 kg", "140 kg", "100 kg"],
    }
}


def _routes(raw: dict[str, Any], values: dict[str, float]) -> tuple[Any, Any]:
    """A run built from the base's SI values, and the same run read from its system-file text
    (each a LoadedSystem, or the ConfigError's line)."""
    from dathc.io.config import build_system, read_values, system_file_from_dict
    from dathc.sweep.keys import Base, apply, apply_values, parse_key

    base = Base(raw, build_system(read_values(raw)), read_values(raw))
    targets = {parse_key(k): v for k, v in values.items()}
    out = []
    si = lambda: build_system(apply_values(base, targets))  # noqa: E731
    text = lambda: system_file_from_dict(apply(base, targets))  # noqa: E731
    for route in (si, text):
        try:
            out.append(route())
        except ConfigError as exc:
            out.append(str(exc))
    return out[0], out[1]


@pytest.mark.parametrize(
    ("raw", "values"),
    [
        ({}, {"beam.G": 61_234.5, "supply.p_k3": 1.83e7}),  # the derived rated pressure follows p_k3 in both
        ({}, {"cylinder.diameters[1]": 0.1905, "cylinder.d3": 0.1601, "counterbalance.kappa": 3.3}),
        ({"cylinder": {"diameters": ["220 mm", "200 mm", "160 mm", "125 mm"]}}, {"cylinder.d2": 0.19}),
        (THREE, {"cylinder.diameters[3]": 0.17, "cylinder.coulomb_friction": 1234.0, "cylinder.strokes[2]": 1.1}),
        ({}, {"beam.G": -5.0}),  # out of range: the same line
        ({}, {"cylinder.d2": 0.2199}),  # a wall too thin: the same line
        ({}, {"cylinder.d2": 0.3}),  # a rod wider than its bore: the same line
        (THREE, {"cylinder.diameters[2]": 0.245}),  # not nested: the same line
    ],
)
def test_a_sweep_value_set_without_text_is_the_text_route_run(raw: dict[str, Any], values: dict[str, float]) -> None:
    si, text = _routes(raw, values)
    if isinstance(text, str) or isinstance(si, str):
        assert si == text
    else:
        assert not isinstance(si, str), si
        assert si.system == text.system and si.settings == text.settings and si.derived == text.derived


def test_a_sweep_run_without_text_simulates_as_the_text_route() -> None:
    from dathc.simulation.run import simulate

    si, text = _routes({"solver": {"t_end": "3 s"}}, {"beam.G": 60_500.0, "supply.p_k3": 1.9e7})
    a = simulate(si.system, t_end=si.settings.t_end)
    b = simulate(text.system, t_end=text.settings.t_end)
    assert a.to_frame().equals(b.to_frame())


# --------------------------------------------------------------------------- the rigs


def test_the_paper_rigs_are_built_in_one_place() -> None:
    from dathc import paper
    from dathc.io.config_example import _example_system
    from dathc.io.config_keys import EXAMPLE_CASE, EXAMPLE_LOAD
    from dathc.model import rigs
    from dathc.model.tables import THREE_STAGE, case
    from dathc.web.inputs import paper_rig

    c = case(3)
    assert paper.system(3, "F2") == rigs.paper_system(3, "F2") == rigs.paper_rig((c.d1, c.d2, c.d3, c.d4), "F2")
    assert paper_rig((c.d1, c.d2, c.d3, c.d4), "F2").system == rigs.paper_system(3, "F2")
    assert _example_system(2) == rigs.paper_system(EXAMPLE_CASE, EXAMPLE_LOAD)
    assert _example_system(3) == rigs.three_stage_rig() == paper.three_stage_system()
    assert paper_rig(THREE_STAGE.diameters, THREE_STAGE.load).system == rigs.three_stage_rig(THREE_STAGE.diameters)
    other = (0.25, 0.23, 0.2, 0.17, 0.14, 0.12)
    assert dataclasses.replace(rigs.three_stage_rig(), cylinder=rigs.three_stage_rig(other).cylinder) == (
        rigs.three_stage_rig(other)
    )


def test_no_other_module_builds_the_paper_rigs() -> None:
    """The rig's pieces (Table 4's beam with a two-stage cylinder, the three-stage rig's command) are
    put together in :mod:`dathc.model.rigs` alone; the system-file reader takes Table 4's beam only as
    the default of ``[beam]``."""
    import dathc

    src = Path(dathc.__file__).parent
    found = []
    for path in sorted(src.rglob("*.py")):
        text = path.read_text()
        rel = path.relative_to(src).as_posix()
        if rel in ("model/rigs.py", "io/config.py"):
            continue
        if ("SystemParameters(" in text and "load_geometry(" in text) or ".command()" in text:
            found.append(rel)
    assert found == []
