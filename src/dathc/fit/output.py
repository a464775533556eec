"""What a fit writes: ``fit.json`` and ``residuals.png`` in its folder, the fitted system file beside the input."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from dathc.fit.measured import Measured
from dathc.fit.solve import FitResult
from dathc.sweep.keys import Base

FILES = ("fit.json", "residuals.png")
"""The files of a fit's folder."""


def fitted_name(system: str | Path) -> Path:
    """The fitted system file's path: beside the input, ``rig.toml`` -> ``rig.fitted.toml``."""
    p = Path(system)
    return p.with_name(f"{p.stem}.fitted.toml")


def _num(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def result_json(res: FitResult, meas: Measured, system: str, fitted: str) -> dict[str, Any]:
    """The fit as JSON-ready data, SI (units named per value)."""
    params = []
    for i, p in enumerate(res.parameters):
        params.append(
            {
                "key": p.key,
                "unit": p.target.spec.si,
                "start": p.start,
                "low": p.low,
                "high": p.high,
                "value": float(res.values[i]),
                "stderr": _num(res.stderr[i]),
                "ci95": [_num(res.ci95[i, 0]), _num(res.ci95[i, 1])],
            }
        )
    corr = [[_num(v) for v in row] for row in np.asarray(res.correlation)]
    channels = [
        {
            "name": c.name,
            "unit": c.si_unit,
            "samples": int(c.t.size),
            "sigma": res.sigma[c.name],
            "rms": res.rms[c.name],
        }
        for c in meas.channels
    ]
    return {
        "system": system,
        "measured": meas.source,
        "fitted_system": fitted,
        "parameters": params,
        "correlation": corr,
        "channels": channels,
        "cost": res.cost,
        "runs": res.runs,
        "message": res.message,
        "warnings": list(res.warnings),
    }


def write_outputs(
    out: str | Path, system: str | Path, base: Base, meas: Measured, res: FitResult, *, force: bool = False
) -> Path:
    """Write the fit's folder and the fitted system file (checked before the fit by the caller with
    :func:`dathc.io.outputs.check_report_dir` and :func:`dathc.io.outputs.check_file`); returns the
    fitted file's path."""
    from dathc.io.config import build_system
    from dathc.io.config_write import resolved_toml
    from dathc.io.outputs import write_file
    from dathc.sweep.keys import apply_values

    fitted = fitted_name(system)
    loaded = build_system(
        apply_values(base, {p.target: float(v) for p, v in zip(res.parameters, res.values, strict=True)})
    )
    text = resolved_toml(
        loaded.system, loaded.settings, source=f"dathc fit of {Path(system).name} to {Path(meas.source).name}"
    )
    write_file(fitted, lambda tmp: tmp.write_text(text), force=force, option="fitted system file")
    folder = Path(out)
    data = result_json(res, meas, str(system), str(fitted))
    write_file(folder / "fit.json", lambda tmp: tmp.write_text(json.dumps(data, indent=1) + "\n"), force=force)
    from dathc.fit.figure import residual_figure

    fig = residual_figure(meas, res)
    write_file(folder / "residuals.png", lambda tmp: fig.savefig(tmp, format="png", dpi=110), force=force)
    return fitted
