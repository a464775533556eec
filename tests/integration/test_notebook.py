"""docs/notebook.ipynb runs top to bottom: its code cells executed in order in one namespace, as a
kernel runs them (no Jupyter needed), in a fresh directory; then what it showed is checked. Marked
slow (``make test-slow``, .ci/run): it simulates four runs."""

from __future__ import annotations

import ast
import contextlib
import io
import json
from pathlib import Path
from typing import Any

import pytest

NOTEBOOK = Path(__file__).resolve().parents[2] / "docs" / "notebook.ipynb"


def _cells() -> list[dict[str, Any]]:
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    assert nb["nbformat"] == 4 and nb["metadata"]["kernelspec"]["language"] == "python"
    return list(nb["cells"])


def _run(source: str, ns: dict[str, Any]) -> Any:
    """Execute one cell; return the value of its last line when that is an expression (what Jupyter shows)."""
    tree = ast.parse(source)
    last = tree.body.pop() if tree.body and isinstance(tree.body[-1], ast.Expr) else None
    exec(compile(tree, "<cell>", "exec"), ns)  # noqa: S102 - the project's own notebook
    return None if last is None else eval(compile(ast.Expression(last.value), "<cell>", "eval"), ns)  # noqa: S307


@pytest.mark.slow  # four simulations and two envelopes: about 10 s (more on a busy machine)
def test_the_notebook_runs_from_file_to_verdict(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from matplotlib.figure import Figure

    monkeypatch.chdir(tmp_path)
    ns: dict[str, Any] = {"__name__": "__main__"}
    shown: list[Any] = []
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        for cell in _cells():
            if cell["cell_type"] == "code":
                assert cell["outputs"] == [] and cell["execution_count"] is None  # stored without outputs
                shown.append(_run("".join(cell["source"]), ns))
    printed = out.getvalue()
    assert (tmp_path / "rig.toml").is_file()
    rig, res, fast = ns["rig"], ns["res"], ns["fast"]
    assert rig.settings.t_end == 65.0 and res["t"][-1] == pytest.approx(65.0)  # the file's [solver]
    assert ns["c"].meets_constraint and ns["three"].meets_constraint and ns["three"].n_stages == 3
    assert 'd1: give a unit, for example "' in printed
    assert not res.summary["overspeed_descent"] and fast.summary["overspeed_descent"]
    assert ns["cheap"].get("cylinder.d3") == pytest.approx(0.11)
    assert ns["ax"].get_ylabel() == "velocity [mm/s]" and any(s is ns["fig"] for s in shown)
    assert any(isinstance(s, Figure) and "OVERSPEED DESCENT" in s.get_suptitle() for s in shown)
    assert ns["ds"]["v2"].attrs["units"] == "m/s"
    levels = {k: v.level for k, v in ns["verdicts"].items()}
    assert levels == {"rig": "safe by design", "cheap": "runs away"}
    assert "cheap: RUNS AWAY" in printed
