"""Ctrl-C in ``dathc reproduce`` keeps the runs already finished and says the rest is missing."""

from __future__ import annotations

from pathlib import Path

import pytest

import dathc.paper
from dathc.cli.main import main


def test_interrupt_keeps_finished_runs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    real = dathc.paper.run
    calls = {"n": 0}

    def flaky(case_number: int, load: str, **kw):  # type: ignore[no-untyped-def]
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt  # the user presses Ctrl-C during the third run
        return real(case_number, load, t_end=1.0)

    monkeypatch.setattr(dathc.paper, "run", flaky)
    out = tmp_path / "study"
    rc = main(["reproduce", "--out", str(out), "--jobs", "1", "--cases", "1,8", "--loads", "F1,F2", "--quiet"])
    assert rc == 130
    csvs = sorted(p.name for p in out.glob("*.csv"))
    assert csvs == ["1-F1.csv", "1-F2.csv"]
    note = (out / "INTERRUPTED").read_text()
    assert "2 of 4 runs finished" in note and "8-F1" in note and "8-F2" in note
    assert not (out / "report.html").exists()
    assert not list(tmp_path.glob(".study.partial-*"))
