"""A sweep store read back whole and once: copied parts, parts of another sweep, an unfinished store.

Every reader (``dathc sweep`` resuming, ``dathc sweep summarize``, :func:`dathc.sweep.load`) keys a
row by its ``sample`` and checks its ``run_id``: a copied part is counted once with a warning, a part
that disagrees is refused, and summarize checks the parts as resume does (one function) and says
how many runs of how many planned it counts.
"""

from __future__ import annotations

import contextlib
import io
import shutil
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from dathc.cli.main import main
from dathc.errors import OutputError
from dathc.sweep import load
from dathc.sweep.plan import make_plan, planned_ids
from dathc.sweep.spec import load_sweep
from dathc.sweep.store import read_checked

SMALL = """method = "lhs"
samples = 8
seed = 5
[factors]
"beam.G" = { low = "40 kN", high = "80 kN" }
"cylinder.d2" = { values = ["180 mm", "200 mm"] }
[scenario]
t_end = "10 s"
"""


def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """An 8-run sweep in 4 parts of 2 runs (t_end 10 s), kept pristine: each test copies it."""
    d = tmp_path_factory.mktemp("integrity")
    f = d / "sweep.toml"
    f.write_text(SMALL)
    status, _, err = _cli(["sweep", str(f), "--out", str(d / "store"), "--jobs", "1", "--batch", "2", "--quiet"])
    assert status == 0, err
    assert len(list((d / "store" / "results").glob("part-*.parquet"))) == 4
    return f, d / "store"


@pytest.fixture()
def store(made: tuple[Path, Path], tmp_path: Path) -> Path:
    shutil.copytree(made[1], tmp_path / "store")
    return tmp_path / "store"


def _parts(store: Path) -> list[Path]:
    return sorted((store / "results").glob("part-*.parquet"))


def _edited_part(part: Path, to: Path, **columns: list[object]) -> None:
    """A copy of ``part`` at ``to`` with some columns replaced (a part of another sweep)."""
    table = pq.read_table(part)
    for name, values in columns.items():
        i = table.schema.get_field_index(name)
        table = table.set_column(i, table.schema.field(i), pa.array(values, type=table.schema.field(i).type))
    pq.write_table(table, to)


def test_planned_ids_follow_from_the_marker_alone(tmp_path: Path) -> None:
    """The plan summarize checks against is the plan the sweep ran, for every kind of factor and method."""
    from dathc.sweep.store import settings

    sweeps = {
        "lhs": SMALL,
        "grid": '[factors]\n"beam.G" = { low = "40 kN", high = "80 kN", levels = 4 }\n'
        '"cylinder.d4" = { series = "GB/T 2348", low = "80 mm", high = "125 mm" }\n',
        "sobol": 'method = "sobol"\nsamples = 16\nseed = 3\n[factors]\n'
        '"cylinder.coulomb_friction" = { distribution = "normal", mean = "3 kN", sd = "0.4 kN" }\n'
        '"supply.p_k3" = { distribution = "uniform", low = "19 MPa", high = "23 MPa" }\n',
        "list": 'method = "list"\n[factors]\n"beam.G" = { values = ["40 kN", "50 kN", "40 kN"] }\n',
    }
    for name, text in sweeps.items():
        f = tmp_path / f"{name}.toml"
        f.write_text(text)
        sweep = load_sweep(f)
        want = {r.sample: r.run_id for r in make_plan(sweep)}
        assert planned_ids(sweep.resolved()) == want, name
    marker = tmp_path / "m"
    assert planned_ids({**load_sweep(tmp_path / "lhs.toml").resolved()}) and settings(marker) == {}
    with pytest.raises(ValueError, match="samples: the store's marker holds"):
        planned_ids({**load_sweep(tmp_path / "lhs.toml").resolved(), "samples": "eight"})


def test_a_copied_part_is_counted_once_with_a_warning(store: Path) -> None:
    first = _parts(store)[0]
    copy = store / "results" / "part-00000006-0badc0de.parquet"  # another name of dathc's form
    shutil.copyfile(first, copy)
    assert len(pq.read_table(first)) == 2
    with pytest.warns(UserWarning, match="a copy of runs already in .* each run is counted once"):
        frame = load(store)
    assert len(frame) == 8 and frame["sample"].is_unique and list(frame["sample"]) == list(range(8))
    frame, planned, notes = read_checked(store)
    assert (len(frame), planned) == (8, 8) and len(notes) == 1 and copy.name in notes[0]
    status, said, err = _cli(["sweep", "summarize", str(store)])
    assert status == 0, err
    assert f"warning: {copy}" in said and "8 of 8 planned runs:" in said and "(unfinished:" not in said


