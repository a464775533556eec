"""``dathc check``: the overspeed-descent constraint for 2N diameters (N = 2..6 stages).

Four diameters give the paper's two-stage check (lambda, Eq. 9; output unchanged); six to twelve the
N-stage check of ``dathc.model.nstage`` (docs/constraint.md). No physics here: formatting only."""

from __future__ import annotations

import argparse
import json
from typing import TYPE_CHECKING, Any

from dathc.cli import exitcodes

if TYPE_CHECKING:  # the model (numpy) loads when a check runs, not for `dathc --help`
    from dathc.model.constraint import CheckResult
    from dathc.model.nstage import NStageResult

EXAMPLE = """examples:
  dathc check 220 180 140 125          millimetres unless a unit is given
  dathc check 0.22m 200mm 140 80 --json
  dathc check 250 240 200 185 150 120  three stages: barrel bore, then each stage's outer
                                       diameter and bore, the last rod (docs/constraint.md)
  dathc check --paper                  the twelve designs of the paper's Table 3
  dathc check --rig rig.toml           the rig's diameters, and the envelope criterion on that rig
  dathc check 200 180 125 90 --rig rig.toml   these diameters in that rig
--rig adds the envelope as evidence; `dathc assess` gives the verdict for a rig; --paper always answers 0.
""" + exitcodes.for_command("the constraint holds", "it fails")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "check",
        help="check a cylinder's diameters against the constraint lambda < -1",
        description="Check a two-stage DATHC's diameters d1 > d2 > d3 > d4 against the overspeed-descent "
        "constraint lambda < -1 (Eq. 8), or an N-stage one's 2N diameters d1 > ... > d2N (N = 2 to 6: "
        "barrel bore, then each stage's outer diameter and bore, the last stage's rod) against its "
        "generalisation C1 < C2 < ... < CN (every stage annulus smaller than the next inner one). "
        "Numbers are millimetres unless a unit is given (220mm, 0.22m).",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("diameters", nargs="*", metavar="D", help="d1 d2 d3 d4, or d1 .. d2N for N stages (mm by default)")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--paper", action="store_true", help="check the twelve designs of the paper's Table 3")
    p.add_argument(
        "--rig",
        type=str,
        default=None,
        metavar="SYSTEM.toml",
        help="also evaluate the envelope criterion on this rig (its diameters unless D are given)",
    )
    p.set_defaults(func=run)


