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
