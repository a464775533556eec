"""``dathc design``: the standard-diameter cylinders that meet a requirements file, best first."""

from __future__ import annotations

import argparse
import json
import math
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dathc.units import parse_length

_SHORT = {
    "lambda": "lambda",
    "annulus": "S4-S2",
    "push1": "push1",
    "push2": "push2",
    "pull": "pull",
    "stroke": "stroke",
    "barrel": "barrel",
    "envelope": "env",
    "tube": "tube",
    "tube_wall": "t_wall",
    "buckling": "buckl",
    "erect_time": "t_up",
    "lower_time": "t_down",
}
_LEGEND = {
    "annulus": "annulus margin (S4 - S2 - min)/S4",
    "push1": "stage-1 thrust margin",
    "push2": "stage-2 thrust margin",
    "pull": "pulling-force margin",
    "stroke": "stroke margin",
    "barrel": "barrel hoop-stress margin",
    "envelope": "barrel outer-diameter margin",
    "tube": "stage-1 tube hoop-stress margin",
    "tube_wall": "stage-1 tube wall margin",
    "buckling": "buckling margin",
    "erect_time": "erecting-time margin",
    "lower_time": "lowering-time margin",
}
_OBJ_FMT = {
    "mass": ("mass\n[kg]", 1.0, "{:.1f}"),
    "outer_diameter": ("D\n[mm]", 1e3, "{:.1f}"),
    "erect_time": ("t_up\n[s]", 1.0, "{:.1f}"),
}
_OBJ_LEGEND = {
    "mass": "mass: estimated steel mass",
    "outer_diameter": "D: barrel outer diameter",
    "erect_time": "t_up: erecting time at the pump flow",
}
VERIFY_WALL_TIME = 120.0
"""Wall-time budget of each --verify run [s] (a run of the paper's rig takes about 0.05 s)."""

DESCRIPTION = """\
Screen every nesting of GB/T 2348 diameters d1 > d2 > d3 > d4 against the
requirements (overspeed constraint, force, stroke, walls, buckling, times) and
rank the feasible designs. The table shows lambda (Eq. 9) and the smallest
margin of each design; --wide shows every margin. Margins are the fraction to
spare (+25% = 25% to spare, negative: fails)."""

