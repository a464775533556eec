"""Design checks and simulation of hydraulic erecting systems with a double-acting telescopic cylinder.

Every handled error prints one line ``dathc: error: ...`` on stderr: exit 2 for bad input, 3 for a
computation that failed (:mod:`dathc.cli.exitcodes`, the one convention of every command).
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import Any

from dathc.cli import exitcodes
from dathc.errors import ComputationError, ConfigError, DesignError

DESCRIPTION = (
    "Check a telescopic cylinder's diameters against the overspeed-descent constraint lambda < -1, "
    "simulate a whole erecting system (pump, valves, cylinder, beam) and watch whether the load runs away, "
    "reproduce the paper's study, and search the standard diameters for safe designs."
)
EPILOG = """start here:
  dathc check 220 180 140 125        is this cylinder safe against overspeed descent? (mm)
  dathc assess rig.toml              one verdict for your rig: constraint, envelope, simulation, Monte Carlo
  dathc init rig.toml                write a commented system file for the paper's rig
  dathc simulate rig.toml --out run  simulate it; then `dathc explain run`, `dathc plot run`
  dathc reproduce --out study        the paper's 48 runs with a report
  dathc design req.toml              standard-diameter designs that meet requirements
  dathc fit rig.toml m.csv --fit cylinder.F_coul1 --out fit   calibrate against your measurements
  dathc export-fmu rig.toml --out rig.fmu   the rig as an FMI 2.0 co-simulation FMU (docs/fmu.md)
  dathc serve                        the web checker: check and simulate in a browser (port 8000)
`dathc COMMAND --help` shows each command and what it answers 0 and 1 for.

""" + exitcodes.table()


class UsageError(Exception):
    """Bad command-line usage (reported in one line, exit 2)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # type: ignore[override]
        raise UsageError(f"{self.prog}: {message}")


def build_parser() -> argparse.ArgumentParser:
    from dathc.cli import assess, check, design, explain, export_fmu, fit, init, plot, reproduce, serve, simulate, sweep

    parser = _Parser(
        prog="dathc", description=DESCRIPTION, epilog=EPILOG, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--version", action="store_true", help="print the version and exit")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")
    for module in (check, assess, simulate, explain, plot, reproduce, sweep, design, fit, init, export_fmu, serve):
        module.register(sub)
    return parser


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    return text.splitlines()[0] if text.strip() else type(exc).__name__


def run() -> None:
    """The ``dathc`` program (and ``python -m dathc``): :func:`main`, then exit with its status.

    Once the command is done, a Ctrl-C or SIGTERM that is still on its way is ignored (the handlers
    are replaced by SIG_IGN, never by Python's default, which would turn a signal that arrives during
    the interpreter's exit into a KeyboardInterrupt and a death by SIGINT instead of the status).
    """
    raise SystemExit(main(exiting=True))


def main(argv: Sequence[str] | None = None, *, exiting: bool = False) -> int:
    """Run the CLI; returns the exit status (:mod:`dathc.cli.exitcodes`: 0 done and safe, 1 a finding,
    2 bad input, 3 the computation failed, 130/143 interrupted)."""
    from dathc.cli.progress import Terminated, install_signal_handlers, restore_signal_handlers

    args_list = list(sys.argv[1:] if argv is None else argv)
    previous: dict[int, Any] = {}
    try:
        previous = install_signal_handlers()  # inside the try: a Ctrl-C from here on is one line
        parser = build_parser()
        args = parser.parse_args(args_list)
        if args.version:
            from dathc._version import __version__

            print(__version__)
            return 0
        if args.command is None:
            parser.print_help()
            return exitcodes.BAD_INPUT
        status = int(args.func(args) or 0)
        sys.stdout.flush()
        return status
    except BrokenPipeError:
        # the reader went away (`dathc ... | head`): end quietly, as a Unix tool does
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return exitcodes.OK
    except ComputationError as exc:  # before OSError: the input was fine, the computation failed
        print(f"dathc: error: {_one_line(exc)}", file=sys.stderr)
        return exitcodes.FAILED
    except (UsageError, DesignError, ConfigError, ValueError, OSError) as exc:
        print(f"dathc: error: {_one_line(exc)}", file=sys.stderr)
        return exitcodes.BAD_INPUT
    except RecursionError:
        print("dathc: error: the input is nested too deeply", file=sys.stderr)
        return exitcodes.BAD_INPUT
    except Terminated:
        print("dathc: terminated", file=sys.stderr)
        return exitcodes.TERMINATED
    except KeyboardInterrupt:
        print("dathc: interrupted", file=sys.stderr)
        return exitcodes.INTERRUPTED
    except Exception as exc:  # a fault of dathc itself: its traceback for the bug report, and status 3
        import traceback

        traceback.print_exc()
        print(f"dathc: error: the computation failed: {type(exc).__name__}: {_one_line(exc)}", file=sys.stderr)
        return exitcodes.FAILED
    finally:
        if exiting:
            import signal

            for s in previous:
                signal.signal(s, signal.SIG_IGN)
        else:
            restore_signal_handlers(previous)
