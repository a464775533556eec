"""``dathc assess``: one safety verdict for a rig, with the evidence behind it (docs/assess.md)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc assess rig.toml                      the verdict, the evidence and an 80-run Monte Carlo
  dathc assess rig.toml --samples 0          no Monte Carlo: constraint, envelope and the nominal run
  dathc assess --case 6 --load F3            one of the paper's designs under one of its loads
  dathc assess rig.toml --threshold 1        safe for this rig only with a 95 % upper bound below 1 %
  dathc init --uncertainty u.toml --rig rig.toml   write the default uncertainty ranges to edit
  dathc assess rig.toml --uncertainty u.toml --samples 400 --json
"""


def _epilog() -> str:
    """The examples, every level in the order its rule is tried, and the exit statuses."""
    from dathc.assess.levels import MEANING, SAFE_LEVELS

    order = ("runs away", "at risk", "cannot judge", "does not erect", "safe by design", "safe for this rig")
    import textwrap

    rows = [
        textwrap.fill(MEANING[name], 100, initial_indent=f"  {name:<18} ", subsequent_indent=" " * 21)
        for name in (*order, "not confirmed")
    ]
    findings = ", ".join(n for n in MEANING if n not in SAFE_LEVELS)
    return (
        EXAMPLE
        + "\nlevels (the first that applies, in this order):\n"
        + "\n".join(rows)
        + "\n"
        + exitcodes.for_command(f"{' or '.join(SAFE_LEVELS)}", f"any other level ({findings})")
    )


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "assess",
        help="one safety verdict for a rig: constraint, envelope, simulation and Monte Carlo",
        description="Assess the rig in SYSTEM.toml against overspeed descent: the design constraint "
        "(lambda < -1), the envelope criterion (the paper's inequality (4) with this rig's load, friction, "
        "weights and valve pressures at every angle, docs/constraint.md section 11), the nominal simulation, "
        "and a Monte Carlo over what you do not know (--uncertainty; default ranges in docs/assess.md). "
        "Prints one level and the evidence in words with numbers.",
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("system", type=Path, nargs="?", default=None, metavar="SYSTEM.toml", help="system file of the rig")
    p.add_argument("--case", type=int, default=None, help="Table 3 case, 1-12 (instead of a system file)")
    p.add_argument("--load", default=None, help="Table 4 load: F1, F2, F3 or F4 (with --case)")
    p.add_argument("--uncertainty", type=Path, default=None, metavar="U.toml", help="uncertainty file")
    p.add_argument("--samples", type=int, default=None, help="Monte Carlo runs (default: the file's, or 80; 0: none)")
    p.add_argument(
        "--threshold",
        type=float,
        default=None,
        metavar="PERCENT",
        help="largest 95 %% upper bound of the runaway probability that is safe for this rig (default: 5)",
    )
    p.add_argument("--jobs", type=int, default=None, help="local processes for the Monte Carlo (default: all cores)")
    p.add_argument("--json", action="store_true", help="print everything as one JSON object (SI units)")
    g = p.add_argument_group("the envelope's proof at scale (docs/constraint.md section 11.6)")
    g.add_argument("--proof", type=Path, default=None, metavar="DIR", help="run the proof into DIR (resumable)")
    g.add_argument("--designs", type=int, default=10_000, help="designs of the sample, each under F1-F4")
    g.add_argument("--seed", type=int, default=1, help="seed of the sample")
    g.add_argument("--holdout-designs", type=int, default=2_500, help="designs of the held-out sample (0: none)")
    g.add_argument("--holdout-seed", type=int, default=2, help="seed of the held-out sample")
    g.add_argument("--three-designs", type=int, default=1_500, help="three-stage designs, each under F1-F4 (0: none)")
    g.add_argument("--three-holdout-designs", type=int, default=500, help="three-stage held-out designs (0: none)")
    p.set_defaults(func=run)


