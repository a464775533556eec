"""What the API answers, as JSON-ready dictionaries (SI units; the page converts to mm, cm^2, kN, deg).

No physics: the check is :func:`dathc.model.nstage.check_stages` (the terms of every neighbouring
pair, for any N), with its paper's view for two stages (:attr:`~dathc.model.nstage.NStageResult.paper`:
lambda, S1-S4 and the reason ``dathc check`` prints); the load is
:func:`dathc.model.components.beam.load_force`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from dathc.model.components.beam import BeamParameters, load_force
from dathc.model.nstage import check_stages, diameter_names
from dathc.model.system import SystemParameters
from dathc.model.tables import cases
from dathc.web.inputs import Rig


def verdict_text(stages: int, meets: bool) -> str:
    """The verdict line of ``dathc check``: ``MEETS the constraint lambda < -1 (Eq. 8)``, or the
    N-stage form ``VIOLATES the 3-stage constraint C1 < C2 < C3 (...)``."""
    word = "MEETS" if meets else "VIOLATES"
    if stages == 2:  # the paper's words for its two stages, as `dathc check` prints them
        return f"{word} the constraint lambda < -1 (Eq. 8)"
    chain = " < ".join(f"C{k}" for k in range(1, stages + 1))
    return f"{word} the {stages}-stage constraint {chain} (lambda_k,k+1 < -1 for every term; docs/constraint.md)"


def check_payload(diameters: Sequence[float]) -> dict[str, Any]:
    """The answer of ``POST /api/check`` for validated diameters [m].

    Returns
    -------
    dict
        ``stages``, ``diameters`` [m], ``names``, ``meets_constraint``, ``verdict``, ``reason``,
        ``warnings``, ``bores`` and ``annuli`` [m^2] (B_k, C_k), ``terms`` (one per neighbouring pair:
        ``label``, ``margin`` C_(k+1) - C_k [m^2], ``lambda``, ``meets``, ``fails_under``); for two stages
        also ``lambda`` (Eq. 9), ``areas`` S1-S4 [m^2] and ``annulus_margin`` S4 - S2 [m^2].
    """
    nres = check_stages(list(diameters))
    n = nres.n_stages
    out: dict[str, Any] = {
        "stages": n,
        "diameters": list(nres.diameters),
        "names": list(diameter_names(n)),
        "meets_constraint": nres.meets_constraint,
        "verdict": verdict_text(n, nres.meets_constraint),
        "reason": nres.reason,
        "warnings": list(nres.warnings),
        "bores": list(nres.areas.bore),
        "annuli": list(nres.areas.annulus),
        "terms": [{"label": t.label, **t.to_dict()} for t in nres.terms],
        "units": {"diameters": "m", "bores, annuli, areas, margins": "m^2", "lambda": "1"},
    }
    if n == 2:  # the paper's lambda (Eq. 9) and S1-S4 exist only for two stages: its view of the same result
        r = nres.paper
        a = r.areas
        out.update(
            {
                "lambda": r.lam,
                "areas": {"S1": a.S1, "S2": a.S2, "S3": a.S3, "S4": a.S4},
                "annulus_margin": r.annulus_margin,
                "reason": r.reason,
            }
        )
    return out


def cases_payload() -> list[dict[str, Any]]:
    """Table 3's twelve designs: ``case``, ``diameters`` [m], ``lambda``, ``lambda_printed``, ``meets_constraint``."""
    out = []
    for n, c in cases().items():
        r = check_stages((c.d1, c.d2, c.d3, c.d4)).paper
        out.append(
            {
                "case": n,
                "diameters": [c.d1, c.d2, c.d3, c.d4],
                "lambda": r.lam,
                "lambda_printed": c.lambda_printed,
                "meets_constraint": r.meets_constraint,
            }
        )
    return out


def load_curve(beam: BeamParameters, points: int = 91) -> dict[str, list[float]]:
    """The cylinder load F against the beam angle, quasi-static (Eq. 31 with phi'' = 0; cf. Fig. 4).

    Returns
    -------
    dict
        ``phi`` [rad] from 0 to the upright stop and ``F`` [N], positive compressing the cylinder.
    """
    phi = np.linspace(0.0, beam.phi_max, points)
    force = load_force(phi, np.zeros_like(phi), beam)
    return {"phi": phi.tolist(), "F": np.asarray(force, dtype=float).tolist()}


def geometry(system: SystemParameters) -> dict[str, Any]:
    """What the page needs to draw the rig: the beam's hinges and centre of gravity [m] (beam
    horizontal), its upright stop [rad], the cylinder's diameters and strokes [m]."""
    b, cy = system.beam, system.cylinder
    return {
        "beam": {k: getattr(b, k) for k in ("x_o1", "y_o1", "x_o2", "y_o2", "x_g", "y_g")},
        "phi_max": b.phi_max,
        "diameters": list(cy.diameters),
        "strokes": list(cy.strokes),
    }


def rig_payload(rig: Rig) -> dict[str, Any]:
    """The answer of ``POST /api/rig``: what will be simulated, and the load against the beam angle."""
    return {
        "source": rig.source,
        "origin": rig.origin,
        "stages": rig.system.cylinder.n_stages,
        "load_holding": rig.system.holding,
        "t_end": rig.t_end,
        "dt_out": rig.settings.dt_out,
        "rtol": rig.settings.rtol,
        "samples": rig.samples,
        "geometry": geometry(rig.system),
        "load_curve": load_curve(rig.system.beam),
        "check": check_payload(rig.system.cylinder.diameters),
    }
