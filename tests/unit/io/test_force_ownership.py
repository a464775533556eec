"""``--force`` replaces only a file dathc wrote, never an input of the same command (issue 18, data loss).

dathc's mark on a single output file is its entry in the registry ``.dathc-files.json`` of its
directory (:mod:`dathc.safefile`). One test per class of single-file output: plot figures, design
tables, sweep reports, files written by ``init``, the proof's directory and report. Each checks that
a file of the user's survives ``--force`` byte for byte, that an output naming an input is refused
with or without ``--force``, and that a file dathc wrote is still replaced with ``--force``.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from dathc.cli.main import main
from dathc.safefile import REGISTRY, owned

SMALL_SWEEP = """method = "lhs"
samples = 3
seed = 11
[factors]
"beam.G" = { low = "40 kN", high = "80 kN" }
"cylinder.d4" = { low = "80 mm", high = "125 mm" }
[scenario]
t_end = "60 s"
"""


def _error(capsys: pytest.CaptureFixture[str]) -> str:
    err = capsys.readouterr().err
    assert err.startswith("dathc: error: ") and err.count("\n") == 1, err
    return err


def _refused(argv: list[str], capsys: pytest.CaptureFixture[str], *fragments: str) -> str:
    assert main(argv) == 2
    err = _error(capsys)
    for f in fragments:
        assert f in err, err
    return err


def _tree(d: Path) -> dict[str, bytes]:
    return {str(p.relative_to(d)): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    d = tmp_path_factory.mktemp("run") / "run"
    assert main(["simulate", "--case", "8", "--load", "F1", "--t-end", "4", "--out", str(d)]) == 0
    return d


def test_plot_force_replaces_only_its_own_figure(
    run_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    for name in ("mine.svg", "mine.png", "mine.pdf"):
        mine = tmp_path / name
        mine.write_bytes(b"the user's own figure")
        for extra in ([], ["--force"]):
            _refused(["plot", str(run_dir), "--out", str(mine), *extra], capsys, "not a file dathc wrote", name)
        assert mine.read_bytes() == b"the user's own figure"
    fig = tmp_path / "fig.svg"
    assert main(["plot", str(run_dir), "--out", str(fig)]) == 0 and owned(fig)
    _refused(["plot", str(run_dir), "--out", str(fig)], capsys, "add --force")
    first = fig.read_bytes()
    fig.write_bytes(b"x" + first[1:])  # dathc's figure, changed since: no longer dathc's
    _refused(["plot", str(run_dir), "--out", str(fig), "--force"], capsys, "changed since")
    fig.write_bytes(first)  # as dathc wrote it: replaced
    assert main(["plot", str(run_dir), "--out", str(fig), "--force"]) == 0 and owned(fig)
    assert fig.read_bytes().startswith(b"<?xml") and not list(tmp_path.glob(".*.tmp-*"))


def test_design_force_replaces_only_its_own_table_and_never_its_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    req = tmp_path / "req.toml"
    assert main(["init", "--design", str(req)]) == 0
    mine = tmp_path / "mine.csv"
    mine.write_text("a,b\n1,2\n")
    _refused(["design", str(req), "--out", str(mine), "--force"], capsys, "not a file dathc wrote")
    assert mine.read_text() == "a,b\n1,2\n"
    # the requirements file itself, whatever its name says: refused with or without --force
    csv_req = tmp_path / "req.csv"
    csv_req.write_bytes(req.read_bytes())
    for extra in ([], ["--force"]):
        _refused(["design", str(csv_req), "--out", str(csv_req), *extra], capsys, "is the input file")
    assert csv_req.read_bytes() == req.read_bytes()
    table = tmp_path / "all.parquet"  # every candidate: written far faster than as CSV (the rules are the same)
    assert main(["design", str(req), "--out", str(table), "--top", "1"]) == 0 and owned(table)
    capsys.readouterr()
    _refused(["design", str(table), "--out", str(table), "--force"], capsys, "is the input file")  # dathc's, but read
    _refused(["design", str(req), "--out", str(table), "--top", "1"], capsys, "add --force")
    before = table.stat().st_mtime_ns
    assert main(["design", str(req), "--out", str(table), "--top", "1", "--force"]) == 0  # its own: replaced
    assert owned(table) and table.stat().st_mtime_ns >= before
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == [REGISTRY, "all.parquet", "mine.csv", "req.csv", "req.toml"]


def test_summarize_report_folder_is_dathcs_or_refused(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "sweep.toml").write_text(SMALL_SWEEP)
    store = tmp_path / "store"
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(store), "--jobs", "1", "--quiet"]) == 0
    base = ["sweep", "summarize", str(store), "--report"]
    # a hand-written report.html, and a folder holding user files: refused with or without --force
    mydir = tmp_path / "mydir"
    mydir.mkdir()
    (mydir / "report.html").write_text("<p>my own report</p>")
    notes = tmp_path / "notes"
    notes.mkdir()
    (notes / "notes.txt").write_text("mine")
    for d in (mydir, notes):
        before = _tree(d)
        for extra in ([], ["--force"]):
            _refused([*base, str(d), *extra], capsys, "dathc did not write", str(d))
        assert _tree(d) == before
    capsys.readouterr()
    rep = tmp_path / "rep"
    assert main([*base, str(rep)]) == 0 and owned(rep / "report.html")
    assert sorted(p.name for p in rep.iterdir()) == [REGISTRY, "report.html"]
    _refused([*base, str(rep)], capsys, "previous dathc report; add --force")
    assert main([*base, str(rep), "--force"]) == 0 and owned(rep / "report.html")  # its own: replaced
    (rep / "extra.txt").write_text("mine")  # now the folder holds a file of the user's
    _refused([*base, str(rep), "--force"], capsys, "extra.txt")
    assert (rep / "extra.txt").read_text() == "mine"


def test_init_force_replaces_only_its_own_unchanged_file_and_never_its_input(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rig = tmp_path / "rig.toml"
    assert main(["init", str(rig)]) == 0 and owned(rig)
    capsys.readouterr()
    text = rig.read_text()
    # the rig is dathc's file, but the input of this command: never turned into an uncertainty file
    for extra in ([], ["--force"]):
        _refused(["init", "--uncertainty", str(rig), "--rig", str(rig), *extra], capsys, "is the input file")
    assert rig.read_text() == text
    assert main(["init", str(rig), "--force"]) == 0 and rig.read_text() == text  # unchanged and dathc's: replaced
    rig.write_text(text + "# my edit\n")  # edited by the user: no longer dathc's
    for option in ([str(rig)], ["--design", str(rig)], ["--sweep", str(rig)], ["--uncertainty", str(rig)]):
        _refused(["init", *option, "--force"], capsys, "not a file dathc wrote")
    assert rig.read_text() == text + "# my edit\n"
    mine = tmp_path / "u.toml"
    mine.write_text("# my uncertainty\n")
    _refused(["init", "--uncertainty", str(mine), "--force"], capsys, "not a file dathc wrote")
    assert mine.read_text() == "# my uncertainty\n"
    # a file of the registry's name that is not dathc's registry is never written over
    other = tmp_path / "other"
    other.mkdir()
    (other / REGISTRY).write_text("my notes\n")
    _refused(["init", str(other / "rig.toml")], capsys, "not dathc's registry")
    assert sorted(p.name for p in other.iterdir()) == [REGISTRY] and (other / REGISTRY).read_text() == "my notes\n"


def test_proof_checks_its_directory_and_size_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import dathc.assess.proof as proof
    from dathc.errors import OutputError
    from dathc.report.proof_report import write_proof_report
    from prooftools import tiny_proof_frame

    def no_work(*args: object, **kwargs: object) -> None:
        raise AssertionError("computed before the output place was checked")

    monkeypatch.setattr(proof, "draw_designs", no_work)
    monkeypatch.setattr(proof, "finished_or_run", no_work)
    argv = ["assess", "--designs", "2", "--holdout-designs", "0", "--three-designs", "0", "--proof"]
    user = tmp_path / "user"
    user.mkdir()
    (user / "thesis.tex").write_text("mine")
    _refused([*argv, str(user)], capsys, "dathc did not write", "thesis.tex")
    (user / "thesis.tex").unlink()
    (user / "main").mkdir()
    (user / "main" / "proof-sweep.toml").write_text("# mine\n")  # a sample's name, not dathc's file
    _refused([*argv, str(user)], capsys, "main/proof-sweep.toml")
    assert sorted(p.name for p in user.rglob("*")) == ["main", "proof-sweep.toml"]
    (tmp_path / "afile").write_text("mine")
    _refused([*argv, str(tmp_path / "afile")], capsys, "is an existing file")
    # sizes past the budget: one line with the estimate, before any work
    big = ["assess", "--proof", str(tmp_path / "new"), "--designs", "1000000000"]
    err = _refused(big, capsys, "--designs", "4,000,000,000 runs", "at most 100,000")
    assert "TB" in err and not (tmp_path / "new").exists()
    _refused([*big[:3], "--three-designs", "200000"], capsys, "--three-designs")
    _refused([*big[:3], "--seed", "-1"], capsys, "--seed: -1 must be 0 or more")
    # the report: dathc's own pages are replaced, a page changed since is refused
    rep = tmp_path / "rep"
    paths = write_proof_report(rep, [("s", tiny_proof_frame())])
    assert all(owned(p) for p in paths.values())
    assert proof.check_proof_dir(rep) == rep.resolve()
    write_proof_report(rep, [("s", tiny_proof_frame())])
    paths["md"].write_text(paths["md"].read_text() + "my note\n")
    with pytest.raises(OutputError, match="proof.md"):
        proof.check_proof_dir(rep)
    with pytest.raises(OutputError, match="not written by dathc assess --proof"):
        write_proof_report(rep, [("s", tiny_proof_frame())])
    assert paths["md"].read_text().endswith("my note\n")


def test_a_file_that_appears_while_the_command_runs_is_kept(tmp_path: Path) -> None:
    from dathc.errors import OutputError
    from dathc.safefile import check_file, write_file

    out = check_file(tmp_path / "a.csv")

    def write(tmp: Path) -> None:
        out.write_text("the user's, made meanwhile")  # between the check and the rename
        tmp.write_text("dathc's")

    with pytest.raises(OutputError, match="appeared or changed while this command ran"):
        write_file(out, write, force=True)
    assert out.read_text() == "the user's, made meanwhile" and sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]
