"""Reading the project's TOML input files with one-line errors (system and requirements files).

Every input file a user names (system, requirements, sweep and uncertainty files, a sweep's base) is
read by :func:`read_input`: only a regular file of at most :data:`MAX_INPUT_BYTES`, checked before
it is read, so that ``/dev/zero`` or a named pipe is refused at once rather than read forever.

Also the quoting used wherever a name from outside (a file name, a TOML key) is written into a
message or a generated file, so that no such name can break a line.
"""

from __future__ import annotations

import json
import os
import re
import stat
import tomllib
from pathlib import Path
from typing import Any

from dathc.errors import ConfigError, one_line

_PLAIN_KEY = re.compile(r"[A-Za-z0-9_]+")

MAX_INPUT_BYTES = 1024 * 1024
"""Largest input file read by default [bytes]: 1 MiB (system, requirements and uncertainty files:
``dathc init`` writes about 9 kB). A sweep file has its own, larger limit
(:data:`dathc.sweep.spec.MAX_SWEEP_BYTES`): a ``list`` sweep lists every run's values."""

_KINDS = (
    (stat.S_ISFIFO, "a named pipe (FIFO)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def quote_key(part: str, limit: int = 40) -> str:
    """One part of a key path for a message: as is when ``[A-Za-z0-9_]+``, else JSON-quoted.

    ``"d1"`` -> ``d1``; ``"a\\nb"`` -> ``"a\\nb"`` (the newline escaped, so the message stays one
    line); cut to ``limit`` characters.
    """
    if _PLAIN_KEY.fullmatch(part) and len(part) <= limit:
        return part
    text = part if len(part) <= limit else part[:limit] + "..."
    return one_line(json.dumps(text, ensure_ascii=False))  # unassigned or format characters escaped too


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


def _a(what: str) -> str:
    """``what`` with its indefinite article: ``a system file``, ``an uncertainty file``."""
    return f"{'an' if what[:1].lower() in 'aeiou' else 'a'} {what}"


def _kind(mode: int) -> str:
    """What a file that is not a regular file is, in words."""
    for test, words in _KINDS:
        if test(mode):
            return words
    return "not a regular file"


def _check_stat(name: str, st: os.stat_result, what: str, limit: int) -> None:
    """Refuse a directory, anything that is not a regular file, and a file larger than ``limit``."""
    if stat.S_ISDIR(st.st_mode):
        raise ConfigError(f"{name}: is a directory, expected {_a(what)} (.toml)")
    if not stat.S_ISREG(st.st_mode):
        raise ConfigError(f"{name}: is {_kind(st.st_mode)}, not a regular file; give the path of {_a(what)} (.toml)")
    if st.st_size > limit:
        raise ConfigError(_too_large(name, st.st_size, what, limit))


def _too_large(name: str, size: int | None, what: str, limit: int) -> str:
    amount = f"{size:,} bytes, " if size is not None else ""
    most = f"{limit:,} bytes ({limit / 2**20:g} MiB)"
    return f"{name}: {amount}larger than the {most} {_a(what)} may have; check the path"


def read_input(path: str | Path, what: str, init_hint: str, limit: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of an input file: only a regular file of at most ``limit`` bytes, checked before reading.

    The file is looked at (``os.stat``) before it is opened, and opened without blocking
    (``O_NONBLOCK``), then looked at again, so that a named pipe never blocks and a device such as
    ``/dev/zero`` is never read; at most ``limit + 1`` bytes are ever read (a file that grows).

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for messages, e.g. ``"system file"``.
    init_hint : str
        The command that writes an example, e.g. ``"dathc init system.toml"``.
    limit : int
        Largest size accepted [bytes] (:data:`MAX_INPUT_BYTES`).

    Raises
    ------
    ConfigError
        One line naming the file and the rule: missing, a directory, not a regular file (a FIFO, a
        device, a socket), larger than ``limit``, unreadable.
    """
    p = Path(path)
    name = show_path(p)
    try:
        _check_stat(name, os.stat(p), what, limit)
        flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
        fd = os.open(p, flags)
        try:
            _check_stat(name, os.fstat(fd), what, limit)  # the same file as the one looked at
            chunks: list[bytes] = []
            left = limit + 1
            while left > 0:
                chunk = os.read(fd, min(left, 1 << 20))
                if not chunk:
                    break
                chunks.append(chunk)
                left -= len(chunk)
        finally:
            os.close(fd)
    except (FileNotFoundError, NotADirectoryError):
        raise ConfigError(f"{name}: no such {what} (write an example with `{one_line(init_hint)}`)") from None
    except IsADirectoryError:
        raise ConfigError(f"{name}: is a directory, expected {_a(what)} (.toml)") from None
    except BlockingIOError:
        raise ConfigError(f"{name}: cannot be read without waiting; give the path of {_a(what)} (.toml)") from None
    except OSError as exc:
        raise ConfigError(f"{name}: cannot read the {what} ({one_line(exc.strerror or str(exc))})") from None
    data = b"".join(chunks)
    if len(data) > limit:  # it grew after it was looked at, or it says it is empty (/proc)
        raise ConfigError(_too_large(name, None, what, limit))
    return data


def read_toml(path: str | Path, what: str, init_hint: str, limit: int = MAX_INPUT_BYTES) -> dict[str, Any]:
    """Parse a TOML file; every failure is a one-line :class:`ConfigError` naming the file.

    Parameters
    ----------
    path : str or Path
        The file.
    what : str
        What the file is, for messages, e.g. ``"system file"``.
    init_hint : str
        The command that writes an example, e.g. ``"dathc init system.toml"``.
    limit : int
        Largest size accepted [bytes] (:data:`MAX_INPUT_BYTES`).

    Raises
    ------
    ConfigError
        Missing, unreadable, not a regular file, larger than ``limit`` (see
        :func:`read_input`) or not UTF-8; malformed TOML (with line and column); nested too deeply;
        an integer with more digits than Python converts.
    """
    p = Path(path)
    name = show_path(p)
    data = read_input(p, what, init_hint, limit)
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{name}: not a UTF-8 text file (expected a TOML {what})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{name}: malformed TOML: {one_line(str(exc))}") from None
    except RecursionError:
        raise ConfigError(f"{name}: malformed TOML: arrays or tables nested too deeply") from None
    except ValueError as exc:  # an integer beyond Python's digit limit for int(str)
        msg = "an integer has too many digits" if "digits" in str(exc) else one_line(str(exc))
        raise ConfigError(f"{name}: malformed TOML: {msg}; write large values with an exponent and a unit") from None
