"""``dathc export-fmu``: the erecting system of a system file as an FMI 2.0 co-simulation FMU."""

from __future__ import annotations

import argparse
from pathlib import Path

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc export-fmu rig.toml --out rig.fmu        then import rig.fmu in FMPy or another FMI 2.0 master
  dathc export-fmu run/system.toml --out run.fmu the resolved file of a run (e.g. dathc simulate --case 3 --load F1)
  dathc export-fmu rig.toml --out rig.fmu --force   replace an FMU that dathc wrote

""" + exitcodes.for_command("the FMU written", None, "the FMU could not be built")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "export-fmu",
        help="export a system file as an FMI 2.0 co-simulation FMU",
        description="Write an FMI 2.0 co-simulation FMU (pythonfmu) of the erecting system in SYSTEM.toml. "
        "Inputs: the PDCV command and the pump speed, held over each communication step; outputs: every state "
        "(stage positions and speeds, pressures, spool and valve openings), the load F, the flows, the beam angle "
        "phi and the overspeed flag; parameters: the system file's keys (SI), rtol and follow_profile. The FMU "
        "runs dathc in the importing tool's Python interpreter, which needs dathc installed (docs/fmu.md). An "
        "existing file is replaced only with --force, and only if dathc wrote it and nobody changed it since.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("system", type=Path, metavar="SYSTEM.toml", help="system file (write one with `dathc init`)")
    p.add_argument("--out", type=str, required=True, metavar="FILE.fmu", help="the FMU to write")
    p.add_argument("--force", action="store_true", help="replace an FMU that dathc wrote (and nobody changed since)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import shutil

    from dathc.fmu.build import build_fmu, fmu_available
    from dathc.io.outputs import check_file, write_file

    out = check_file(args.out, force=args.force, suffixes=(".fmu",), inputs=[args.system])
    missing = fmu_available()
    if missing is not None:
        raise ValueError(f"export-fmu: {missing}")
    import tempfile

    with tempfile.TemporaryDirectory(prefix="dathc-fmu-") as tmp:
        built = build_fmu(args.system, Path(tmp) / "model.fmu")
        write_file(out, lambda p: shutil.copyfile(built, p), force=args.force)
    print(f"wrote {out}; simulate it with FMPy: fmpy.simulate_fmu({str(out)!r}), docs/fmu.md")
    return 0