def test_resume_says_the_copy_and_counts_each_run_once(made: tuple[Path, Path], store: Path) -> None:
    f, _ = made
    copy = store / "results" / "part-00000099-0badc0de.parquet"
    shutil.copyfile(_parts(store)[1], copy)
    status, said, err = _cli(["sweep", str(f), "--out", str(store), "--quiet"])
    assert status == 0, err
    assert said.count("warning:") == 1 and copy.name in said and "counted once" in said
    assert "nothing to run: all 8 runs had finished" in said and "8 of 8 runs in" in said
    assert copy.is_file()  # not dathc's to delete


def test_a_part_that_disagrees_is_refused_by_every_reader(made: tuple[Path, Path], store: Path) -> None:
    """Two parts hold one run with different run_ids: without a plan (``load``) both are named; with
    the store's plan (summarize, resume) the part that is not of this sweep is named."""
    f, _ = made
    part = _parts(store)[0]
    samples = pq.read_table(part).column("sample").to_pylist()
    bad = store / "results" / "part-00000000-0badc0de.parquet"
    _edited_part(part, bad, run_id=["0" * 16] * len(samples))
    with pytest.raises(OutputError, match=f"holds run {samples[0]} with run_id [0-9a-f]{{16}}, but part-.* holds it"):
        load(store)
    with pytest.raises(OutputError, match=f"{bad.name}: holds run {samples[0]} with other parameters"):
        read_checked(store)
    for argv, where in (
        (["sweep", "summarize", str(store)], f"{store}"),
        (["sweep", str(f), "--out", str(store), "--quiet"], f"--out {store}"),
    ):
        status, said, err = _cli(argv)
        assert status == 2 and said == "" and err.count("\n") == 1, err
        assert err.startswith(f"dathc: error: {where}: results/{bad.name}: holds run {samples[0]} with other para")
        assert "move it out of the store" in err


@pytest.mark.parametrize(
    ("edit", "why"),
    [
        ({"run_id": ["0123456789abcdef"] * 2}, "with other parameters"),  # a part of another sweep
        ({"sample": [100, 101]}, "holds run 100, which this sweep does not plan"),  # out-of-plan samples
    ],
)
def test_summarize_refuses_what_resume_refuses(
    made: tuple[Path, Path], store: Path, edit: dict[str, list[object]], why: str
) -> None:
    """A part of another sweep takes the place of a lost one: summarize and resume refuse it, in the same words."""
    f, _ = made
    part = _parts(store)[-1]
    _edited_part(part, store / "results" / "part-00000100-0badc0de.parquet", **edit)
    part.unlink()
    status, said, err = _cli(["sweep", "summarize", str(store)])
    assert status == 2 and said == "" and err.count("\n") == 1 and why in err, err
    assert err.startswith(f"dathc: error: {store}: results/part-00000100-0badc0de.parquet: holds run ")
    status, _, again = _cli(["sweep", str(f), "--out", str(store), "--quiet"])
    assert status == 2 and again == err.replace(f"error: {store}", f"error: --out {store}")


def test_summarize_refuses_a_file_dathc_did_not_write(store: Path) -> None:
    shutil.copyfile(_parts(store)[0], store / "results" / "copy.parquet")
    status, _, err = _cli(["sweep", "summarize", str(store)])
    assert status == 2 and err.count("\n") == 1 and "'results/copy.parquet'" in err and "did not write" in err


def test_an_unfinished_store_says_how_many_runs_were_planned(made: tuple[Path, Path], store: Path) -> None:
    f, _ = made
    _parts(store)[1].unlink()  # as a store killed before that batch finished
    status, said, err = _cli(["sweep", "summarize", str(store)])
    assert status == 0, err
    head = said.splitlines()[0]
    assert head.startswith(f"{store}: 6 of 8 planned runs (unfinished: resume with `dathc sweep SWEEP.toml --out")
    assert f"{store}/sweep.toml" in head and "6 ok" in head
    status, said, err = _cli(["sweep", str(f), "--out", str(store), "--quiet"])
    assert status == 0 and "8 of 8 runs in" in said, err
    status, said, _ = _cli(["sweep", "summarize", str(store)])
    assert status == 0 and "8 of 8 planned runs:" in said and "(unfinished:" not in said