EPILOG = """\
examples:
  dathc design req.toml --top 5                  the 5 best feasible designs
  dathc design req.toml --top 5 --wide           the same with every margin
  dathc design req.toml --why 220 180 140 125    which checks one design passes
  dathc design req.toml --verify 3               simulate the top 3 on the rig
  dathc design req.toml --out all.csv            every candidate, every margin
  (write req.toml with: dathc init --design req.toml)

exit status: 0 feasible designs found, 1 no feasible design, 2 bad input."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from dathc.design import OBJECTIVES

    p = sub.add_parser(
        "design",
        help="find the standard-diameter cylinders that meet a requirements file, best first",
        description=DESCRIPTION,
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("requirements", metavar="REQUIREMENTS.toml", help="requirements file (dathc init --design PATH)")
    p.add_argument("--objective", choices=sorted(OBJECTIVES), help="rank by this (default: objective.rank_by)")
    p.add_argument("--top", metavar="K", help="how many designs to show (default: objective.top)")
    p.add_argument("--wide", action="store_true", help="show every margin (a table wider than 80 columns)")
    p.add_argument("--why", nargs=4, metavar=("D1", "D2", "D3", "D4"), help="explain one design (mm by default)")
    p.add_argument("--json", action="store_true", help="print JSON (SI units) instead of tables")
    p.add_argument("--out", metavar="PATH", help="write every candidate with every margin to PATH (.csv or .parquet)")
    p.add_argument("--force", action="store_true", help="replace an existing --out file")
    p.add_argument(
        "--verify",
        metavar="K",
        help="simulate the top K designs with the full model on the requirements' rig, in parallel",
    )
    p.set_defaults(func=run)


def _positive_int(text: str | None, option: str) -> int | None:
    if text is None:
        return None
    try:
        v = int(text)
    except ValueError:
        raise ValueError(f"design: {option} must be a whole number, got {text!r}") from None
    if v < 1:
        raise ValueError(f"design: {option} must be at least 1, got {v}")
    return v


def _margin(name: str, m: float) -> str:
    if not math.isfinite(m):
        return "-"
    return f"{m:+.2f}" if name == "lambda" else f"{m * 100:+.0f}%"


def _fails(v: Any, lambda_max: float) -> str:
    def one(c: Any) -> str:
        if c.name == "lambda":
            return f"lambda {v.metrics['lambda']:+.2f} (needs < {lambda_max:g})"
        return f"{c.name} {_margin(c.name, c.margin)}"

    return ", ".join(one(c) for c in v.failed)


def _least(v: Any) -> str:
    """The smallest margin of the fractional checks (lambda is shown as itself)."""
    margins = [c for c in v.checks if c.name != "lambda" and math.isfinite(c.margin)]
    if not margins:
        return "-"
    c = min(margins, key=lambda c: c.margin)
    return f"{_SHORT.get(c.name, c.name)} {_margin(c.name, c.margin)}"


def _legend(names: list[str], objective: str, lambda_max: float, wide: bool, show_fails: bool) -> str:
    parts = [_OBJ_LEGEND[objective], f"lambda: structural parameter (Eq. 9), must be < {lambda_max:g}"]
    if wide:
        parts += [f"{_SHORT.get(n, n)}: {_LEGEND[n]}" for n in names if n in _LEGEND]
    elif show_fails:
        parts.append("fails: the checks it fails, with their margins")
    else:
        parts.append("least margin: the check with the smallest margin")
    text = "; ".join(parts) + ". Margins are the fraction to spare (+25% = 25% to spare; red: fails)"
    if not wide:
        text += "; --wide shows every margin"
    return textwrap.fill(text + ".", width=100 if wide else 80)


def _table(
    title: str, verdicts: list[Any], objective: str, lambda_max: float, show_fails: bool, wide: bool = False
) -> None:
    """The ranked designs: diameters, objective, lambda itself and the margins (fits 80 columns
    unless ``wide``), then a legend naming every short column."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from dathc.design import OBJECTIVES

    head, scale, fmt = _OBJ_FMT[objective]
    print(title)
    t = Table()
    for col in ("#", "d1\n[mm]", "d2\n[mm]", "d3\n[mm]", "d4\n[mm]", head, "lambda\n[-]"):
        t.add_column(escape(col), justify="right")
    names = [c.name for c in verdicts[0].checks] if verdicts else []
    margins = [n for n in names if n != "lambda"] if wide else []
    for n in margins:
        t.add_column(_SHORT.get(n, n), justify="right")
    if show_fails:
        t.add_column("fails", justify="left")
    elif not wide:
        t.add_column("least\nmargin", justify="right")
    for k, v in enumerate(verdicts, 1):
        row = [str(k)] + [f"{d * 1e3:g}" for d in (v.d1, v.d2, v.d3, v.d4)]
        row.append(fmt.format(v.metrics[OBJECTIVES[objective]] * scale))
        lam = next(c for c in v.checks if c.name == "lambda")
        cell = f"{v.metrics['lambda']:+.2f}"
        row.append(cell if lam.passed else f"[bold red]{cell}[/]")
        for c in v.checks:
            if c.name in margins:
                cell = _margin(c.name, c.margin)
                row.append(cell if c.passed else f"[bold red]{cell}[/]")
        if show_fails:
            row.append(_fails(v, lambda_max))
        elif not wide:
            row.append(_least(v))
        t.add_row(*row)
    console = Console(width=200) if wide else Console(width=80)
    console.print(t)
    print(_legend(names, objective, lambda_max, wide, show_fails))


def _write_table(path: Path, frame: Any) -> None:
    """Every candidate to ``path`` (.csv or .parquet), through a temporary file."""
    from dathc.io.outputs import atomic_write

    if path.suffix.lower() == ".csv":
        atomic_write(path, lambda p: frame.to_csv(p, index=False))
    else:
        atomic_write(path, lambda p: frame.to_parquet(p, index=False))


def _why(req: Any, texts: list[str], as_json: bool) -> int:
    from dathc.design import why

    d = [parse_length(t, field=n) for n, t in zip(("d1", "d2", "d3", "d4"), texts, strict=True)]
    v = why(req, *d)
    if as_json:
        print(json.dumps(v.to_dict(), indent=2))
        return 0
    print(f"d1 = {v.d1 * 1e3:g} mm, d2 = {v.d2 * 1e3:g} mm, d3 = {v.d3 * 1e3:g} mm, d4 = {v.d4 * 1e3:g} mm")
    for c in v.checks:
        state = "pass" if c.passed else "FAIL"
        by = "" if c.passed else f" (fails by {_margin(c.name, -c.margin).lstrip('+')})"
        print(f"  {state}  {c.concern:9s} {c.name:11s} margin {_margin(c.name, c.margin):>7s}{by}: {c.detail}")
    if v.feasible:
        print("verdict: FEASIBLE, passes every check")
    else:
        print(f"verdict: NOT FEASIBLE, fails {len(v.failed)} check(s): {', '.join(c.name for c in v.failed)}")
    for w in v.warnings:
        print(f"warning: {w}")
    return 0


