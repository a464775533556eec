"""The envelope rule of the design screen: ``[constraint] overspeed = "envelope"``.

With the default ``overspeed = "constraint"`` a design must meet lambda < lambda_max and the annulus
margin (the paper's constraint). With ``"envelope"`` those two are shown but no longer required;
instead the **float** check asks the envelope criterion (docs/constraint.md §11) on the rig the
requirements describe (:func:`dathc.design.verify.rig`): no stage may leave its seat at any angle of
the retraction. It admits designs the constraint rejects but that are safe on this rig; ``--verify``
simulates them. The criterion takes about 20 ms a design, so it is evaluated only for the candidates
that pass every other check; the rest show NaN ("not evaluated") and fail on another check anyway.
Two stages only.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from dathc.design.margins import CheckSpec, passes

if TYPE_CHECKING:
    from dathc.design.requirements import Requirements
    from dathc.design.screening import Screen

FLOAT = CheckSpec(
    "float",
    "overspeed",
    "envelope criterion on the requirements' rig: smallest contact force of the retraction > 0 "
    "(docs/constraint.md section 11); margin T_min / largest load",
    strict=True,
)
ADVISORY = ("lambda", "annulus")
"""The constraint's checks, shown but not required under the envelope rule."""


def with_envelope(req: Requirements, s: Screen) -> Screen:
    """The screen under the envelope rule: the constraint's checks dropped, the float check added."""
    from dathc.design.verify import rig
    from dathc.model.envelope import envelope

    checks = tuple(c for c in s.checks if c.name not in ADVISORY) + (FLOAT,)
    cols = dict(s.columns)
    ok = np.ones(len(s), dtype=bool)
    for c in checks[:-1]:
        ok &= passes(c, cols[f"margin_{c.name}"])
    force = np.full(len(s), np.nan)
    for i in np.flatnonzero(ok):
        d = (float(cols[k][i]) for k in ("d1", "d2", "d3", "d4"))
        force[i] = envelope(rig(req, *d)).margin
    scale = max(s.load.push_max, s.load.pull_max, 1.0)
    cols["float_force"] = force
    cols["margin_float"] = force / scale
    return replace(s, columns=cols, checks=checks)
