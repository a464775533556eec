"""The paper's tables (Table 3 designs, Tables 2 and 4 loads) as SI values.

Read from ``data/paper.toml``, which keeps the values as printed in millimetres.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Any


@dataclass(frozen=True)
class PaperCase:
    """One row of Table 3: diameters [m] and lambda as printed [-]."""

    case: int
    d1: float
    d2: float
    d3: float
    d4: float
    lambda_printed: float


@lru_cache(maxsize=1)
def _data() -> dict[str, Any]:
    return tomllib.loads(resources.files("dathc").joinpath("data/paper.toml").read_text(encoding="utf-8"))


def cases() -> dict[int, PaperCase]:
    """Table 3's twelve designs keyed by case number."""
    out = {}
    for row in _data()["case"]:
        d1, d2, d3, d4 = (v * 1e-3 for v in row["d"])
        out[row["case"]] = PaperCase(row["case"], d1, d2, d3, d4, row["lambda_printed"])
    return out


def case(n: int) -> PaperCase:
    """Table 3's design ``n`` (1-12).

    Raises
    ------
    ValueError
        ``case: 13 is not a case of Table 3 (choose 1-12)``.
    """
    table = cases()
    if isinstance(n, bool) or not isinstance(n, int) or n not in table:
        raise ValueError(f"case: {n!r} is not a case of Table 3 (choose 1-12)")
    return table[n]


LOAD_NAMES = ("F1", "F2", "F3", "F4")


def canonical_load(name: str) -> str:
    """The canonical name of a Table 4 load: ``"f1"``, ``" F1 "`` -> ``"F1"``.

    Raises
    ------
    ValueError
        ``load: 'F9' is not a load of Table 4 (choose one of F1, F2, F3, F4)``.
    """
    canon = name.strip().upper() if isinstance(name, str) else None
    if canon not in LOAD_NAMES:
        shown = repr(name if not isinstance(name, str) or len(name) <= 20 else name[:20] + "...")
        raise ValueError(f"load: {shown} is not a load of Table 4 (choose one of {', '.join(LOAD_NAMES)})")
    return canon


def load_geometry(name: str) -> dict[str, float]:
    """Tables 2 and 4 for load ``name`` (case-insensitive: ``"f1"`` is ``"F1"``).

    Returns
    -------
    dict
        Hinge and CG coordinates [m] and weight ``G`` [N]; the canonical name is
        :func:`canonical_load`.
    """
    row = _data()["load"][canonical_load(name)]
    return {k: (float(v) if k == "G" else float(v) * 1e-3) for k, v in row.items()}


@dataclass(frozen=True)
class ThreeStageRig:
    """The three-stage verification rig (issue 9), not from the paper: chosen and documented here.

    The paper's beam and load F1 (Table 4) and pump (Table 1), with the barrel hinge moved from
    o1 = (800, -961) mm to o1 = (1200, -600) mm, so the hinge distance with the beam horizontal (the
    cylinder's closed length) falls from 1.598 m to 1.059 m while the stroke to the upright stop
    grows from 1.495 m to 1.845 m (stroke / closed length 1.74). With an assumed overhead of 0.25 m
    (eyes, pistons, glands), a stage is at most 1.059 - 0.25 = 0.81 m long, so two stages reach
    at most 1.62 m and cannot erect the beam; three reach 2.43 m.

    Attributes
    ----------
    diameters : tuple of float
        250/240/200/180/160/110 mm [m]: GB/T 2348 bores 250, 200, 160 and rods 180, 110 (240 is not in
        the rod series: a tube of that outer diameter is made to order); annuli C1 = 38.5,
        C2 = 59.7, C3 = 106.0 cm^2 grow inward, so the generalised condition holds.
    strokes : tuple of float
        0.65 m per stage [m], 1.95 m in all (0.1 m beyond the 1.845 m to the upright stop).
    masses : tuple of float
        Stage masses [kg]. Assumed: 100, 70, 60 (steel tubes of these sizes about 0.8 m long, the
        stage-3 rod solid, plus pistons and glands).
    x_o1, y_o1 : float
        The moved barrel hinge [m].
    load : str
        The Table 4 load whose beam the rig carries.
    breaks : tuple of (str, tuple of float)
        For each stage pair, a design that breaks only that pair's term [m]: 250/220/200/190/160/110
        (C1 = 110.7 > C2 = 30.6 cm^2, C2 < C3) and 250/240/200/160/140/125 (C2 = 113.1 > C3 = 31.2
        cm^2, C1 < C2).
    extend_time, t_end : float
        The command: extend at +100 % until ``extend_time``, then retract at -20 % until ``t_end``
        [s]. Chosen: 80 and 200 s; the paper's 50 s extend phase is too short for the 63 L the three
        stages take (the beam reaches the upright stop at about 57 s with the paper's 64 L/min pump)
        and the retraction at -20 % brings every stage home about 85 s later.
    """

    diameters: tuple[float, ...] = (0.250, 0.240, 0.200, 0.180, 0.160, 0.110)
    strokes: tuple[float, ...] = (0.65, 0.65, 0.65)
    masses: tuple[float, ...] = (100.0, 70.0, 60.0)
    x_o1: float = 1.2
    y_o1: float = -0.6
    load: str = "F1"
    extend_time: float = 80.0
    t_end: float = 200.0
    breaks: tuple[tuple[str, tuple[float, ...]], ...] = (
        ("1-2", (0.250, 0.220, 0.200, 0.190, 0.160, 0.110)),
        ("2-3", (0.250, 0.240, 0.200, 0.160, 0.140, 0.125)),
    )

    def beam_geometry(self) -> dict[str, float]:
        """Table 4's geometry of :attr:`load` with the moved barrel hinge [m], weight [N]."""
        return {**load_geometry(self.load), "x_o1": self.x_o1, "y_o1": self.y_o1}

    def command(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The PDCV command's points ``(times [s], values [-])``."""
        return (0.0, self.extend_time, self.extend_time, self.t_end), (1.0, 1.0, -0.2, -0.2)


THREE_STAGE = ThreeStageRig()
"""The three-stage verification rig."""
