"""``dathc serve``: the web checker, a page and a JSON API on this machine (docs/web.md)."""

from __future__ import annotations

import argparse
import ipaddress
import socket
import sys

from dathc.cli import exitcodes

EXAMPLE = """examples:
  dathc serve                        http://127.0.0.1:8000/ on this machine only
  dathc serve --port 8080 --workers 4
  dathc serve --host 0.0.0.0 --allow-remote --allow-host rig-pc.example.org
                                     every address of this machine: the office network can reach it
  dathc serve --port 0               a free port, printed
""" + exitcodes.for_command("the server stopped cleanly")

FD_RESERVE = 128
"""File descriptors kept for the server itself beyond its connections (workers, pipes, files)."""

DEFAULT_PORT = 8000
"""Port of ``dathc serve`` unless ``--port`` says otherwise."""


def register(sub: argparse._SubParsersAction) -> None:  # type: ignore[type-arg]
    from dathc.web.limits import DEFAULT_QUEUE, DEFAULT_WORKERS

    p = sub.add_parser(
        "serve",
        help="serve the web checker: check designs and simulate rigs in a browser",
        description="Serve the web checker: a page that checks 2N diameters against the overspeed-descent "
        "constraint as you type, simulates one of the paper's rigs or your system file in worker processes, "
        "and shows the curves, the events and a moving drawing of the cylinder and beam; beside it a JSON API "
        "(described at /openapi.json). Listens on this machine only unless --host says otherwise. The page "
        "needs no internet. Ctrl-C stops it.",
        epilog=EXAMPLE,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1, this machine only)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT, help=f"port (default: {DEFAULT_PORT}; 0: a free one)")
    p.add_argument(
        "--workers",
        type=int,
        default=DEFAULT_WORKERS,
        metavar="N",
        help=f"worker processes for simulations (default: {DEFAULT_WORKERS})",
    )
    p.add_argument(
        "--queue",
        type=int,
        default=DEFAULT_QUEUE,
        metavar="N",
        help=f"simulations that may wait for a worker; one more is answered 503 (default: {DEFAULT_QUEUE})",
    )
    p.add_argument(
        "--allow-remote",
        action="store_true",
        help="allow a --host that other machines can reach (0.0.0.0, a network address): the web checker has "
        "no login, so do that only on a network you trust",
    )
    p.add_argument(
        "--allow-host",
        action="append",
        default=[],
        metavar="NAME",
        help="a further host name (or address) the page may be opened by, e.g. this machine's name on the "
        "network; requests naming any other host are refused (400). Repeatable",
    )
    from dathc.web.limits import MAX_CONNECTIONS

    p.add_argument(
        "--max-connections",
        type=int,
        default=MAX_CONNECTIONS,
        metavar="N",
        help=f"open connections at most; one more closes the oldest that is still sending its headers "
        f"(default: {MAX_CONNECTIONS}, fewer where the process may open fewer files)",
    )
    p.set_defaults(func=run)


def is_loopback(host: str) -> bool:
    """True when every address ``host`` names is a loopback address (this machine only). Resolves
    the name (no connection is made); a name that does not resolve is left to :func:`_listen`."""
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError, OSError):
        return True
    addresses = {ipaddress.ip_address(str(info[4][0]).split("%")[0]) for info in infos}
    return bool(addresses) and all(a.is_loopback for a in addresses)


def open_files() -> int:
    """How many files this process may open: the soft limit, raised to the hard limit (at most
    65536) where it is lower, so that connections do not run out of descriptors."""
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return 1024
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    want = 65536 if hard == resource.RLIM_INFINITY else min(hard, 65536)
    if soft != resource.RLIM_INFINITY and soft < want:
        try:
            resource.setrlimit(resource.RLIMIT_NOFILE, (want, hard))
            soft = want
        except (ValueError, OSError):
            pass
    return 65536 if soft == resource.RLIM_INFINITY else int(soft)


def allowed_hosts(host: str, extra: list[str]) -> list[str]:
    """Host names the server answers to besides the loopback names: ``--host`` (for a wildcard
    address, this machine's names) and every ``--allow-host``."""
    names = list(extra)
    if host in ("0.0.0.0", "::", ""):
        names.append(socket.gethostname())
    else:
        names.append(f"[{host}]" if ":" in host else host)
    return [n for n in names if n]


def _listen(host: str, port: int) -> socket.socket:
    """A listening TCP socket on ``host:port``.

    Raises
    ------
    OSError
        One line naming the option: an unknown host, a port in use or not allowed.
    """
    try:
        family, kind, proto, _, address = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except (socket.gaierror, UnicodeError) as exc:
        raise OSError(f"--host {host}: not an address of this machine ({exc})") from None
    sock = socket.socket(family, kind, proto)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
        sock.listen(1024)
    except OSError as exc:
        sock.close()
        why = "in use (is another server running?)" if exc.errno == 98 else (exc.strerror or str(exc))
        raise OSError(f"--port {port}: cannot listen on {host}:{port}: {why}; choose another --port") from None
    return sock


def run(args: argparse.Namespace) -> int:
    if not 0 <= args.port <= 65535:
        raise ValueError(f"--port: {args.port} must lie in 0-65535")
    if not 1 <= args.workers <= 64:
        raise ValueError(f"--workers: {args.workers} must lie in 1-64")
    if not 0 <= args.queue <= 1000:
        raise ValueError(f"--queue: {args.queue} must lie in 0-1000")
    if not 1 <= args.max_connections <= 65536:
        raise ValueError(f"--max-connections: {args.max_connections} must lie in 1-65536")
    for name in args.allow_host:
        if not name.strip() or any(c in name for c in "/ ,\t\n"):
            raise ValueError(f"--allow-host: {name!r} is not a host name (give one name or address, no port)")
    if not args.allow_remote and not is_loopback(args.host):
        raise ValueError(
            f"--host {args.host}: other machines can reach that address, and the web checker has no login: "
            "anyone who reaches it could run simulations; add --allow-remote to serve a network you trust, "
            "or leave --host out (127.0.0.1, this machine only)"
        )
    connections = max(1, min(args.max_connections, open_files() - FD_RESERVE))
    sock = _listen(args.host, args.port)
    try:
        import uvicorn

        from dathc.web.app import create_app
        from dathc.web.server import guarded_protocol

        host, port = sock.getsockname()[:2]
        shown = f"[{host}]" if ":" in host else host
        config = uvicorn.Config(
            create_app(args.workers, args.queue, hosts=allowed_hosts(args.host, args.allow_host)),
            http=guarded_protocol(connections),
            h11_max_incomplete_event_size=16 * 1024,
            timeout_keep_alive=5,
            log_config=None,
            log_level="warning",
            access_log=False,
            timeout_graceful_shutdown=5,
        )
        print(f"dathc serve: the web checker at http://{shown}:{port}/ ({args.workers} workers; Ctrl-C stops it)")
        if not is_loopback(host):
            where = "every address of this machine" if host in ("0.0.0.0", "::") else f"{host}"
            print(
                f"dathc serve: WARNING: listening on {where} with no login (--allow-remote): anyone who reaches "
                f"it can use it, e.g. http://{socket.gethostname()}:{port}/",
                file=sys.stderr,
            )
        sys.stdout.flush()
        uvicorn.Server(config).run(sockets=[sock])
    finally:
        sock.close()
    return 0
