"""Design synthesis (issues 5 and 9): the cylinders of 2 to 6 stages that work for an erecting system, best first.

``load_requirements`` reads a requirements TOML file (``stages = N``, default 2), ``screen`` checks
every nesting of standard diameters at once (for N >= 3 those the candidate tree keeps), ``why``
explains one design. See ``docs/design.md``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from dathc.design.objectives import OBJECTIVES

if TYPE_CHECKING:
    from pathlib import Path

    from dathc.design.requirements import Requirements, load_requirements, requirements_from_dict
    from dathc.design.screening import CHECKS, CheckOutcome, DesignVerdict, Screen, candidates, screen, why

_LAZY = {
    **dict.fromkeys(("Requirements", "load_requirements", "requirements_from_dict"), "requirements"),
    **dict.fromkeys(("CHECKS", "CheckOutcome", "DesignVerdict", "Screen", "candidates", "screen", "why"), "screening"),
}


def __getattr__(name: str) -> Any:
    """The package's names, their modules loaded on first use (so a command's start stays light)."""
    if name in _LAZY:
        from importlib import import_module

        value = getattr(import_module(f"{__name__}.{_LAZY[name]}"), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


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


def example_requirements_text(name: str = "req.toml", stages: int = 2) -> str:
    """The commented example requirements file for the paper's rig (load F1, 21 MPa).

    Parameters
    ----------
    name : str
        The file's name, for the "Run:" lines of its header (quoted for the shell where needed).
    stages : int
        2 (default): the paper's rig, ``data/design_example.toml``; 3 to 6: the three-stage rig
        (:data:`dathc.model.tables.THREE_STAGE`) with ``stages`` stages (:mod:`dathc.design.examples`).

    Raises
    ------
    ValueError
        When ``stages`` is not a whole number from 2 to 6.
    """
    import shlex
    from importlib import resources

    from dathc.design.examples import stage_example_text
    from dathc.io.tomlfile import one_line
    from dathc.model.nstage import STAGES_MAX, STAGES_MIN

    if isinstance(stages, bool) or not isinstance(stages, int) or not STAGES_MIN <= stages <= STAGES_MAX:
        raise ValueError(f"stages: expected a whole number from {STAGES_MIN} to {STAGES_MAX}, got {stages!r}")
    if stages == 2:  # the paper's rig, shipped as a file; N >= 3 from the three-stage rig
        text = resources.files("dathc").joinpath("data/design_example.toml").read_text(encoding="utf-8")
    else:
        text = stage_example_text(stages)
    return text.replace("dathc design design_example.toml", f"dathc design {one_line(shlex.quote(name))}")


def write_example_requirements(path: str | Path, overwrite: bool = False, stages: int = 2) -> Path:
    """Write the example requirements file to ``path`` (for ``dathc init --design PATH``).

    ``stages``: as :func:`example_requirements_text`.

    Raises
    ------
    FileExistsError
        When ``path`` exists and ``overwrite`` is false.
    """
    from pathlib import Path

    p = Path(path)
    if p.exists() and not overwrite:
        raise FileExistsError(f"{p}: already exists (not overwritten)")
    from dathc.io.outputs import atomic_write

    text = example_requirements_text(p.name, stages)
    atomic_write(p, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    return p
