"""The evidence of an assessment in words with numbers (display units), for the CLI and the report."""

from __future__ import annotations

import math
import re

from dathc.assess.verdict import Assessment
from dathc.model.envelope import Margin
from dathc.simulation.stability_words import stability_lines
from dathc.simulation.summary import RunSummary


def _deg(rad: float) -> str:
    return f"{math.degrees(rad):.1f} deg"


def constraint_line(a: Assessment) -> str:
    """lambda and the annulus margin(s)."""
    c = a.constraint
    if c.lam is not None:
        state = "holds" if c.meets else "fails"
        m = c.margins[0] * 1e4
        tail = "" if c.meets else ": the diameters alone can let a load run away"
        return f"lambda = {c.lam:.2f} (Eq. 9): the constraint lambda < -1 {state}; S4 - S2 = {m:+.1f} cm^2{tail}"
    terms = ", ".join(f"C{k + 2} - C{k + 1} = {m * 1e4:+.1f} cm^2" for k, m in enumerate(c.margins))
    return f"the {len(c.margins) + 1}-stage constraint {'holds' if c.meets else 'fails'}: {terms}"


def _where(m: Margin) -> str:
    return (
        f"at {_deg(m.phi)} (stage {m.seated} on its {m.seat} seat in stage {m.seated - 1}, "
        f"load {m.load / 1e3:+.0f} kN, "
        f"p1 {m.p1 / 1e6:.1f} MPa, p2 {m.p2 / 1e6:.1f} MPa)"
    )


def envelope_lines(a: Assessment) -> list[str]:
    """The envelope's verdict, where its margin is smallest, the start sequence and the extension."""
    env = a.envelope
    r = env.worst.get("retract")
    if r is None:
        return ["no seated stage to judge (one stage, or no angle the cylinder can reach)"]
    verdict = "cannot float" if env.cannot_float else "CAN FLOAT"
    lines = [f"{verdict}: smallest contact force of the retraction {r.margin / 1e3:+.1f} kN {_where(r)}"]
    thr = a.thresholds
    order = sorted(range(len(thr)), key=lambda k: -thr[k])
    first = order[0] + 1
    shown = ", ".join(f"stage {k + 1} below {thr[k] / 1e6:.2f} MPa" for k in order)
    nominal = first == len(thr)
    seq = "the innermost first, as intended" if nominal else "an outer stage first: the inner ride extended"
    lines.append(f"retraction starts with stage {first} ({seq}); cap pressure to start: {shown}")
    e = env.worst.get("extend")
    if e is not None:
        lines.append(
            f"extension: smallest contact force {e.margin / 1e3:+.1f} kN {_where(e)}"
            + ("" if e.margin > 0 else ": the stages may extend out of sequence")
        )
    return lines


def simulation_line(a: Assessment) -> str:
    """The nominal run: headline, speeds and which stage moved against the command."""
    from dathc.simulation.verdict import headline

    s = RunSummary.from_dict(a.nominal)
    parts = [headline(s)]
    peak, steady = s.peak_retraction_speed, s.steady_retraction_speed
    parts.append(f"peak retraction {peak * 1e3:.0f} mm/s, steady {steady * 1e3:.1f} mm/s")
    dist = s.reversal_distances
    if dist:
        k = max(range(len(dist)), key=lambda i: dist[i])
        stage = s.reversal_stage
        who = f"stage {stage}" if stage else f"stage {k + 1} (within tolerance)"
        parts.append(f"{who} moved {max(dist) * 1e3:.1f} mm against the command")
    return "; ".join(parts)


def monte_carlo_line(a: Assessment) -> str | None:
    """The Monte Carlo's count with its interval, the keys drawn and the envelope over the samples."""
    m = a.monte_carlo
    if m is None:
        return None
    warned = "".join(f"; warning: {w}" for w in m.warnings)
    if not m.erected:
        return f"{m.samples} runs drawn, none erected the beam ({m.rejected} refused, {m.failed} failed){warned}"
    keys = ", ".join(dict.fromkeys(re.sub(r"\[\d+\]$", "", k) for k in m.factors))
    text = (
        f"{m.faults} of {m.erected} erected runs ran away (95 % interval {100 * m.low:.1f}-{100 * m.high:.1f} %) "
        f"over {keys}"
    )
    if math.isfinite(m.min_margin):
        text += f"; smallest envelope margin over the samples {m.min_margin / 1e3:+.1f} kN"
    skipped = m.samples - m.erected
    if skipped:
        text += (
            f"; {skipped} of {m.samples} runs did not count "
            f"({m.rejected} refused, {m.failed} failed, the rest not erected)"
        )
    return text + warned


def evidence(a: Assessment) -> list[tuple[str, str]]:
    """``(label, line)`` pairs of the evidence, in the order the CLI prints them."""
    out = [("constraint", constraint_line(a))]
    out += [("envelope" if i == 0 else "", line) for i, line in enumerate(envelope_lines(a))]
    out.append(("simulation", simulation_line(a)))
    out += [("stability" if i == 0 else "", line) for i, line in enumerate(stability_lines(a.nominal))]
    mc = monte_carlo_line(a)
    if mc is not None:
        out.append(("monte carlo", mc))
    return out


def disagreement(a: Assessment) -> str | None:
    """Why the constraint and the simulation disagree on a run, in one sentence; None when they agree
    (or the run never erected, so it has no descent to judge)."""
    s = RunSummary.from_dict(a.nominal)
    if not s.erected:
        return None
    fault = s.overspeed_descent
    if a.constraint.meets != fault:
        return None
    r = a.envelope.worst.get("retract")
    where = "" if r is None else f" {_where(r)}"
    if a.constraint.meets:
        return (
            f"the constraint holds, yet the simulation runs away; the envelope's margin is "
            f"{a.envelope.margin / 1e3:+.1f} kN{where}"
        )
    thr = a.thresholds
    first = max(range(len(thr)), key=lambda k: thr[k]) + 1
    return (
        f"{constraint_line(a)}; yet no overspeed descent: on this rig stage {first} starts first at the top "
        f"and every seat holds through the retraction (envelope margin {a.envelope.margin / 1e3:+.1f} kN{where})"
    )
