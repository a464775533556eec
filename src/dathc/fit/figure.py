"""The fit's figure: each channel measured and fitted against time, and its residuals below."""

from __future__ import annotations

from typing import Any

import numpy as np

from dathc.fit.measured import Measured
from dathc.fit.solve import FitResult


def residual_figure(meas: Measured, res: FitResult) -> Any:
    """A matplotlib Figure (no backend selected, no pyplot state): two rows per channel, the
    measurement with the fitted model, and the residual (model - measurement), in the file's units."""
    from matplotlib.figure import Figure

    from dathc.simulation.result import columns
    from dathc.units import parse_quantity

    words = {name: text for name, _, text in columns(6)}  # a superset of every rig's columns
    n = len(meas.channels)
    fig = Figure(figsize=(8.0, 2.6 * n), layout="constrained")
    axes = fig.subplots(2 * n, 1, sharex=True, squeeze=False)[:, 0]
    for k, (c, model) in enumerate(zip(meas.channels, res.model, strict=True)):
        factor = parse_quantity(f"1 {c.unit}", _dimension(c.si_unit), c.si_unit, c.name)
        top, bottom = axes[2 * k], axes[2 * k + 1]
        top.plot(c.t, c.y / factor, ".", ms=2, color="0.4", label="measured")
        top.plot(c.t, model / factor, "-", lw=1.2, color="C0", label="fitted model")
        top.set_ylabel(f"{c.name} [{c.unit}]")
        top.set_title(words.get(c.name, c.name), fontsize="small", loc="left")
        top.legend(loc="best", fontsize="small")
        bottom.plot(c.t, (model - c.y) / factor, ".", ms=2, color="C3")
        bottom.axhline(0.0, color="0.6", lw=0.8)
        bottom.set_ylabel(f"residual [{c.unit}]")
    axes[-1].set_xlabel("time [s]")
    text = ", ".join(
        f"{p.key} = {v:.4g} {p.target.spec.si}" for p, v in zip(res.parameters, np.asarray(res.values), strict=True)
    )
    fig.suptitle(f"fit: {text}", fontsize="small")
    return fig


def _dimension(si_unit: str) -> str:
    from dathc.fit.measured import DIMENSION

    return DIMENSION[si_unit]
