"""Issue 14, items 12 and 13: ``studio serve``'s port and host, and a restart right after Ctrl-C."""

from __future__ import annotations

import os
import re
import socket
import subprocess
import sys
import time

import pytest

from studio.cli import serve


def studio_serve(*args: str, env: dict[str, str] | None = None, timeout: float = 60):
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", "serve", "--robot", "kinematic", *args],
        capture_output=True, text=True, timeout=timeout, env=env,
    )  # fmt: skip


@pytest.mark.parametrize(
    "args, why",
    [
        (["--port", "99999"], "must be from 0 to 65535"),
        (["--port", "-1"], "must be from 0 to 65535"),
        (["--host", "192.0.2.1"], "not an address of this machine"),
        (["--host", "no-such-host.invalid"], "not an address or a known host name"),
    ],
)
def test_a_bad_port_or_host_is_one_clear_line(args, why):
    proc = studio_serve(*args)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and why in lines[0] and "already in use" not in lines[0]


def time_wait_port() -> int:
    """A loopback port whose listener is gone and whose last connection is in TIME-WAIT."""
    listener = socket.socket()
    listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    listener.bind(("127.0.0.1", 0))
    listener.listen()
    port = listener.getsockname()[1]
    client = socket.create_connection(("127.0.0.1", port))
    conn, _ = listener.accept()
    conn.close()  # the server side closes first: it is the one left in TIME-WAIT
    time.sleep(0.1)
    client.close()
    listener.close()
    return port


def test_a_port_in_time_wait_is_free_to_the_probe_as_to_the_server(monkeypatch):
    port = time_wait_port()
    plain = socket.socket()
    with pytest.raises(OSError):  # what the old probe did: a false "in use"
        plain.bind(("127.0.0.1", port))
    plain.close()
    assert serve.port_free("127.0.0.1", port)
    assert serve.choose_port("127.0.0.1", port) == port
    monkeypatch.setattr(serve, "DEFAULT_PORT", port)  # without --port: stays on its port
    assert serve.choose_port("127.0.0.1", None) == port


def test_a_port_in_use_is_still_refused():
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert not serve.port_free("127.0.0.1", port)
        proc = studio_serve("--port", str(port))
        assert proc.returncode == 2 and "already in use" in proc.stderr


def test_serve_restarts_on_its_port_right_after_ctrl_c(tmp_path):
    env = {**os.environ, "TEACHIN_CACHE": str(tmp_path)}
    port = time_wait_port()
    proc = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "serve", "--robot", "kinematic", "--port", str(port)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    try:
        line = ""
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline and "Teach-in Studio" not in line:
            line = proc.stdout.readline()
            if not line:
                break
        assert re.search(rf"http://127\.0\.0\.1:{port}\b", line), (line, proc.stderr.read())
    finally:
        proc.terminate()
        proc.wait(20)


@pytest.mark.parametrize(
    ("host", "url"),
    [
        ("127.0.0.1", "http://127.0.0.1:8080"),
        ("0.0.0.0", "http://127.0.0.1:8080"),
        ("::1", "http://[::1]:8080"),
        ("::", "http://[::1]:8080"),
        ("studio.local", "http://studio.local:8080"),
    ],
)
def test_the_printed_address_can_be_opened(host: str, url: str) -> None:
    assert serve.url_for(host, 8080) == url
