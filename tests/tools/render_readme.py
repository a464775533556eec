"""Re-render the README's console examples from real output (a maintainer's tool, not a test).

Runs every ``$ dathc ...`` command of README.md's console blocks in order in one fresh directory,
exactly as tests/integration/test_readme.py does, and rewrites each command's output lines where they
no longer match, unless the README elides lines there (a ``...`` line or a line ending in ``...``):
those are listed for a hand edit. Run from the project's root:

    .venv/bin/python tests/tools/render_readme.py
"""

from __future__ import annotations

import os
import shlex
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "tests" / "integration"))

from test_readme import README, _matches  # noqa: E402

from clitools import run_cli  # noqa: E402


def main() -> int:
    for name, value in {"COLUMNS": "100", "NO_COLOR": "1", "TERM": "dumb"}.items():
        os.environ[name] = value
    lines = README.read_text(encoding="utf-8").splitlines()
    out: list[str] = []
    manual: list[str] = []
    with tempfile.TemporaryDirectory() as d:
        work = Path(d)
        shutil.copytree(ROOT / "docs" / "examples", work / "docs" / "examples")
        i, in_console = 0, False
        while i < len(lines):
            line = lines[i]
            if line.startswith("```console"):
                in_console = True
            elif line.startswith("```"):
                in_console = False
            if not (in_console and line.startswith("$ ")):
                out.append(line)
                i += 1
                continue
            out.append(line)
            j = i + 1
            while j < len(lines) and not lines[j].startswith("$ ") and not lines[j].startswith("```"):
                j += 1
            expected = [x.rstrip() for x in lines[i + 1 : j]]
            cmd = line[2:].partition("  #")[0].strip()
            r = run_cli(*shlex.split(cmd)[1:], cwd=work)
            err = [x for x in r.stderr.splitlines() if "\u2501" not in x]
            actual = [x.rstrip() for x in [*r.stdout.splitlines(), *err]]
            if not expected or _matches(expected, actual):
                out += lines[i + 1 : j]
            elif any(x == "..." or x.endswith("...") for x in expected):
                manual.append(cmd)
                out += lines[i + 1 : j]
            else:
                out += actual
            i = j
    README.write_text("\n".join(out) + "\n", encoding="utf-8")
    for cmd in manual:
        print(f"edit by hand (elided lines): {cmd}")
    return 1 if manual else 0


if __name__ == "__main__":
    raise SystemExit(main())