def _format(r: CheckResult) -> str:
    a = r.areas
    lines = [
        f"d1 = {r.d1 * 1e3:g} mm, d2 = {r.d2 * 1e3:g} mm, d3 = {r.d3 * 1e3:g} mm, d4 = {r.d4 * 1e3:g} mm",
        f"S1 = {a.S1 * 1e4:8.2f} cm^2  (piston 1 ring, pi (d1^2 - d3^2)/4)",
        f"S2 = {a.S2 * 1e4:8.2f} cm^2  (stage-1 annulus, pi (d1^2 - d2^2)/4)",
        f"S3 = {a.S3 * 1e4:8.2f} cm^2  (piston 2, pi d3^2/4)",
        f"S4 = {a.S4 * 1e4:8.2f} cm^2  (stage-2 annulus, pi (d3^2 - d4^2)/4)",
        f"lambda = {r.lam:.2f}  (Eq. 9)",
        f"verdict: {'MEETS' if r.meets_constraint else 'VIOLATES'} the constraint lambda < -1 (Eq. 8)",
        f"reason: {r.reason}",
    ]
    lines += [f"warning: {w}" for w in r.warnings]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from dathc.model.nstage import STAGES_MAX, STAGES_MIN, check_stages, diameter_names
    from dathc.units import parse_length

    if args.paper:
        if args.diameters:
            raise ValueError("check: give either --paper or the diameters, not both")
        return _paper(args.json)
    rig = _rig(args.rig) if args.rig else None
    if rig is not None and not args.diameters:
        args.diameters = [f"{d * 1e3:g}" for d in rig.cylinder.diameters]
    count = len(args.diameters)
    if count % 2 or not 2 * STAGES_MIN <= count <= 2 * STAGES_MAX:
        raise ValueError(
            f"check: expected four diameters d1 d2 d3 d4, or 2N for N = {STAGES_MIN} to {STAGES_MAX} stages "
            f"(an even number from {2 * STAGES_MIN} to {2 * STAGES_MAX}), got {count}"
        )
    names = diameter_names(count // 2)
    d = [parse_length(text, field=name) for name, text in zip(names, args.diameters, strict=True)]
    if rig is not None:
        rig = _with_diameters(rig, d, args.rig)
    nres = check_stages(d)
    if nres.n_stages == 2:  # the paper's view of its two stages: S1-S4, lambda (Eq. 9), its wording
        result = nres.paper
        data, text = result.to_dict(), _format(result)
    else:
        data, text = nres.to_dict(), _format_stages(nres)
    meets = nres.meets_constraint
    if rig is not None:
        env = envelope_evidence(rig)
        data["envelope"] = env
        text = _insert_envelope(text, env, args.rig)
    print(json.dumps(data, indent=2) if args.json else text)
    return 0 if meets else 1


def _rig(path: str) -> Any:
    """The system of the rig file."""
    from dathc.io.config import load_system

    return load_system(path)[0]


def _with_diameters(rig: Any, d: list[float], path: str) -> Any:
    """The rig with the diameters checked (its own when none were given)."""
    from dataclasses import replace

    if len(d) != len(rig.cylinder.diameters):
        raise ValueError(
            f"check: {path} has {rig.cylinder.n_stages} stages; give {len(rig.cylinder.diameters)} diameters or none"
        )
    return replace(rig, cylinder=replace(rig.cylinder, diameters=tuple(d)))


def envelope_evidence(rig: Any) -> dict[str, Any]:
    """The envelope's verdict, margin [N] and where, for the JSON and the text line."""
    from dathc.model.envelope import envelope

    env = envelope(rig)
    w = env.worst.get("retract")
    where = None if w is None else {"phi": w.phi, "seated": w.seated, "seat": w.seat, "p1": w.p1, "p2": w.p2}
    return {"cannot_float": env.cannot_float, "margin": None if w is None else w.margin, "where": where}


def _insert_envelope(text: str, env: dict[str, Any], path: str) -> str:
    """The envelope line, after lambda (or after the terms for N stages)."""
    import math

    w = env["where"]
    if w is None:
        line = f"envelope on {path}: no seated stage to judge"
    else:
        state = "cannot float" if env["cannot_float"] else "CAN FLOAT"
        line = (
            f"envelope on {path}: {state}, smallest contact force of the retraction {env['margin'] / 1e3:+.1f} kN "
            f"at {math.degrees(w['phi']):.1f} deg (stage {w['seated']} on its {w['seat']} seat; "
            "docs/constraint.md section 11)"
        )
    lines = text.split("\n")
    at = next(i for i, ln in enumerate(lines) if ln.startswith("verdict:"))
    return "\n".join([*lines[:at], line, *lines[at:]])


def _format_stages(r: NStageResult) -> str:
    from dathc.model.nstage import diameter_names

    n = r.n_stages
    a = r.areas
    names = diameter_names(n)
    lines = [
        f"{n} stages: "
        + ", ".join(f"{name} = {value * 1e3:g} mm" for name, value in zip(names, r.diameters, strict=True))
    ]
    for k in range(1, n + 1):
        bore, od = f"d{2 * k - 1}", f"d{2 * k}"
        lines.append(
            f"stage {k}: B{k} = {a.bore[k - 1] * 1e4:8.2f} cm^2 (bore, pi {bore}^2/4)   "
            f"C{k} = {a.annulus[k - 1] * 1e4:8.2f} cm^2 (annulus, pi ({bore}^2 - {od}^2)/4)"
        )
    for t in r.terms:
        k, j = t.outer, t.inner
        seat = f"rod-side pressure can move stage {k} outward against the retract command"
        state = {
            None: "meets",
            "compression": f"FAILS under compression (a load pushing the cylinder in): {seat}",
            "tension": f"FAILS under tension (a load pulling the cylinder out): {seat}",
        }.get(t.fails_under, f"FAILS at zero load: {seat}")
        lines.append(
            f"term {t.label}: C{j} - C{k} = {t.margin * 1e4:+8.2f} cm^2, lambda_{k}{j} = {t.lam:5.2f} "
            f"(Eq. 9 on d{2 * k - 1}-d{2 * k + 2})  {state}"
        )
    chain = " < ".join(f"C{k}" for k in range(1, n + 1))
    lines.append(
        f"verdict: {'MEETS' if r.meets_constraint else 'VIOLATES'} the {n}-stage constraint {chain} "
        f"(lambda_k,k+1 < -1 for every term; docs/constraint.md)"
    )
    lines.append(f"reason: {r.reason}")
    lines += [f"warning: {w}" for w in r.warnings]
    return "\n".join(lines)


def _paper(as_json: bool) -> int:
    from dathc.model.constraint import check
    from dathc.model.tables import cases

    rows = []
    for n, c in cases().items():
        r = check(c.d1, c.d2, c.d3, c.d4)
        rows.append((n, r, c.lambda_printed))
    if as_json:
        print(json.dumps([dict(case=n, lambda_printed=lp, **r.to_dict()) for n, r, lp in rows], indent=2))
        return 0
    from rich.console import Console
    from rich.table import Table

    t = Table(title="Table 3 designs against the constraint lambda < -1 (Eq. 8)")
    for col in ("case", "d1", "d2", "d3", "d4 [mm]", "lambda", "printed", "S4 - S2 [cm^2]", "verdict"):
        t.add_column(col, justify="right")
    for n, r, lp in rows:
        t.add_row(
            str(n),
            f"{r.d1 * 1e3:g}",
            f"{r.d2 * 1e3:g}",
            f"{r.d3 * 1e3:g}",
            f"{r.d4 * 1e3:g}",
            f"{r.lam:.2f}",
            f"{lp:.2f}",
            f"{r.annulus_margin * 1e4:+.1f}",
            "meets" if r.meets_constraint else "[bold red]violates[/]",
        )
    Console(width=120).print(t)
    for n, r, _ in rows:
        for w in r.warnings:
            print(f"case {n}: warning: {w}")
    return 0
