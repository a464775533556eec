"""What a check of the design screen is and how its margin reads (shared by two and N stages).

A margin is dimensionless: "capacity / demand - 1" for the relative checks (+0.25: 25 % to spare),
``inf`` where there is no demand; a check passes when its margin is >= 0 (round-off tolerated), or
> 0 for the strict inequalities of the overspeed constraint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class CheckSpec:
    """One check of the screen: its name (``margin_<name>`` in the table), concern and rule."""

    name: str
    concern: str
    rule: str
    strict: bool = False


def ratio_margin(capacity: ArrayLike, demand: ArrayLike) -> FloatArray:
    """``capacity / demand - 1`` [-], ``inf`` where the demand is zero or negative (nothing to carry)."""
    cap = np.asarray(capacity, dtype=float)
    dem = np.asarray(demand, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        m = cap / dem - 1.0
    return np.asarray(np.where(dem > 0, m, np.inf), dtype=float)


def passes(spec: CheckSpec, margin: ArrayLike) -> NDArray[np.bool_]:
    """Whether ``margin`` passes ``spec``: ``> 0`` when strict, else ``>= -1e-12`` (a tube wall of
    exactly ``tube_min`` passes)."""
    m = np.asarray(margin, dtype=float)
    return np.asarray(m > 0 if spec.strict else m >= -1e-12, dtype=bool)
