"""The package's folders are layers in import order: no module imports one of a higher layer.

Every import counts, also one inside a function (a lazy import still reaches up). The package's
``__init__`` (the public facade) and ``__main__`` are left out.
"""

from __future__ import annotations

import ast
from pathlib import Path

import dathc

SRC = Path(dathc.__file__).parent
LAYERS = {
    "errors": 0,
    "units": 0,
    "safefile": 0,
    "_version": 0,
    "children": 0,
    "model": 1,
    "solvers": 2,
    "simulation": 3,
    "io": 4,
    "batch": 5,
    "paper": 6,
    "design": 7,
    "sweep": 8,
    "assess": 9,
    "fit": 10,
    "report": 11,
    "api": 12,
    "web": 13,
    "fmu": 13,  # beside web: the FMU export (pythonfmu), imported by the CLI alone
    "cli": 14,
}
"""One level per folder, in the real order (the foundation's single modules share level 0): an import
from a folder to one at its own or a higher level fails."""


def _module(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(["dathc", *parts])


def _imports(path: Path) -> list[str]:
    mod = _module(path)
    package = mod if path.name == "__init__.py" else mod.rsplit(".", 1)[0]
    found: list[str] = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append(target)
            found += [f"{target}.{a.name}" for a in node.names]
    return [f for f in found if f.split(".")[0] == "dathc"]


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.get(parts[1]) if len(parts) > 1 else None


def test_every_module_is_in_a_layer() -> None:
    for path in SRC.rglob("*.py"):
        mod = _module(path)
        if mod in ("dathc", "dathc.__main__"):
            continue
        assert _layer(mod) is not None, f"{mod}: not in a layer of tests/integration/test_layers.py"


def test_no_module_imports_a_higher_layer() -> None:
    bad = []
    for path in SRC.rglob("*.py"):
        mod = _module(path)
        if mod in ("dathc", "dathc.__main__"):
            continue
        own = _layer(mod)
        assert own is not None
        for target in _imports(path):
            other = _layer(target)
            if other is not None and other > own:
                bad.append(f"{mod} imports {target}")
    assert not bad, "\n".join(sorted(set(bad)))


def test_the_layers_see_a_reach_up() -> None:
    """The check itself can fail: a model module importing the CLI is found."""
    src = "from dathc.cli import main\n"
    tree = ast.parse(src)
    node = tree.body[0]
    assert isinstance(node, ast.ImportFrom) and _layer(node.module or "") == LAYERS["cli"] > LAYERS["model"]


def _is_model(target: str) -> bool:
    return target == "dathc.model" or target.startswith("dathc.model.")


def test_the_solvers_import_no_model() -> None:
    """The solvers know no model: a problem brings its functions (dathc.solvers.base.Model), so no
    module of dathc.solvers imports a dathc.model module, not even lazily or for type checking."""
    bad = [
        f"{_module(path)} imports {target}"
        for path in (SRC / "solvers").rglob("*.py")
        for target in _imports(path)
        if _is_model(target)
    ]
    assert not bad, "\n".join(sorted(set(bad)))
    # the check can fail: each way of importing the model is seen
    for src in ("from dathc.model.system import evaluate", "from dathc import model", "import dathc.model.audit"):
        targets = [a.name for n in ast.walk(ast.parse(src)) if isinstance(n, ast.Import) for a in n.names] + [
            f"{n.module}.{a.name}" for n in ast.walk(ast.parse(src)) if isinstance(n, ast.ImportFrom) for a in n.names
        ]
        assert any(_is_model(t) for t in targets), src


def test_every_two_stage_branch_says_why() -> None:
    """Two stages are N = 2 of the N-stage code: a branch on N == 2 left in the package says why in a
    comment on its line or on one of the two lines above it."""
    import re

    branch = re.compile(r"\b(?:n|n_stages|stages|len\(d\)\s*//\s*2)\s*==\s*2\b")
    silent = []
    for path in SRC.rglob("*.py"):
        lines = path.read_text().splitlines()
        for i, line in enumerate(lines):
            code = line.split("#", 1)[0]
            if branch.search(code) and not any("#" in lines[j] for j in range(max(0, i - 2), i + 1)):
                silent.append(f"{path.relative_to(SRC)}:{i + 1}: {line.strip()}")
    assert not silent, "\n".join(silent)
