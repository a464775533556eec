"""A sweep store keeps the one journal (dathc.io.journal) a study keeps: each part recorded with its size,
SHA-256 and runs; a part changed since dathc wrote it is refused by every reader and, on resume, has its runs
run again and is replaced; a part moved away is run again; a part whose record a kill cut off is read as it is."""

from __future__ import annotations

import contextlib
import io
import json
import shutil
from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from dathc.cli.main import main
from dathc.errors import OutputError
from dathc.io.journal import JOURNAL, REPLACED, file_digest
from dathc.sweep import load

SMALL = """method = "lhs"
samples = 4
seed = 5
[factors]
"beam.G" = { low = "40 kN", high = "80 kN" }
[scenario]
t_end = "2 s"
"""


def _cli(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(argv)
    return status, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def made(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A 4-run sweep in 2 parts of 2 runs (t_end 2 s), kept pristine: each test copies it."""
    d = tmp_path_factory.mktemp("journal")
    f = d / "sweep.toml"
    f.write_text(SMALL)
    status, _, err = _cli(["sweep", str(f), "--out", str(d / "store"), "--jobs", "1", "--batch", "2", "--quiet"])
    assert status == 0, err
    return f, d / "store"


@pytest.fixture()
def store(made: tuple[Path, Path], tmp_path: Path) -> Path:
    shutil.copytree(made[1], tmp_path / "store")
    return tmp_path / "store"


def _records(store: Path) -> list[dict[str, object]]:
    return [json.loads(line) for line in (store / JOURNAL).read_text().splitlines()]


def _parts(store: Path) -> list[Path]:
    return sorted((store / "results").glob("part-*.parquet"))


def _rows(store: Path) -> pd.DataFrame:
    return load(store).drop(columns=["wall_time"])


def _resume(made: tuple[Path, Path], store: Path) -> tuple[str, str]:
    status, said, err = _cli(["sweep", str(made[0]), "--out", str(store), "--jobs", "1", "--batch", "2"])
    assert status == 0, err
    return said, err


def test_each_part_is_recorded_with_its_digest_and_runs(made: tuple[Path, Path]) -> None:
    _, store = made
    records = _records(store)
    assert [r["file"] for r in records] == [f"results/{p.name}" for p in _parts(store)]
    for r in records:
        assert r["status"] == "ok" and r["key"] == Path(str(r["file"])).stem
        assert {"size": r["size"], "sha256": r["sha256"]} == file_digest(store / str(r["file"]))
    held = [s for r in records for s in r["samples"]]  # type: ignore[attr-defined]
    assert sorted(held) == [0, 1, 2, 3] == sorted(load(store)["sample"])


def test_a_changed_part_is_refused_then_run_again_and_replaced(made: tuple[Path, Path], store: Path) -> None:
    victim = _parts(store)[0]
    table = pq.read_table(victim)
    i = table.schema.get_field_index("peak_p1")
    pq.write_table(table.set_column(i, "peak_p1", pa.array([1.0] * table.num_rows)), victim)  # quietly wrong
    with pytest.raises(OutputError, match=rf"results/{victim.name}: .*\(changed since dathc wrote it\); run the same"):
        load(store)
    status, said, err = _cli(["sweep", "summarize", str(store)])
    assert status == 2 and said == "" and err.count("\n") == 1 and "changed since dathc wrote it" in err
    said, _ = _resume(made, store)
    warning = [ln for ln in said.splitlines() if ln.startswith("warning:")]
    assert (
        len(warning) == 1 and "1 finished part(s) whose file is missing or changed since dathc wrote it" in warning[0]
    )
    assert f"results/{victim.name}: " in warning[0] and "run again and rewritten" in warning[0]
    assert "2 of 4 runs had finished, 2 to run" in said
    assert not victim.exists() and len(_parts(store)) == 2  # replaced by the part of its runs run again
    kept = store / "changed" / victim.name  # the edited file itself is kept, out of the dataset, as it was
    assert pq.read_table(kept).column("peak_p1").to_pylist() == [1.0] * table.num_rows
    assert _records(store)[-1] == {"key": victim.stem, "status": REPLACED}  # after the new part's record
    pd.testing.assert_frame_equal(_rows(store), _rows(made[1]))
    said, _ = _resume(made, store)  # whole again: nothing to say, nothing to run
    assert "warning:" not in said and "resuming" not in said and len(_parts(store)) == 2


def test_a_part_moved_away_is_run_again(made: tuple[Path, Path], store: Path) -> None:
    victim = _parts(store)[1]
    victim.unlink()
    assert len(load(store)) == 2  # readers: an unfinished store, not a broken one
    said, _ = _resume(made, store)
    assert f"results/{victim.name}: missing" in said and "2 to run" in said
    assert _records(store)[-1] == {"key": victim.stem, "status": REPLACED}
    pd.testing.assert_frame_equal(_rows(store), _rows(made[1]))


def test_a_part_whose_record_a_kill_cut_off_is_read_as_it_is(made: tuple[Path, Path], store: Path) -> None:
    """Killed between a part's rename and its record, the record torn: nothing lost, nothing run twice."""
    lines = (store / JOURNAL).read_text().splitlines()
    (store / JOURNAL).write_text(lines[0] + "\n" + lines[1][: len(lines[1]) // 2])
    before = _parts(store)
    said, _ = _resume(made, store)
    assert "warning:" not in said and "resuming" not in said and _parts(store) == before
    pd.testing.assert_frame_equal(_rows(store), _rows(made[1]))
    _parts(store)[0].unlink()  # now one part to run again: its record starts a line of its own
    _resume(made, store)
    tail = (store / JOURNAL).read_text().splitlines()
    assert tail[1] == lines[1][: len(lines[1]) // 2] and json.loads(tail[2])["status"] == "ok"
    pd.testing.assert_frame_equal(_rows(store), _rows(made[1]))
