"""``dathc explain``: the sequence of events of a saved run, in words."""

from __future__ import annotations

import argparse
from pathlib import Path

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc explain run               a run directory of `dathc simulate --out run`
  dathc explain study/3-F1        one run of a study directory of `dathc reproduce`
""" + exitcodes.for_command("done (the run's verdict is in the words)")


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    p = sub.add_parser(
        "explain",
        help="tell why a saved run did or did not descend at overspeed",
        description="Tell the sequence of events of a saved run: when the retract command came, which stage "
        "moved first, when the margin of inequality (4) changed sign, when stage 1 began to move against the "
        "command, the peak speed, with times; and the verdict.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("run_dir", type=Path, metavar="RUN", help="run directory, or STUDY/<case>-<load>")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from dathc.report.explain import explain_run_dir

    print(explain_run_dir(args.run_dir))
    return 0
