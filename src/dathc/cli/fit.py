"""``dathc fit``: calibrate a system file's parameters against measurements from the rig."""

from __future__ import annotations

import argparse

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc fit rig.toml measured.csv --fit cylinder.coulomb_friction --out fit
  dathc fit rig.toml measured.csv --fit "cylinder.coulomb_friction=200 N..5 kN" \\
      --fit pump.volumetric_efficiency --out fit --jobs 2

MEASURED is a CSV file: first column t [s], then any channels of a run with their units,
e.g. x1 [mm], v1 [mm/s], p1 [MPa], p2 [MPa], p_pump [bar], phi [deg]; an empty cell is a time the
channel was not sampled. Writes FIT/fit.json (values, 95 % intervals, correlations, noise),
FIT/residuals.png and the fitted system file beside the input (rig.fitted.toml).

""" + exitcodes.for_command(
    "fitted",
    "fitted, but a parameter cannot be told apart from another or ended on a bound (the warnings say which)",
    "the model could not be simulated at a guess",
)


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "fit",
        help="fit a system file's parameters to measurements from the rig",
        description="Least-squares fit of named system-file parameters to measured time series (stage "
        "displacements, port pressures, ...), with 95 % confidence intervals and correlations. Each "
        "parameter is a system-file key, as a sweep factor, optionally with bounds KEY=LOW..HIGH "
        "(default: within a factor of 10 of the file's value).",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("system", metavar="SYSTEM", help="system file (TOML)")
    p.add_argument("measured", metavar="MEASURED", help="measurements (CSV with units in the header)")
    p.add_argument(
        "--fit",
        action="append",
        required=True,
        metavar="KEY[=LOW..HIGH]",
        help="a parameter to fit (repeat, or comma-separate)",
    )
    p.add_argument("--out", required=True, metavar="FIT", help="folder for fit.json and residuals.png")
    p.add_argument("--jobs", type=int, default=1, help="processes for the finite differences (default 1)")
    p.add_argument("--max-runs", type=int, default=400, help="give up after about this many simulations (default 400)")
    p.add_argument("--force", action="store_true", help="replace a previous fit's files that dathc wrote")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dathc.batch.executor import check_workers
    from dathc.fit import fit, fitted_name, write_outputs
    from dathc.fit.output import FILES
    from dathc.fit.run import prepare
    from dathc.io.outputs import check_file, check_report_dir

    keys = [k.strip() for text in args.fit for k in text.split(",") if k.strip()]
    workers = check_workers(args.jobs, "--jobs")
    if args.max_runs < 3:
        raise ValueError(f"--max-runs: {args.max_runs} must be at least 3")
    base, meas, params, t_end = prepare(args.system, args.measured, keys)
    inputs = [args.system, args.measured]
    check_report_dir(args.out, files=FILES, force=args.force, option="--out", inputs=inputs)
    check_file(fitted_name(args.system), force=args.force, option="fitted system file", inputs=inputs)
    res = fit(base, params, meas, t_end, workers=workers, max_runs=args.max_runs)
    fitted = write_outputs(args.out, args.system, base, meas, res, force=args.force)
    _print(res, meas)
    print(f"wrote {args.out}/fit.json, {args.out}/residuals.png and {fitted}")
    return 1 if res.warnings else 0


def _print(res: object, meas: object) -> None:
    from dathc.fit.measured import DIMENSION

    for i, p in enumerate(res.parameters):  # type: ignore[attr-defined]
        spec = p.target.spec
        v, (lo, hi) = res.values[i], res.ci95[i]  # type: ignore[attr-defined]
        shown = _shown(float(v), spec)
        interval = (
            f"95 % interval {_shown(float(lo), spec)} to {_shown(float(hi), spec)}"
            if lo == lo
            else "no interval (not identifiable)"
        )
        print(f"{p.key} = {shown}  ({interval}; file: {_shown(p.start, spec)})")
    from dathc.units import parse_quantity

    for c in meas.channels:  # type: ignore[attr-defined]
        f = parse_quantity(f"1 {c.unit}", DIMENSION[c.si_unit], c.si_unit, c.name)
        rms = res.rms[c.name] / f  # type: ignore[attr-defined]
        print(f"  {c.name}: {c.t.size} samples, rms residual {rms:.3g} {c.unit}")
    print(f"{res.runs} simulations")  # type: ignore[attr-defined]
    for w in res.warnings:  # type: ignore[attr-defined]
        print(f"warning: {w}")


def _shown(v: float, spec: object) -> str:
    """A value in its display unit, 4 significant digits."""
    from dathc.units import format_value

    if not getattr(spec, "unit", ""):
        return f"{v:.4g}"
    return format_value(v, spec, digits=4)  # type: ignore[arg-type]
