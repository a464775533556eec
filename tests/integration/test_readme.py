"""The README's examples are real: every ```console block is run, in order, in one fresh directory,
and its output must match what the README shows; every ```pycon block runs as a doctest.

In a console block, ``$ dathc ...`` lines are commands and the lines after them their output (stdout
and stderr together). A line ``...`` stands for any number of lines; a line ending in ``...`` matches
any line that starts with the rest. A command shown without output must succeed; one that shows
``dathc: error:`` must exit 2; one whose comment says ``# exits N`` must exit N.
"""

from __future__ import annotations

import doctest
import re
import shlex
import shutil
from pathlib import Path

import pytest

from clitools import run_cli

README = Path(__file__).resolve().parents[2] / "README.md"
BLOCK = re.compile(r"^```(console|pycon)\n(.*?)^```", re.S | re.M)
# simulate's progress bar: shown once a run has taken a second, so on a busy machine only; never in the README


def _blocks(kind: str) -> list[str]:
    return [m.group(2) for m in BLOCK.finditer(README.read_text(encoding="utf-8")) if m.group(1) == kind]


def _commands(block: str) -> list[tuple[str, list[str], int | None]]:
    out: list[tuple[str, list[str], int | None]] = []
    for line in block.splitlines():
        if line.startswith("$ "):
            cmd, _, comment = line[2:].partition("  #")
            status = re.search(r"\bexits (\d+)", comment)
            out.append((cmd.strip(), [], int(status.group(1)) if status else None))
        elif out:
            out[-1][1].append(line.rstrip())
    return out


def _matches(expected: list[str], actual: list[str]) -> bool:
    if not expected:
        return not actual
    head, rest = expected[0], expected[1:]
    if head == "...":
        return any(_matches(rest, actual[i:]) for i in range(len(actual) + 1))
    if not actual:
        return False
    ok = actual[0].startswith(head[:-3]) if head.endswith("...") else actual[0] == head
    return ok and _matches(rest, actual[1:])


def test_readme_has_examples() -> None:
    assert len(_blocks("console")) >= 4 and _blocks("pycon")


def test_console_examples_are_real_output(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    for name, value in {"COLUMNS": "100", "NO_COLOR": "1", "TERM": "dumb"}.items():
        monkeypatch.setenv(name, value)
    shutil.copytree(README.parent / "docs" / "examples", tmp_path / "docs" / "examples")  # the files the examples name
    for block in _blocks("console"):
        for cmd, expected, status in _commands(block):
            argv = shlex.split(cmd)
            assert argv[0] == "dathc", cmd
            r = run_cli(*argv[1:], cwd=tmp_path)  # in process: the same main() as the installed command
            # a progress bar shows where a run takes over a second (a loaded machine): not part of the example
            err = [line for line in r.stderr.splitlines() if "\u2501" not in line]
            actual = [line.rstrip() for line in [*r.stdout.splitlines(), *err]]
            wants_error = any(line.startswith("dathc: error:") for line in expected)
            want = status if status is not None else (2 if wants_error else 0)
            assert r.returncode == want, f"{cmd}\n{r.stdout}{r.stderr}"
            shown, got = "\n".join(expected), "\n".join(actual)
            assert _matches(expected, actual) if expected else True, (
                f"README output of `{cmd}` is stale.\nREADME:\n{shown}\nactual:\n{got}"
            )


@pytest.mark.parametrize("index", range(len(_blocks("pycon"))))
def test_python_examples_are_real_output(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, index: int) -> None:
    monkeypatch.chdir(tmp_path)
    test = doctest.DocTestParser().get_doctest(_blocks("pycon")[index], {}, f"README pycon {index}", str(README), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0
