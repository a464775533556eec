"""Project exceptions.

Each subclasses a built-in so callers can catch either; each message names the
field, the rule it broke and what to change.
"""

from __future__ import annotations

import json


class DesignError(ValueError):
    """An impossible or invalid cylinder design or parameter value."""


class ConfigError(ValueError):
    """A malformed or invalid input file (system or requirements file)."""


class ComputationError(RuntimeError):
    """A computation that failed after its input was accepted (the CLI's exit status 3)."""


class SimulationError(ComputationError):
    """The integrator failed; the message names the time and the state."""


class LostWorkers(ComputationError, OSError):
    """The machines of a computation went away mid-way (a Dask scheduler killed, its network gone)."""


class OutputError(ValueError):
    """An output path dathc must not or cannot write (it names the option and what to change)."""


def one_line(text: str) -> str:
    """``text`` with every character that is not printable escaped (``\\n``, ``\\u2028``).

    For names written into comments of generated files and into messages.
    """
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else json.dumps(c)[1:-1] for c in text)
