"""Only the studio's own page may drive the studio: Origin and Host checks for viser's server.

Binding to 127.0.0.1 keeps other machines out, but not the person's own browser:
any web page it has open may open a WebSocket to ``ws://127.0.0.1:8080``
(cross-site WebSocket hijacking), and a DNS name rebound to 127.0.0.1 reaches it
under a foreign ``Host`` (DNS rebinding). viser 1.1 checks neither header, so
every request is checked here before viser sees it:

- the ``Host`` header must name this server: a loopback name or address when it
  listens on loopback, the address it listens on, any IP address or this
  machine's own name when it listens on all interfaces, with the port it
  listens on; or the host of an ``--allow-origin``;
- a WebSocket upgrade with an ``Origin`` header must come from the page this
  server served (the same ``host:port`` as its ``Host``, or a loopback name of
  this server with its port: ``localhost`` for ``127.0.0.1``) or from an origin
  named with ``--allow-origin``. Browsers always send ``Origin`` on a
  WebSocket; a program without one (a test client, a script on this machine) is
  not a page the person merely visited, so it is let through.

A refusal is an HTTP 403 with a one-line reason, before any viser message flows.

THE PATCH POINT. viser builds its ``websockets`` server inside
``ViserServer.__init__`` with its own ``process_request`` (its static file
server) and offers no hook. :func:`guarding` wraps
``websockets.asyncio.server.serve`` for the duration of that constructor so the
``process_request`` it is given runs :meth:`OriginPolicy.refusal` first and
viser's own after it. ``ViserServer()`` returns only once its server is bound,
so the wrapper is in place exactly for that one call. Checked against viser
1.1.1 / websockets 16; if a viser upgrade stops calling
``websockets.asyncio.server.serve``, ``tests/ui/test_security_origin.py`` fails.
"""

from __future__ import annotations

import http
import inspect
import ipaddress
import socket
import threading
from collections.abc import Awaitable, Callable, Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any
from urllib.parse import urlsplit

import websockets.asyncio.server as ws_server
from websockets.asyncio.server import ServerConnection
from websockets.datastructures import Headers
from websockets.http11 import Request, Response

LOOPBACK_NAMES = frozenset(("localhost", "127.0.0.1", "::1"))
ALL_INTERFACES = frozenset(("0.0.0.0", "::", ""))

ProcessRequest = Callable[[ServerConnection, Request], Response | None | Awaitable[Response | None]]


def normalize_origin(origin: str) -> str:
    """``HTTP://LocalHost:8080/`` -> ``http://localhost:8080``; :class:`ValueError` if not one."""
    parts = urlsplit(origin.strip())
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise ValueError(f"origin {origin!r}: expected http://HOST:PORT or https://HOST:PORT")
    host = f"[{parts.hostname}]" if ":" in parts.hostname else parts.hostname
    return f"{parts.scheme}://{host}" + (f":{parts.port}" if parts.port else "")


def split_host(value: str) -> tuple[str, int | None]:
    """A ``Host`` header (``name:port``, ``[::1]:port``) -> (lower-case host, port or None)."""
    parts = urlsplit(f"//{value.strip()}")
    try:
        port = parts.port
    except ValueError:
        port = -1  # a malformed port never matches
    return (parts.hostname or "").lower(), port


@dataclass
class OriginPolicy:
    """Which ``Host`` and ``Origin`` headers the studio on ``host`` accepts."""

    host: str
    allowed_origins: frozenset[str] = frozenset()
    #: names this machine answers to (its host name), filled in for all-interface servers
    own_names: frozenset[str] = field(default_factory=frozenset)
    refused: int = 0
    _lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    @staticmethod
    def for_server(host: str, allow_origins: Iterable[str] = ()) -> OriginPolicy:
        names: set[str] = set()
        if host in ALL_INTERFACES:
            names = {socket.gethostname().lower(), socket.getfqdn().lower()}
        return OriginPolicy(
            host.lower(), frozenset(normalize_origin(o) for o in allow_origins), frozenset(names)
        )

    def refusal(self, request: Request, port: int) -> str | None:
        """Why this request is refused, or None to let it through (to viser)."""
        host_header = request.headers.get("Host", "")
        name, host_port = split_host(host_header)
        origin = request.headers.get("Origin")
        allowed = {split_host(urlsplit(o).netloc) for o in self.allowed_origins}
        if (name, host_port) not in allowed and not (
            host_port == port and self._names_this_server(name)
        ):
            return f"Host {host_header!r} is not this studio"
        upgrade = request.headers.get("Upgrade", "").lower() == "websocket"
        if not upgrade or origin is None:
            return None
        try:
            normalized = normalize_origin(origin)
        except ValueError:
            return f"Origin {origin!r} is not a web origin"
        if normalized in self.allowed_origins:
            return None
        o_name, o_port = split_host(urlsplit(normalized).netloc)
        if (o_name, o_port) == (name, host_port):
            return None  # the page this server served
        if o_port == port and _is_local(o_name) and self._names_this_server(o_name):
            return None  # served by this server under another loopback name (localhost)
        return f"Origin {origin!r} is not the studio's own page (see --allow-origin)"

    def _names_this_server(self, name: str) -> bool:
        served = self.host
        if served in LOOPBACK_NAMES or _is_loopback(served):
            return name in LOOPBACK_NAMES or _is_loopback(name)
        if served in ALL_INTERFACES:
            return _is_ip(name) or name in LOOPBACK_NAMES or name in self.own_names
        return name == served

    def process_request(self, viser_process: ProcessRequest | None) -> ProcessRequest:
        """A ``process_request`` for ``websockets.serve``: this policy, then viser's own."""

        async def guarded(connection: ServerConnection, request: Request) -> Response | None:
            port = int(connection.local_address[1])
            why = self.refusal(request, port)
            if why is not None:
                with self._lock:
                    self.refused += 1
                body = f"refused: {why}\n".encode()
                headers = Headers(
                    [("Content-Type", "text/plain"), ("Content-Length", str(len(body)))]
                )
                return Response(http.HTTPStatus.FORBIDDEN, "Forbidden", headers, body)
            if viser_process is None:
                return None
            answer = viser_process(connection, request)
            return await answer if inspect.isawaitable(answer) else answer

        return guarded


def _is_local(name: str) -> bool:
    return name in LOOPBACK_NAMES or _is_loopback(name)


def _is_ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


def _is_loopback(name: str) -> bool:
    try:
        return ipaddress.ip_address(name).is_loopback
    except ValueError:
        return False


_patch_lock = threading.Lock()


@contextmanager
def guarding(policy: OriginPolicy) -> Iterator[None]:
    """While the block runs, every ``websockets.asyncio.server.serve`` applies ``policy``.

    Wrap exactly the ``viser.ViserServer(...)`` call (see the module docstring).
    """
    original = ws_server.serve

    def serve(*args: Any, process_request: ProcessRequest | None = None, **kwargs: Any) -> Any:
        return original(*args, process_request=policy.process_request(process_request), **kwargs)

    with _patch_lock:
        ws_server.serve = serve  # type: ignore[assignment,misc]  # the documented patch point
        try:
            yield
        finally:
            ws_server.serve = original  # type: ignore[misc]
