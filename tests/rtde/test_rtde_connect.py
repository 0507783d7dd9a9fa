"""``--ur HOST`` against peers that are not a UR controller, over real loopback sockets.

ur-rtde's constructors wait forever on a peer that accepts and never answers (and hold
the GIL meanwhile): the studio's own probe (:mod:`studio.rtde.probe`) must turn a silent
peer, a garbage peer and a closed port into one error line, on ``run``, ``serve`` and
``robot``. Each peer listens on its own loopback address (127.0.0.N), on the controller's
real ports, so that tests running side by side do not meet.
"""

from __future__ import annotations

import random
import socket
import struct
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator

import pytest

from studio.paths import ROOT
from studio.rtde.probe import (
    DASHBOARD_PORT,
    RTDE_PORT,
    ControllerUnreachable,
    probe_controller,
)

GARBAGE = b"HTTP/1.1 400 Bad Request\r\n\r\n" + bytes(range(256))


class Peer:
    """Listeners on one loopback address that answer each connection with ``reply(port)``."""

    def __init__(self, host: str, replies: dict[int, bytes | None]) -> None:
        self.host, self.replies = host, replies
        self.sockets: list[socket.socket] = []
        for port in replies:
            srv = socket.socket()
            srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            srv.bind((host, port))
            srv.listen(8)
            self.sockets.append(srv)
            threading.Thread(target=self._serve, args=(srv, port), daemon=True).start()

    def _serve(self, srv: socket.socket, port: int) -> None:
        while True:
            try:
                conn, _ = srv.accept()
            except OSError:
                return
            self.sockets.append(conn)  # kept open: a silent peer stays connected
            reply = self.replies[port]
            if reply:
                conn.sendall(reply)

    def close(self) -> None:
        for s in self.sockets:
            s.close()


def _free_loopback() -> str:
    """A loopback address with nothing on the controller's ports (Linux routes 127/8 to lo)."""
    for _ in range(50):
        host = f"127.0.{random.randint(1, 254)}.{random.randint(2, 254)}"
        probe = socket.socket()
        try:
            probe.bind((host, RTDE_PORT))
            return host
        except OSError:
            continue
        finally:
            probe.close()
    pytest.skip("no free loopback address")


@pytest.fixture()
def peer() -> Iterator[Callable[[str], str]]:
    made: list[Peer] = []

    def make(kind: str) -> str:
        host = _free_loopback()
        if kind == "closed":
            return host
        replies = {
            "silent": {RTDE_PORT: None, DASHBOARD_PORT: None},
            "garbage": {RTDE_PORT: GARBAGE, DASHBOARD_PORT: GARBAGE},
            "rtde-only": {RTDE_PORT: struct.pack(">HBB", 4, ord("V"), 1), DASHBOARD_PORT: None},
            "controller": {
                RTDE_PORT: struct.pack(">HBB", 4, ord("V"), 1),
                DASHBOARD_PORT: b"Connected: Universal Robots Dashboard Server\n",
            },
        }[kind]
        made.append(Peer(host, replies))
        return host

    yield make
    for p in made:
        p.close()


@pytest.mark.parametrize(
    "kind, reason",
    [
        ("closed", "nothing listens on"),
        ("silent", "accepted the connection but did not answer"),
        ("garbage", "answered, but not as a UR controller's RTDE interface"),
        ("rtde-only", f":{DASHBOARD_PORT} (dashboard) accepted the connection but did not"),
    ],
)
def test_the_probe_ends_in_one_line_for_a_peer_that_is_not_a_controller(peer, kind, reason):
    host = peer(kind)
    with pytest.raises(ControllerUnreachable) as err:
        probe_controller(host, timeout=1.0)
    assert reason in str(err.value) and "\n" not in str(err.value)


def test_the_probe_passes_a_peer_that_speaks_both_protocols(peer):
    probe_controller(peer("controller"), timeout=2.0)


COMMANDS = {
    "run": ["run", "tests/data/sessions/paper_sentence.jsonl"],
    "serve": ["serve", "--port", "0"],
    "robot": ["robot", "--broker", "mqtt://127.0.0.1:1", "--cell", "c1"],
}


@pytest.mark.parametrize(
    "command, kind",
    [("run", "silent"), ("serve", "silent"), ("robot", "silent"), ("run", "garbage")],
)
def test_ur_on_a_peer_that_never_answers_is_one_error_line(peer, command, kind):
    """Before the probe, the silent peer made these hang forever with no output."""
    host = peer(kind)
    res = subprocess.run(
        [sys.executable, "-m", "studio.cli", *COMMANDS[command], "--ur", host],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert lines[0].startswith(f"studio {command}: error: cannot connect to the UR-10 at {host}")
