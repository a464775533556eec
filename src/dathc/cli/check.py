"""``dathc check``: the overspeed-descent constraint for four diameters."""

from __future__ import annotations

import argparse
import json

from ..constraint import CheckResult, check
from ..units import parse_length

EXAMPLE = """examples:
  dathc check 220 180 140 125          millimetres unless a unit is given
  dathc check 0.22m 200mm 140 80 --json
  dathc check --paper                  the twelve designs of the paper's Table 3"""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "check",
        help="check four diameters against the constraint lambda < -1",
        description="Check a two-stage DATHC's diameters d1 > d2 > d3 > d4 against the overspeed-descent "
        "constraint lambda < -1 (Eq. 8). Numbers are millimetres unless a unit is given (220mm, 0.22m).",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("diameters", nargs="*", metavar="D", help="d1 d2 d3 d4 (mm by default)")
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units)")
    p.add_argument("--paper", action="store_true", help="check the twelve designs of the paper's Table 3")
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
    if args.paper:
        if args.diameters:
            raise ValueError("check: give either --paper or four diameters, not both")
        return _paper(args.json)
    if len(args.diameters) != 4:
        raise ValueError(f"check: expected four diameters d1 d2 d3 d4, got {len(args.diameters)}")
    d = [parse_length(text, field=name) for name, text in zip(("d1", "d2", "d3", "d4"), args.diameters, strict=True)]
    result = check(*d)
    print(json.dumps(result.to_dict(), indent=2) if args.json else _format(result))
    return 0


def _paper(as_json: bool) -> int:
    from ..tables import cases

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
