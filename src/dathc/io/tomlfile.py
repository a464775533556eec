"""Reading the project's TOML input files with one-line errors (system and requirements files).

Also the quoting used wherever a name from outside (a file name, a TOML key) is written into a
message or a generated file, so that no such name can break a line.
"""

from __future__ import annotations

import json
import re
import tomllib
from pathlib import Path
from typing import Any

from dathc.errors import ConfigError, one_line

_PLAIN_KEY = re.compile(r"[A-Za-z0-9_]+")


def quote_key(part: str, limit: int = 40) -> str:
    """One part of a key path for a message: as is when ``[A-Za-z0-9_]+``, else JSON-quoted.

    ``"d1"`` -> ``d1``; ``"a\\nb"`` -> ``"a\\nb"`` (the newline escaped, so the message stays one
    line); cut to ``limit`` characters.
    """
    if _PLAIN_KEY.fullmatch(part) and len(part) <= limit:
        return part
    text = part if len(part) <= limit else part[:limit] + "..."
    return json.dumps(text, ensure_ascii=False)


def key_path(parts: tuple[Any, ...] | list[Any]) -> str:
    """``("command", "points", 3)`` -> ``command.points[3]``, each part quoted by :func:`quote_key`."""
    out = ""
    for p in parts:
        if isinstance(p, int) or (isinstance(p, str) and p.isdigit() and p.isascii()):
            out += f"[{p}]"
        else:
            q = quote_key(str(p))
            out += f".{q}" if out else q
    return out


def show_path(path: str | Path) -> str:
    """A file name for a message: as is, or JSON-quoted when it holds a character that is not printable."""
    s = str(path)
    return s if s.isprintable() else json.dumps(s)


def read_toml(path: str | Path, what: str, init_hint: str) -> dict[str, Any]:
    """Parse a TOML file; every failure is a one-line :class:`ConfigError` naming the file.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for messages, e.g. ``"system file"``.
    init_hint : str
        The command that writes an example, e.g. ``"dathc init system.toml"``.

    Raises
    ------
    ConfigError
        Missing, unreadable or not UTF-8; malformed TOML (with line and column); nested too deeply;
        an integer with more digits than Python converts.
    """
    p = Path(path)
    name = show_path(p)
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{name}: no such {what} (write an example with `{one_line(init_hint)}`)") from None
    except IsADirectoryError:
        raise ConfigError(f"{name}: is a directory, expected a {what} (.toml)") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{name}: not a UTF-8 text file (expected a TOML {what})") from None
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{name}: malformed TOML: {one_line(str(exc))}") from None
    except RecursionError:
        raise ConfigError(f"{name}: malformed TOML: arrays or tables nested too deeply") from None
    except ValueError as exc:  # an integer beyond Python's digit limit for int(str)
        msg = "an integer has too many digits" if "digits" in str(exc) else one_line(str(exc))
        raise ConfigError(f"{name}: malformed TOML: {msg}; write large values with an exponent and a unit") from None
