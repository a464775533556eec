"""Short names and legends of the screen's checks, and the lines that say what the N-stage tree held.

Plain text for ``dathc design``'s tables (:mod:`dathc.cli.design`): two stages keep the names they
have always had (``S4-S2``, ``tube``, ``t_wall``); N >= 3 stages number the per-stage checks
(``push3``, ``tube2``, ``t_wall2``) and name the constraint's smallest pair margin ``dC``.
"""

from __future__ import annotations

import re

from dathc.design.nscreen import TreeSpace

_SHORT = {
    "lambda": "lambda",
    "annulus": "S4-S2",
    "push1": "push1",
    "push2": "push2",
    "pull": "pull",
    "stroke": "stroke",
    "barrel": "barrel",
    "envelope": "env",
    "tube": "tube",
    "tube_wall": "t_wall",
    "buckling": "buckl",
    "erect_time": "t_up",
    "lower_time": "t_down",
}
_LEGEND = {
    "annulus": "annulus margin (S4 - S2 - min)/S4",
    "push1": "stage-1 thrust margin",
    "push2": "stage-2 thrust margin",
    "pull": "pulling-force margin",
    "stroke": "stroke margin",
    "barrel": "barrel hoop-stress margin",
    "envelope": "barrel outer-diameter margin",
    "tube": "stage-1 tube hoop-stress margin",
    "tube_wall": "stage-1 tube wall margin",
    "buckling": "buckling margin",
    "erect_time": "erecting-time margin",
    "lower_time": "lowering-time margin",
}
OBJECTIVE_HEADS = {
    "mass": ("mass\n[kg]", 1.0, "{:.1f}"),
    "outer_diameter": ("D\n[mm]", 1e3, "{:.1f}"),
    "erect_time": ("t_up\n[s]", 1.0, "{:.1f}"),
}
"""Objective -> table heading, factor from SI and format."""
OBJECTIVE_LEGEND = {
    "mass": "mass: estimated steel mass",
    "outer_diameter": "D: barrel outer diameter",
    "erect_time": "t_up: erecting time at the pump flow",
}
"""Objective -> what its heading means."""
_STAGE_SHORT = {"annulus": "dC", "closed_length": "closed"}
_STAGE_LEGEND = {
    "annulus": "smallest pair margin (C(k+1) - C(k) - min)/C(k+1)",
    "closed_length": "closed-length margin",
    "push": "stage-{k} thrust margin",
    "tube": "stage-{k} tube hoop-stress margin",
    "tube_wall": "stage-{k} tube wall margin",
}


def _split(name: str) -> tuple[str, str]:
    m = re.fullmatch(r"([a-z_]+?)(\d*)", name)
    return (m.group(1), m.group(2)) if m else (name, "")


def short(name: str, n_stages: int = 2) -> str:
    """The table heading of check ``name`` (``"buckl"``; for N >= 3 ``"t_wall2"``, ``"dC"``)."""
    if n_stages == 2 or name in ("lambda", "push1", "push2"):  # two stages: the paper's headings (S4-S2)
        return _SHORT.get(name, name)
    if name in _STAGE_SHORT:
        return _STAGE_SHORT[name]
    base, k = _split(name)
    return _SHORT.get(base, base) + k if k else _SHORT.get(name, name)


def legend(name: str, n_stages: int = 2) -> str | None:
    """What the short heading of check ``name`` means (None for lambda, which the legend names apart)."""
    if n_stages == 2:  # two stages: the paper's legends (S4 - S2, the stage-1 tube)
        return _LEGEND.get(name)
    if name in _STAGE_LEGEND:
        return _STAGE_LEGEND[name]
    base, k = _split(name)
    if k and base in _STAGE_LEGEND:
        return _STAGE_LEGEND[base].format(k=k)
    return _LEGEND.get(name)


def chain(n: int) -> str:
    """``"C1 < C2 < C3"``: the N-stage constraint (D11)."""
    return " < ".join(f"C{k}" for k in range(1, n + 1))


def rule(n: int, lambda_max: float = -1.0, margin_min: float = 0.0) -> str:
    """The constraint the tree keeps: ``"C1 < C2 < C3"``, with the requirements' margins where set."""
    text = chain(n)
    if margin_min > 0:
        text += f" by more than {margin_min * 1e4:g} cm^2"
    if lambda_max < -1.0:
        text += f" and lambda_k,k+1 < {lambda_max:g}"
    return text


def tree_line(space: TreeSpace, tube_min: float, kept: str | None = None) -> str:
    """What the candidate tree held, one sentence; ``kept`` is the constraint (default :func:`chain`)."""
    n = space.n_stages
    kept = kept or chain(n)
    walls = f"tube walls of at least {tube_min * 1e3:g} mm"
    if space.nestings == 0:
        return f"the standard series give no nesting of {2 * n} diameters with {walls}"
    held = f"the standard series give {space.nestings} nestings of {2 * n} diameters with {walls}"
    if space.relaxed:
        best = f"{space.best_score * 100:+.1f}%"
        return f"{held}; none meets {kept}: the best reaches a smallest relative pair margin of {best}"
    return f"{held}; {space.meeting} meet {kept}, the others were cut from the tree"
