"""``dathc serve``: the web checker, a page and a JSON API on this machine (docs/web.md)."""

from __future__ import annotations

import argparse
import socket

EXAMPLE = """examples:
  dathc serve                        http://127.0.0.1:8000/ on this machine only
  dathc serve --port 8080 --workers 4
  dathc serve --host 0.0.0.0         every address of this machine: the office network can reach it
  dathc serve --port 0               a free port, printed"""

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
    p.set_defaults(func=run)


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
        sock.listen(128)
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
    sock = _listen(args.host, args.port)
    try:
        import uvicorn

        from dathc.web.app import create_app

        host, port = sock.getsockname()[:2]
        shown = f"[{host}]" if ":" in host else host
        config = uvicorn.Config(
            create_app(args.workers, args.queue),
            log_config=None,
            log_level="warning",
            access_log=False,
            timeout_graceful_shutdown=5,
        )
        print(f"dathc serve: the web checker at http://{shown}:{port}/ ({args.workers} workers; Ctrl-C stops it)")
        if host in ("0.0.0.0", "::"):
            print(
                f"dathc serve: listening on every address of this machine, e.g. http://{socket.gethostname()}:{port}/"
            )
        import sys

        sys.stdout.flush()
        uvicorn.Server(config).run(sockets=[sock])
    finally:
        sock.close()
    return 0
