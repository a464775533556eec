"""Design synthesis (issue 5): the cylinders that work for an erecting system, best first.

``load_requirements`` reads a requirements TOML file, ``screen`` checks every nesting of standard
diameters at once, ``why`` explains one design. See ``docs/design.md``.
"""

from __future__ import annotations

import shlex
from importlib import resources
from pathlib import Path

from dathc.design.requirements import Requirements, load_requirements, requirements_from_dict
from dathc.design.screen import CHECKS, OBJECTIVES, CheckOutcome, DesignVerdict, Screen, candidates, screen, why
from dathc.io.outputs import atomic_write

__all__ = [
    "CHECKS",
    "OBJECTIVES",
    "CheckOutcome",
    "DesignVerdict",
    "Requirements",
    "Screen",
    "candidates",
    "example_requirements_text",
    "load_requirements",
    "requirements_from_dict",
    "screen",
    "why",
    "write_example_requirements",
]


def example_requirements_text(name: str = "req.toml") -> str:
    """The commented example requirements file for the paper's rig (load F1, 21 MPa).

    Parameters
    ----------
    name : str
        The file's name, for the "Run:" lines of its header (quoted for the shell where needed).
    """
    from dathc.io.tomlfile import one_line

    text = resources.files("dathc").joinpath("data/design_example.toml").read_text(encoding="utf-8")
    return text.replace("dathc design design_example.toml", f"dathc design {one_line(shlex.quote(name))}")


def write_example_requirements(path: str | Path, overwrite: bool = False) -> Path:
    """Write the example requirements file to ``path`` (for ``dathc init --design PATH``).

    Raises
    ------
    FileExistsError
        When ``path`` exists and ``overwrite`` is false.
    """
    p = Path(path)
    if p.exists() and not overwrite:
        raise FileExistsError(f"{p}: already exists (not overwritten)")
    text = example_requirements_text(p.name)
    atomic_write(p, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    return p
