"""The web checker's connections: uvicorn's HTTP/1.1 protocol (h11) with two bounds of its own.

* **Header time.** A connection must send a request's headers within
  :data:`~dathc.web.limits.HEADER_TIMEOUT` seconds of opening (or of the end of its previous
  response); then it is closed. uvicorn closes a connection that sends nothing for
  ``timeout_keep_alive`` seconds, but not one that sends a byte now and then (slowloris).
* **Connections.** At most ``max_connections`` are open at once: one more closes the oldest
  connection that is still waiting for its headers, or, when every connection is busy with a
  request, is itself closed at once. The process never runs out of file descriptors, and a new
  request (``/api/health``, ``/api/check``) is answered while slow clients hold the rest.

Headers are bounded in size by h11 (``h11_max_incomplete_event_size``, 16 KiB by default); bodies by
:class:`dathc.web.app.RequestBody`.
"""

from __future__ import annotations

import asyncio
import time
from collections import OrderedDict
from typing import Any

from uvicorn.protocols.http.h11_impl import H11Protocol

from dathc.web import limits

__all__ = ["GuardedH11Protocol", "guarded_protocol"]


class GuardedH11Protocol(H11Protocol):
    """uvicorn's h11 protocol with a header deadline and a bound on open connections."""

    max_connections: int = limits.MAX_CONNECTIONS
    header_timeout: float = limits.HEADER_TIMEOUT

    _header_timer: asyncio.TimerHandle | None = None
    _waiting_cycle: Any = None
    _waiting_since: float | None = None

    def _queue(self) -> OrderedDict[GuardedH11Protocol, None]:
        """The server's connections in the order they began to wait for headers (oldest first;
        entries that no longer wait are skipped and dropped when met)."""
        found = getattr(self.server_state, "_dathc_waiting", None)
        if found is None:
            found = OrderedDict()
            self.server_state._dathc_waiting = found  # type: ignore[attr-defined]
        return found

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        if len(self.connections) >= self.max_connections:
            queue = self._queue()
            while queue:
                oldest, _ = queue.popitem(last=False)
                if oldest._waiting() and oldest in self.connections:
                    oldest.transport.abort()
                    self.connections.discard(oldest)
                    break
            else:
                transport.abort()
                return
        super().connection_made(transport)
        self._arm()

    def on_response_complete(self) -> None:
        self._arm()  # before a pipelined request may start its cycle
        super().on_response_complete()

    def connection_lost(self, exc: Exception | None) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
            self._header_timer = None
        self._waiting_since = None
        self._queue().pop(self, None)
        if self.transport is None:  # refused in connection_made
            return
        super().connection_lost(exc)

    def _waiting(self) -> bool:
        """True while the connection has no request in progress (it waits for headers)."""
        return self._waiting_since is not None and self.cycle is self._waiting_cycle

    def _arm(self) -> None:
        if self._header_timer is not None:
            self._header_timer.cancel()
        self._waiting_cycle, self._waiting_since = self.cycle, time.monotonic()
        queue = self._queue()
        queue[self] = None
        queue.move_to_end(self)
        self._header_timer = self.loop.call_later(self.header_timeout, self._header_deadline)

    def _header_deadline(self) -> None:
        self._header_timer = None
        if self._waiting() and self.transport is not None and not self.transport.is_closing():
            self.transport.abort()


def guarded_protocol(
    max_connections: int = limits.MAX_CONNECTIONS, header_timeout: float = limits.HEADER_TIMEOUT
) -> type[GuardedH11Protocol]:
    """The protocol class for ``uvicorn.Config(http=...)`` with these bounds.

    Parameters
    ----------
    max_connections : int
        Open connections at most (at least 1).
    header_timeout : float
        Seconds a connection may take to send a request's headers [s].
    """
    if max_connections < 1 or not header_timeout > 0:
        raise ValueError(f"max_connections: {max_connections} must be at least 1, header_timeout positive")
    attrs = {"max_connections": max_connections, "header_timeout": header_timeout}
    return type("BoundedH11Protocol", (GuardedH11Protocol,), attrs)
