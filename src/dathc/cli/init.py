"""``dathc init``: write a fully commented example system file (or design requirements file)."""

from __future__ import annotations

import argparse
from pathlib import Path

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc init rig.toml             then edit it and run `dathc simulate rig.toml --out run`
  dathc init --stages 3 r3.toml   the three-stage verification rig (a cylinder of 3 stages)
  dathc init --design req.toml    then `dathc design req.toml`
  dathc init --design req3.toml --stages 3   requirements for a three-stage cylinder
  dathc init --sweep sweep.toml   then `dathc sweep sweep.toml --out store`
  dathc init --uncertainty u.toml --rig rig.toml   the default uncertainty of a rig for `dathc assess`
""" + exitcodes.for_command("file written")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "init",
        help="write an example system file (or requirements file) for the paper's rig",
        description="Write a fully commented system file for the paper's rig (Table 3 case 8, Table 4 load F1) "
        "in engineering units; edit it and run `dathc simulate PATH`. Its [load_holding] table chooses the "
        'load-holding valves: valve = "counterbalance" (the paper\'s, the default) or "pilot_check" (pilot-operated '
        "check valves, table [pilot_check]). With --stages 3, write the three-stage verification rig instead (the "
        "paper's beam and pump, the barrel hinge moved so that the cylinder needs three stages) with its own "
        "command: extend until 80 s, lower until 200 s. With --design, write the example design requirements file "
        "instead. An existing file is replaced only with --force, and only if dathc wrote it and nobody changed it "
        "since.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("path", nargs="?", type=Path, default=None, help="file to write (default: system.toml)")
    p.add_argument("--design", type=Path, default=None, metavar="PATH", help="write the design requirements example")
    p.add_argument("--sweep", type=Path, default=None, metavar="PATH", help="write an example sweep file (dathc sweep)")
    p.add_argument(
        "--stages",
        type=int,
        default=None,
        metavar="N",
        help="stages of the example cylinder: 2, the paper's rig (default), or 3, the three-stage verification rig",
    )
    p.add_argument(
        "--uncertainty",
        type=Path,
        default=None,
        metavar="PATH",
        help="write the default uncertainty file of a rig (dathc assess), around --rig's values",
    )
    p.add_argument(
        "--rig", type=Path, default=None, metavar="SYSTEM.toml", help="the rig of --uncertainty (default: the paper's)"
    )
    p.add_argument("--force", action="store_true", help="replace a file that dathc wrote (and nobody changed since)")
    p.set_defaults(func=run)


def _uncertainty(args: argparse.Namespace) -> int:
    from dathc.assess.uncertainty import default_text
    from dathc.io.config import load_system_file, system_file_from_dict
    from dathc.io.outputs import check_file

    if args.path is not None or args.design is not None or args.sweep is not None or args.stages is not None:
        raise ValueError("init: --uncertainty PATH writes an uncertainty file alone; give only --rig with it")
    path = check_file(
        args.uncertainty, force=args.force, option="--uncertainty", suffixes=(".toml",), inputs=[args.rig]
    )  # never the rig it reads, with or without --force
    loaded = load_system_file(args.rig) if args.rig is not None else system_file_from_dict({})
    name = str(args.rig) if args.rig is not None else "SYSTEM.toml"
    text = default_text(loaded, name)
    _write(path, text, args.force, "--uncertainty")
    print(f"wrote {path}; run `dathc assess {name} --uncertainty {path}`")
    return 0


def _write(path: Path, text: str, force: bool, option: str) -> None:
    """Write ``text`` whole, marked as dathc's: with ``force`` it replaces only a file dathc wrote, unchanged."""
    from dathc.io.outputs import write_file

    write_file(path, lambda p: p.write_text(text, encoding="utf-8"), force=force, option=option)


def run(args: argparse.Namespace) -> int:
    from dathc.io.config_example import check_example_stages
    from dathc.io.outputs import check_file

    if args.uncertainty is not None:
        return _uncertainty(args)
    if args.rig is not None:
        raise ValueError("init: --rig goes with --uncertainty PATH")
    if args.sweep is not None:
        if args.path is not None or args.design is not None or args.stages is not None:
            raise ValueError("init: --sweep PATH writes a sweep file alone; leave out PATH, --design and --stages")
        from dathc.sweep.example import example_sweep_text

        path = check_file(args.sweep, force=args.force, option="--sweep", suffixes=(".toml",))
        text = example_sweep_text(path.name)
        _write(path, text, args.force, "--sweep")
        print(f"wrote {path}; run `dathc sweep {path} --out store`")
        return 0
    if args.design is not None:
        if args.path is not None:
            raise ValueError("init: give either PATH or --design PATH, not both")
        from dathc.design import example_requirements_text

        n = 2 if args.stages is None else args.stages
        if not 2 <= n <= 6:
            raise ValueError(f"init: --stages {n} is not supported with --design; choose 2 to 6")
        path = check_file(args.design, force=args.force, option="--design", suffixes=(".toml",))
        text = example_requirements_text(path.name, stages=n)
        _write(path, text, args.force, "--design")
        print(f"wrote {path}; run `dathc design {path}`")
        return 0
    from dathc.io.config import example_system_text

    stages = check_example_stages(2 if args.stages is None else args.stages)

    path = check_file(args.path or Path("system.toml"), force=args.force, option="PATH", suffixes=(".toml",))
    text = example_system_text(path.name, stages=stages)
    _write(path, text, args.force, "PATH")
    print(f"wrote {path}; run `dathc simulate {path} --out run`")
    return 0
