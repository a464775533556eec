"""``dathc design``: the standard-diameter cylinders that meet a requirements file, best first.

Two stages (the default) print as they always have; a file with ``stages = N`` (3 to 6) gets the
N-stage screen (:mod:`dathc.design.nscreen`): the table shows the 2N diameters as one column and the
smallest pair margin of the constraint C1 < ... < CN in place of lambda; ``--json`` holds every
value in SI units, with the stage ranges and what the candidate tree held.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from dathc.cli import exitcodes
from dathc.units import parse_length


def _lb() -> Any:
    """The design labels, imported on first use: ``dathc --help`` and every other command start
    without loading the design package (numba, pint)."""
    from dathc.design import labels

    return labels


VERIFY_WALL_TIME = 120.0
"""Wall-time budget of each --verify run [s] (a run of the paper's rig takes about 0.05 s)."""

DESCRIPTION = """\
Screen every nesting of GB/T 2348 diameters d1 > d2 > d3 > d4 against the
requirements (overspeed constraint, force, stroke, walls, buckling, times) and
rank the feasible designs. The table shows lambda (Eq. 9) and the smallest
margin of each design; --wide shows every margin. Margins are the fraction to
spare (+25% = 25% to spare, negative: fails). With stages = N (3 to 6) in the
file: nestings d1 > ... > d2N that meet C1 < ... < CN, every check per stage.

Overspeed rule ([constraint] overspeed in the file, two stages):
  "constraint" (default)  lambda < lambda_max and S4 - S2 > annulus_margin_min
  "envelope"  the envelope criterion on the requirements' rig with its margin
              band (docs/constraint.md 11.7): a design in the band is marginal,
              simulated on that rig and listed as feasible only if the
              simulation passes."""

EPILOG = """\
examples:
  dathc design req.toml --top 5                  the 5 best feasible designs
  dathc design req.toml --top 5 --wide           the same with every margin
  dathc design req.toml --why 220 180 140 125    which checks one design passes
  dathc design req.toml --verify 3               simulate the top 3 on the rig
  dathc design req.toml --out all.csv            every candidate, every margin
  dathc design req3.toml --why 250 220 200 160 140 63   a 3-stage design (stages = 3)
  (write req.toml with: dathc init --design req.toml)

""" + exitcodes.for_command(
    "feasible designs found",
    "no feasible design (with --why: the design fails a check), or --verify shows a listed design failing "
    "its simulation (a warning line names it)",
)


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from dathc.design.objectives import OBJECTIVES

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
    p.add_argument(
        "--why", nargs="+", metavar="D", help="explain one design: its 2N diameters d1 .. d2N (mm by default)"
    )
    p.add_argument("--json", action="store_true", help="print JSON (SI units) instead of tables")
    p.add_argument("--out", metavar="PATH", help="write every candidate with every margin to PATH (.csv or .parquet)")
    p.add_argument("--force", action="store_true", help="replace an --out file that dathc wrote")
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
    return f"{_lb().short(c.name, v.n_stages)} {_margin(c.name, c.margin)}"


def _legend(names: list[str], objective: str, req: Any, wide: bool, show_fails: bool) -> str:
    n, lambda_max = req.n_stages, req.constraint.lambda_max
    parts = [_lb().OBJECTIVE_LEGEND[objective]]
    if n == 2 and req.constraint.overspeed == "envelope":  # the paper's lambda and the envelope: two stages
        parts.append(
            "lambda: structural parameter (Eq. 9), shown only: the envelope rule decides (float check, with "
            "its margin band; a marginal design is listed only if its simulation passes)"
        )
    elif n == 2:  # the paper's lambda (Eq. 9) exists only for two stages
        parts.append(f"lambda: structural parameter (Eq. 9), must be < {lambda_max:g}")
    else:
        parts += [
            f"design: d1/d2/.../d{2 * n}, barrel bore to stage-{n} rod",
            f"pair margin: the smallest C(k+1) - C(k), must be > 0 for the constraint {_lb().chain(n)} "
            "(docs/constraint.md)",
        ]
    if wide:
        lb = _lb()
        parts += [f"{lb.short(m, n)}: {lb.legend(m, n)}" for m in names if lb.legend(m, n)]
    elif show_fails:
        parts.append("fails: the checks it fails, with their margins")
    else:
        parts.append("least margin: the check with the smallest margin")
    text = "; ".join(parts) + ". Margins are the fraction to spare (+25% = 25% to spare; red: fails)"
    if not wide:
        text += "; --wide shows every margin"
    return textwrap.fill(text + ".", width=100 if wide else 80)


def _pair_cell(v: Any) -> str:
    """The smallest pair margin ``C(k+1) - C(k)`` of an N-stage design [cm^2], red when it fails."""
    n = v.n_stages
    k = min(range(1, n), key=lambda j: v.metrics[f"dC_{j}{j + 1}"])
    cell = f"C{k + 1}-C{k} {v.metrics[f'dC_{k}{k + 1}'] * 1e4:+.1f}"
    ok = next(c for c in v.checks if c.name == "annulus").passed
    return cell if ok else f"[bold red]{cell}[/]"


def _lead(v: Any) -> list[str]:
    """The diameters [mm] and the constraint cell of a table row (lambda for two stages)."""
    if v.n_stages > 2:  # 2N diameters as one column; the paper's four get a column each
        return ["/".join(f"{d * 1e3:g}" for d in v.diameters)]
    return [f"{d * 1e3:g}" for d in v.diameters]


def _constraint_cell(v: Any) -> str:
    if v.n_stages > 2:  # the paper's lambda (Eq. 9) exists only for two stages
        return _pair_cell(v)
    lam = next((c for c in v.checks if c.name == "lambda"), None)
    cell = f"{v.metrics['lambda']:+.2f}"
    return cell if lam is None or lam.passed else f"[bold red]{cell}[/]"  # no lambda check: the envelope rule


def _table(title: str, verdicts: list[Any], objective: str, req: Any, show_fails: bool, wide: bool = False) -> None:
    """The ranked designs: diameters, objective, lambda itself (N >= 3: the smallest pair margin) and
    the margins (fits 80 columns unless ``wide`` or N >= 5), then a legend naming every short column."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from dathc.design.objectives import OBJECTIVES

    n = req.n_stages
    head, scale, fmt = _lb().OBJECTIVE_HEADS[objective]
    print(title)
    t = Table()
    if n == 2:  # the paper's table: d1-d4 and lambda (Eq. 9), as it has always printed
        heads: tuple[str, ...] = ("#", "d1\n[mm]", "d2\n[mm]", "d3\n[mm]", "d4\n[mm]", head, "lambda\n[-]")
    else:
        heads = ("#", f"design d1/../d{2 * n}\n[mm]", head, "pair margin\n[cm^2]")
    for i, col in enumerate(heads):
        t.add_column(escape(col), justify="right", no_wrap=n > 2 and i == 1)  # the design stays on one line
    names = [c.name for c in verdicts[0].checks] if verdicts else []
    margins = [m for m in names if m != "lambda"] if wide else []
    for m in margins:
        t.add_column(_lb().short(m, n), justify="right")
    if show_fails:
        t.add_column("fails", justify="left")
    elif not wide:
        t.add_column("least\nmargin", justify="right")
    for k, v in enumerate(verdicts, 1):
        row = [str(k), *_lead(v), fmt.format(v.metrics[OBJECTIVES[objective]] * scale), _constraint_cell(v)]
        for c in v.checks:
            if c.name in margins:
                cell = _margin(c.name, c.margin)
                row.append(cell if c.passed else f"[bold red]{cell}[/]")
        if show_fails:
            row.append(_fails(v, req.constraint.lambda_max))
        elif not wide:
            row.append(_least(v))
        t.add_row(*row)
    # the one design column of five or six stages is wider than 80 columns allow
    console = Console(width=200) if wide else Console(width=80 if n <= 4 else 100)
    console.print(t)
    print(_legend(names, objective, req, wide, show_fails))


def _write_table(path: Path, frame: Any, force: bool = False) -> None:
    """Every candidate to ``path`` (.csv or .parquet), through a temporary file, marked as dathc's
    (with ``force`` it replaces only a file dathc wrote)."""
    from dathc.io.outputs import write_file

    if path.suffix.lower() == ".csv":
        write_file(path, lambda p: frame.to_csv(p, index=False), force=force)
    else:
        write_file(path, lambda p: frame.to_parquet(p, index=False), force=force)


def _why(req: Any, texts: list[str], as_json: bool) -> int:
    from dathc.design import why

    n = req.n_stages
    if len(texts) != 2 * n:
        names = " ".join(f"d{i}" for i in range(1, 2 * n + 1))
        raise ValueError(f"design: --why takes {2 * n} diameters {names} for stages = {n}, got {len(texts)}")
    d = [parse_length(t, field=f"d{i}") for i, t in enumerate(texts, 1)]
    v = why(req, *d)
    if as_json:
        print(json.dumps(v.to_dict(), indent=2))
        return 0 if v.feasible else 1
    shown = ", ".join(f"d{i} = {x * 1e3:g} mm" for i, x in enumerate(v.diameters, 1))
    print(shown if n == 2 else f"{n} stages: {shown}")  # the paper's cylinder needs no stage count
    width = max(11, *(len(c.name) for c in v.checks))
    for c in v.checks:
        state = "pass" if c.passed else "FAIL"
        by = "" if c.passed else f" (fails by {_margin(c.name, -c.margin).lstrip('+')})"
        print(f"  {state}  {c.concern:9s} {c.name:{width}s} margin {_margin(c.name, c.margin):>7s}{by}: {c.detail}")
    if v.feasible:
        print("verdict: FEASIBLE, passes every check")
    else:
        print(f"verdict: NOT FEASIBLE, fails {len(v.failed)} check(s): {', '.join(c.name for c in v.failed)}")
    for w in v.warnings:
        print(f"warning: {w}")
    return 0 if v.feasible else 1


def run(args: argparse.Namespace) -> int:
    from dathc.design import load_requirements

    top = _positive_int(args.top, "--top")
    k_verify = _positive_int(args.verify, "--verify")
    if args.why and (args.verify or args.out):
        raise ValueError("design: --why explains one design; use it without --verify and --out")
    table_path = None
    if args.out:  # refused before any work: only a file dathc wrote is replaced, with --force; never the input
        from dathc.io.outputs import check_file

        table_path = check_file(args.out, force=args.force, suffixes=(".csv", ".parquet"), inputs=[args.requirements])
    req = load_requirements(args.requirements)
    if args.why:
        return _why(req, args.why, args.json)
    objective = args.objective or req.objective.rank_by
    found = _search(req, objective, top or req.objective.top, k_verify, table_path, args.force)
    if args.json:
        _print_json(req, objective, found)
    else:
        _print_tables(req, objective, found, args.wide)
        if args.out:
            print(f"wrote {len(found.screen)} candidates to {args.out}")
    refuted = _refuted(found)
    for line in refuted:
        print(line, file=sys.stderr)
    return 0 if found.best and not refuted else 1


def _refuted(found: _Found) -> list[str]:
    """A warning line for every design listed as feasible that its --verify simulation shows to fail."""
    out = []
    for r in found.checked or []:
        if r.screen_feasible and r.ok is False:
            name = "/".join(f"{d * 1e3:g}" for d in r.diameters)
            what = "ran away (overspeed descent)" if r.overspeed_descent else "did not erect the beam"
            out.append(f"warning: {name} mm is listed as feasible, but its simulation on the requirements' rig {what}")
    return out


@dataclass
class _Found:
    """What a design search found: the screen of every candidate, the best ``top`` feasible designs
    (or, when none is feasible, the ``top`` closest), and their simulations (None without --verify)."""

    screen: Any
    best: list[Any]
    closest: list[Any]
    checked: list[Any] | None


def _search(
    req: Any, objective: str, top: int, k_verify: int | None, table_path: Path | None, force: bool = False
) -> _Found:
    """Screen every standard design, write them all to ``table_path`` if given, rank them by
    ``objective`` and simulate the first ``k_verify`` of those shown."""
    from dathc.design import screen
    from dathc.design.verify import verify

    s = screen(req, near=top)
    if table_path is not None:
        _write_table(table_path, s.to_frame(), force)
    ranked = s.ranked(objective)
    best = [s.verdict(int(i)) for i in ranked[:top]]
    closest = [] if best else [s.verdict(int(i)) for i in s.closest(top)]
    checked = None
    if k_verify is not None:
        targets = best[:k_verify] if best else closest[:k_verify]
        checked = verify(targets, req, max_wall_time=VERIFY_WALL_TIME)
    return _Found(s, best, closest, checked)


def _print_json(req: Any, objective: str, found: _Found) -> None:
    """The search as JSON (SI units); for N >= 3 stages also the strokes, the stage ranges and loads,
    and what the candidate tree held."""
    from dathc.design.verify import describe

    s = found.screen
    out: dict[str, Any] = {"objective": objective}
    if req.n_stages > 2:  # the N-stage keys, absent from the two-stage JSON it has always printed
        out |= {"stages": req.n_stages, "strokes": list(req.strokes), "dead_length": req.dead_length}
        out |= {"load": s.load.to_dict(), "tree": s.space.to_dict() if s.space else None}
    out |= {"candidates": len(s), "feasible": int(s.feasible.sum()), "top": [v.to_dict() for v in found.best]}
    if not found.best:
        out["message"] = "no feasible design"
        out["closest"] = [v.to_dict() for v in found.closest]
    if found.checked is not None:
        out["verify_rig"] = describe(req)
        out["verify"] = [c.to_dict() for c in found.checked]
    print(json.dumps(out, indent=2))


def _titles(req: Any, s: Any, found: _Found, objective: str) -> tuple[str, str]:
    """What the search found (the first line) and the title of its table."""
    n = req.n_stages
    if n == 2:  # two stages screen every standard nesting: no candidate tree to describe
        if found.best:
            n_ok = int(s.feasible.sum())
            return "", f"{n_ok} of {len(s)} standard designs pass every check; best {len(found.best)} by {objective}"
        return f"no feasible design: none of the {len(s)} standard designs passes every check", (
            "closest designs and the checks they fail"
        )
    kept = _lb().rule(n, req.constraint.lambda_max, req.constraint.annulus_margin_min)
    tree = textwrap.fill(f"({_lb().tree_line(s.space, req.walls.tube_min, kept)})", width=80) if s.space else ""
    if found.best:
        n_ok = int(s.feasible.sum())
        head = f"{n_ok} of {len(s)} {n}-stage designs that meet {kept} pass every check; best {len(found.best)}"
        return "", f"{head} by {objective}" + (f"\n{tree}" if tree else "")
    if s.space is not None and s.space.relaxed:
        first = textwrap.fill(f"no feasible design: no {n}-stage standard nesting meets {kept}", width=80)
        return f"{first}\n{tree}", f"closest designs (of the {len(s)} nearest the constraint) and the checks they fail"
    first = f"no feasible design: none of the {len(s)} {n}-stage designs that meet {kept} passes every check"
    first = textwrap.fill(first, width=80)
    return f"{first}\n{tree}" if tree else first, "closest designs and the checks they fail"


def _print_tables(req: Any, objective: str, found: _Found, wide: bool) -> None:
    """The search as tables: the best designs (or the closest and what they fail), then the simulations."""
    from dathc.design.verify import describe

    s = found.screen
    first, title = _titles(req, s, found, objective)
    if first:
        print(first)
    shown = found.best or found.closest
    _table(title, shown, objective, req, show_fails=not found.best, wide=wide)
    if found.checked is not None:
        print()
        print(textwrap.fill(describe(req), width=80))
        _verify_table(found.checked, req.n_stages)


def _verify_table(rows: list[Any], n_stages: int = 2) -> None:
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
    met = "lambda\n< max" if n_stages == 2 else "constraint\nmet"  # the paper's lambda: two stages only
    for col in ("design [mm]", "screen", met, "simulated", "max angle\n[deg]", "agrees"):
        t.add_column(escape(col), justify="right")
    notes: list[str] = []
    for r in rows:
        name = "/".join(f"{d * 1e3:g}" for d in r.diameters)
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
