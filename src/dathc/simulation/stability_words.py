"""The stability of a run in words (``dathc simulate``, ``explain``, ``assess`` and the report).

Reads the summary's stability fields only (``stability``, ``oscillations``, ``fixes``:
:mod:`dathc.simulation.stability`, :mod:`dathc.simulation.oscillation`,
:mod:`dathc.simulation.stability_fix`); no physics. Display units: Hz, mm/s, deg.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any


def stability_lines(summary: Mapping[str, Any]) -> list[str]:
    """The run's stability in words, one line per phase (the summary's ``oscillations`` and
    ``stability``, :mod:`dathc.simulation.stability`, :mod:`dathc.simulation.oscillation`).

    A phase with a sustained oscillation: ``raising self-excited at 4.8 Hz, +-49 mm/s, between 17 and
    46 deg (12.5-31.5 s): the rod-side counterbalance valve meters a resistive load`` ("self-excited"
    when the linearisation has a negative damping ratio over those angles, else "oscillating");
    otherwise ``raising stable against oscillation: least damping ratio 0.011 (3.9 Hz at 39 deg)``
    (oscillation only: a runaway lowering is the overspeed verdict's), or, with a negative damping
    ratio the run shows no sustained oscillation of, that a mode grows there. Empty for a summary
    without the stability fields (an older dathc's).
    """
    lines: list[str] = []
    points = list(summary.get("stability") or [])
    oscillations = list(summary.get("oscillations") or [])
    for phase in ("raising", "lowering"):
        mine = [p for p in points if p.get("phase") == phase]
        found = [o for o in oscillations if o.get("phase") == phase]
        for o in found:
            lo, hi = sorted((math.degrees(o["phi_start"]), math.degrees(o["phi_end"])))
            inside = [
                p
                for p in mine
                if min(o["phi_start"], o["phi_end"]) - 0.03 <= p["phi"] <= max(o["phi_start"], o["phi_end"]) + 0.03
            ]
            excited = any(p["damping"] < 0.0 for p in inside)
            text = (
                f"{phase} {'self-excited' if excited else 'oscillating'} at {o['frequency']:.1f} Hz, "
                f"+-{o['amplitude'] * 1e3:.0f} mm/s, between {lo:.0f} and {hi:.0f} deg "
                f"({o['t_start']:.1f}-{o['t_end']:.1f} s)"
            )
            if inside:
                worst = min(inside, key=lambda p: p["damping"])
                text += f", damping ratio down to {worst['damping']:+.3f}"
            lines.append(text + (f": {o['cause']}" if o.get("cause") else ""))
        if found and phase == "raising":
            lines += _fix_lines(summary)
        if found or not mine:
            continue
        worst = min(mine, key=lambda p: p["damping"])
        where = f"{worst['frequency']:.1f} Hz at {math.degrees(worst['phi']):.0f} deg"
        if worst["damping"] >= 0.0:
            lines.append(f"{phase} stable against oscillation: least damping ratio {worst['damping']:.3f} ({where})")
        else:
            lines.append(
                f"{phase}: a mode grows (damping ratio {worst['damping']:+.3f}, {where}), "
                "but the run shows no sustained oscillation"
            )
    return lines


def _fix_lines(summary: Mapping[str, Any]) -> list[str]:
    """The changes ``dathc simulate --suggest-fix`` tried (the summary's ``fixes``), in words."""
    fixes = list(summary.get("fixes") or [])
    if not fixes:
        return []
    same = "overspeed descent" if summary.get("overspeed_descent") else "no overspeed descent"
    out = []
    for f in fixes:
        if f["suggested"]:
            out.append(
                f"fix, verified by a run: {f['change']}: no raising oscillation, lowering verdict unchanged ({same})"
            )
        elif f["amplitude"] > 0.0:
            out.append(
                f"tried, not suggested: {f['change']}: the raising still oscillates, +-{f['amplitude'] * 1e3:.0f} mm/s"
            )
        else:
            out.append(f"tried, not suggested: {f['change']}: it changes the lowering verdict")
    out.append("a load-side restrictor is not in the model: no run can verify it, so it is not suggested")
    return out