def run(args: argparse.Namespace) -> int:
    from dathc.design import load_requirements

    top = _positive_int(args.top, "--top")
    k_verify = _positive_int(args.verify, "--verify")
    if args.why and (args.verify or args.out):
        raise ValueError("design: --why explains one design; use it without --verify and --out")
    table_path = None
    if args.out:  # refused before any work: an existing file is replaced only with --force
        from dathc.io.outputs import check_file

        table_path = check_file(args.out, force=args.force, suffixes=(".csv", ".parquet"))
    req = load_requirements(args.requirements)
    if args.why:
        return _why(req, args.why, args.json)
    objective = args.objective or req.objective.rank_by
    found = _search(req, objective, top or req.objective.top, k_verify, table_path)
    if args.json:
        _print_json(req, objective, found)
    else:
        _print_tables(req, objective, found, args.wide)
        if args.out:
            print(f"wrote {len(found.screen)} candidates to {args.out}")
    return 0 if found.best else 1


@dataclass
class _Found:
    """What a design search found: the screen of every candidate, the best ``top`` feasible designs
    (or, when none is feasible, the ``top`` closest), and their simulations (None without --verify)."""

    screen: Any
    best: list[Any]
    closest: list[Any]
    checked: list[Any] | None


def _search(req: Any, objective: str, top: int, k_verify: int | None, table_path: Path | None) -> _Found:
    """Screen every standard design, write them all to ``table_path`` if given, rank them by
    ``objective`` and simulate the first ``k_verify`` of those shown."""
    from dathc.design import screen
    from dathc.design.verify import verify

    s = screen(req)
    if table_path is not None:
        _write_table(table_path, s.to_frame())
    ranked = s.ranked(objective)
    best = [s.verdict(int(i)) for i in ranked[:top]]
    closest = [] if best else [s.verdict(int(i)) for i in s.closest(top)]
    checked = None
    if k_verify is not None:
        targets = best[:k_verify] if best else closest[:k_verify]
        checked = verify(targets, req, max_wall_time=VERIFY_WALL_TIME)
    return _Found(s, best, closest, checked)


def _print_json(req: Any, objective: str, found: _Found) -> None:
    """The search as JSON (SI units)."""
    from dathc.design.verify import describe

    s = found.screen
    out: dict[str, Any] = {
        "objective": objective,
        "candidates": len(s),
        "feasible": int(s.feasible.sum()),
        "top": [v.to_dict() for v in found.best],
    }
    if not found.best:
        out["message"] = "no feasible design"
        out["closest"] = [v.to_dict() for v in found.closest]
    if found.checked is not None:
        out["verify_rig"] = describe(req)
        out["verify"] = [c.to_dict() for c in found.checked]
    print(json.dumps(out, indent=2))


def _print_tables(req: Any, objective: str, found: _Found, wide: bool) -> None:
    """The search as tables: the best designs (or the closest and what they fail), then the simulations."""
    from dathc.design.verify import describe

    s = found.screen
    lambda_max = req.constraint.lambda_max
    if found.best:
        n_ok = int(s.feasible.sum())
        _table(
            f"{n_ok} of {len(s)} standard designs pass every check; best {len(found.best)} by {objective}",
            found.best,
            objective,
            lambda_max,
            show_fails=False,
            wide=wide,
        )
    else:
        print(f"no feasible design: none of the {len(s)} standard designs passes every check")
        _table(
            "closest designs and the checks they fail",
            found.closest,
            objective,
            lambda_max,
            show_fails=True,
            wide=wide,
        )
    if found.checked is not None:
        print()
        print(textwrap.fill(describe(req), width=80))
        _verify_table(found.checked)


def _verify_table(rows: list[Any]) -> None:
    """Screen against simulation, one row per design (80 columns), then each run's reason and warnings."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    def yn(v: bool | None) -> str:
        return "-" if v is None else ("yes" if v else "no")

    def simulated(r: Any) -> str:
        if r.error:
            return "run failed"
        if not r.erected:
            return "not erected"
        return "OVERSPEED" if r.overspeed_descent else "ok"

    print("screen versus full simulation")
    t = Table()
    for col in ("design [mm]", "screen", "lambda\n< max", "simulated", "max angle\n[deg]", "agrees"):
        t.add_column(escape(col), justify="right")
    notes: list[str] = []
    for r in rows:
        name = "/".join(f"{d * 1e3:g}" for d in (r.d1, r.d2, r.d3, r.d4))
        t.add_row(
            name,
            "feasible" if r.screen_feasible else "infeasible",
            yn(r.screen_constraint),
            simulated(r),
            "-" if r.max_angle_deg is None else f"{r.max_angle_deg:.1f}",
            yn(r.agrees),
        )
        if r.error:
            notes.append(f"{name}: {r.error}")
        if r.reason:
            notes.append(f"{name}: not erected: {r.reason}")
        notes += [f"{name}: warning: {w}" for w in r.warnings]
    Console(width=80).print(t)
    for n in notes:
        print(textwrap.fill(n, width=80, subsequent_indent="    "))