def _proof(args: argparse.Namespace) -> int:
    """Run the proof's samples (``DIR/main``, ``DIR/holdout``) and write ``DIR/proof.md`` with its figures."""
    from dathc.assess.proof import compare
    from dathc.assess.proof import run as run_proof
    from dathc.report.proof_report import write_proof_report

    if args.system is not None or args.case is not None:
        raise ValueError("assess: --proof runs its own designs; leave out SYSTEM.toml and --case")
    from dathc.assess.proof import check_designs, check_proof_dir

    for name in ("designs", "holdout_designs", "three_designs", "three_holdout_designs"):
        if getattr(args, name) < (1 if name == "designs" else 0):
            raise ValueError(f"--{name.replace('_', '-')}: {getattr(args, name)} is too few")
        check_designs(getattr(args, name), f"--{name.replace('_', '-')}")
    for name in ("seed", "holdout_seed"):
        if getattr(args, name) < 0:
            raise ValueError(f"--{name.replace('_', '-')}: {getattr(args, name)} must be 0 or more")
    check_proof_dir(args.proof)  # before any work: a directory of the user's is refused now, not at the end
    from dathc.assess import proof3, proof_band

    samples = [(f"Two stages: {args.designs} designs, seed {args.seed}", ("main", args.designs, args.seed, 2))]
    wanted = [
        ("Two stages, held out on unseen rigs", "holdout", args.holdout_designs, args.holdout_seed, 2),
        ("Three stages", "three", args.three_designs, 3, 3),
        ("Three stages, held out", "three-holdout", args.three_holdout_designs, 4, 3),
    ]
    samples += [(f"{t}: {n} designs, seed {seed}", (sub, n, seed, k)) for t, sub, n, seed, k in wanted if n > 0]
    frames = []
    for label, (sub, n, seed, stages) in samples:
        # two samplers: the two-stage proof draws Table 3-like designs on the paper's rig, proof3 the
        # three-stage designs on the three-stage rig (docs/constraint.md 11.6)
        if stages == 2:  # the held-out sample's rigs are ones the training never saw (dathc.assess.proof.RIGS)
            frame = run_proof(n, seed, args.proof / sub, jobs=args.jobs, rigs="unseen" if sub == "holdout" else "paper")
        else:
            frame = proof3.run(n, seed, args.proof / sub, jobs=args.jobs)
        frames.append((label, frame))
        print(proof_band.summary_line(label, compare(frame)))
        if sub == "main":
            print(proof_band.band_line(frame))
    paths = write_proof_report(args.proof, frames)
    print(f"report: {paths['md']} (and {paths['html'].name}, {len(paths) - 2} figures)")
    return 0


def run(args: argparse.Namespace) -> int:
    from dathc.assess.uncertainty import monte_carlo, read_uncertainty
    from dathc.assess.verdict import assess, to_dict
    from dathc.simulation.run import simulate

    if args.jobs is not None and args.jobs < 1:
        raise ValueError(f"--jobs: {args.jobs} must be at least 1")
    if args.proof is not None:
        return _proof(args)
    threshold = _threshold(args)
    raw, name, loaded = _rig(args)
    table = read_uncertainty(args.uncertainty, loaded, args.samples, system=raw)  # checked before any run
    s = loaded.settings
    res = simulate(loaded.system, rtol=s.rtol, dt_out=s.dt_out, t_end=s.t_end)
    mc = monte_carlo(raw, table, jobs=args.jobs) if table["samples"] > 0 else None
    a = assess(loaded.system, res.summary, mc, threshold=threshold)
    if args.json:
        print(json.dumps({"system": name, **to_dict(a)}, indent=2, default=_jsonable))
    else:
        print(_text(name, a))
    return exitcodes.OK if a.safe else exitcodes.FINDING


def _threshold(args: argparse.Namespace) -> float:
    """--threshold as a probability [-] (the option is in per cent)."""
    import math

    from dathc.assess.verdict import DEFAULT_THRESHOLD

    if args.threshold is None:
        return DEFAULT_THRESHOLD
    if not (math.isfinite(args.threshold) and 0.0 < args.threshold < 100.0):
        raise ValueError(f"--threshold: {args.threshold:g} % must lie strictly between 0 and 100")
    return args.threshold / 100.0


def _rig(args: argparse.Namespace) -> tuple[dict[str, Any], str, Any]:
    """The parsed system file of the rig, its name and the system as read: the file, or the paper's
    case under a load."""
    from dathc.assess.uncertainty import case_system
    from dathc.io.config import load_system_file, system_file_from_dict
    from dathc.io.tomlfile import read_toml
    from dathc.model.tables import canonical_load, case

    if args.system is not None:
        if args.case is not None or args.load is not None:
            raise ValueError("assess: give either SYSTEM.toml or --case and --load, not both")
        loaded = load_system_file(args.system)
        return read_toml(args.system, "system file", "dathc init rig.toml"), str(args.system), loaded
    if args.case is None or args.load is None:
        raise ValueError("assess: give a SYSTEM.toml file, or both --case and --load")
    case(args.case)  # refuses a case outside 1-12 with its one line
    load = canonical_load(args.load)
    raw = case_system(args.case, load)
    return raw, f"case {args.case} under {load}", system_file_from_dict(raw)


def _jsonable(x: Any) -> Any:
    if hasattr(x, "tolist"):
        return x.tolist()
    return str(x)


def _text(path: str, a: Any) -> str:
    from dathc.assess.words import text

    return text(path, a)
