"""Is a UR controller answering at HOST? Asked with a deadline, before ur-rtde is.

ur-rtde's constructors have no timeout of their own and hold the GIL while they wait: a
peer that accepts on port 30004 and never answers blocks ``RTDEReceiveInterface(host)``
forever, and a thread with a deadline cannot help (the waiting thread never lets the
others run; measured). So the studio speaks the first words of both protocols the
constructors speak, itself, each socket with the time left of one deadline
(:data:`CONNECT_TIMEOUT`), and only then lets ur-rtde connect:

- RTDE (port 30004): ``RTDE_REQUEST_PROTOCOL_VERSION`` (package type ``V``, version 2),
  answered by a 4-byte package of type ``V``;
- the dashboard server (port 29999), which greets every client with a line
  ``Connected: Universal Robots Dashboard Server``.

Nothing listening, a silent peer and a peer that answers something else each end in
one :class:`ControllerUnreachable` line within the deadline.
"""

from __future__ import annotations

import socket
import struct
import time

#: Seconds the whole probe may take (the issue's bound is 5 s).
CONNECT_TIMEOUT = 4.0
RTDE_PORT = 30004
DASHBOARD_PORT = 29999
_VERSION_REQUEST = struct.pack(">HBH", 5, ord("V"), 2)
_GREETING = b"Connected: Universal Robots Dashboard Server"


class ControllerUnreachable(RuntimeError):
    """No UR controller answers at the host: the one-line reason."""


def probe_controller(host: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Return when both interfaces answer as a UR controller's do; else raise
    :class:`ControllerUnreachable` within ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    with _connect(host, RTDE_PORT, "RTDE", deadline) as rtde:
        rtde.sendall(_VERSION_REQUEST)
        reply = _receive(rtde, 3, host, RTDE_PORT, "RTDE", deadline)
        size, kind = struct.unpack(">HB", reply)
        if kind != ord("V") or size != 4:
            raise ControllerUnreachable(
                f"{host}:{RTDE_PORT} answered, but not as a UR controller's RTDE interface"
            )
    with _connect(host, DASHBOARD_PORT, "dashboard", deadline) as dash:
        line = _receive(dash, len(_GREETING), host, DASHBOARD_PORT, "dashboard", deadline)
        if line != _GREETING:
            raise ControllerUnreachable(
                f"{host}:{DASHBOARD_PORT} answered, but not as a UR controller's dashboard server"
            )


def _left(deadline: float) -> float:
    return max(0.05, deadline - time.monotonic())


def _connect(host: str, port: int, what: str, deadline: float) -> socket.socket:
    try:
        sock = socket.create_connection((host, port), timeout=_left(deadline))
    except TimeoutError:
        raise ControllerUnreachable(
            f"no answer from {host}:{port} ({what}) within {CONNECT_TIMEOUT:g} s"
        ) from None
    except ConnectionRefusedError:
        raise ControllerUnreachable(
            f"nothing listens on {host}:{port} ({what}): is the controller on and on this network?"
        ) from None
    except OSError as exc:
        raise ControllerUnreachable(f"{host}:{port} ({what}): {exc.strerror or exc}") from None
    sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    return sock


def _receive(
    sock: socket.socket, n: int, host: str, port: int, what: str, deadline: float
) -> bytes:
    """Exactly ``n`` bytes before the deadline (fewer: the peer is silent or hung up)."""
    data = b""
    try:
        while len(data) < n:
            sock.settimeout(_left(deadline))
            chunk = sock.recv(n - len(data))
            if not chunk:
                raise ControllerUnreachable(
                    f"{host}:{port} ({what}) closed the connection without answering"
                )
            data += chunk
    except TimeoutError:
        raise ControllerUnreachable(
            f"{host}:{port} ({what}) accepted the connection but did not answer "
            f"within {CONNECT_TIMEOUT:g} s"
        ) from None
    except OSError as exc:
        raise ControllerUnreachable(f"{host}:{port} ({what}): {exc.strerror or exc}") from None
    return data
