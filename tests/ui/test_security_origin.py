"""Issue 14, item 6: only the studio's own page may drive ``studio serve``.

A real ``studio serve`` process; a raw WebSocket client and raw HTTP requests with
foreign ``Origin`` and ``Host`` headers; and a real Chromium page served by a second
local HTTP server on another port that opens a WebSocket to the studio.
"""

from __future__ import annotations

import http.server
import os
import re
import socket
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import viser
import websockets.exceptions
import websockets.sync.client

from studio.ui.origin_guard import OriginPolicy, normalize_origin

SUBPROTOCOL = f"viser-v{viser.__version__}"


class Served:
    def __init__(self, tmp: Path, *args: str) -> None:
        env = {**os.environ, "TEACHIN_CACHE": str(tmp / "cache")}
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "studio.cli", "serve", "--port", "0", "--robot", "kinematic",
             "--autosave", str(tmp / "a.json"), *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
        )  # fmt: skip
        deadline = time.monotonic() + 90
        self.port = 0
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            if m := re.search(r"at http://127\.0\.0\.1:(\d+)", line):
                self.port = int(m.group(1))
                return
        self.stop()
        raise AssertionError(f"studio serve did not start: {self.proc.stderr.read()}")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            self.proc.wait(20)


@pytest.fixture(scope="module")
def studio(tmp_path_factory) -> Iterator[Served]:
    s = Served(tmp_path_factory.mktemp("origin"))
    yield s
    s.stop()


def ws_connect(port: int, origin: str | None):
    headers = {} if origin is None else {"Origin": origin}
    return websockets.sync.client.connect(
        f"ws://127.0.0.1:{port}",
        subprotocols=[SUBPROTOCOL],
        additional_headers=headers,
        open_timeout=10,
    )


def http_status(port: int, host: str, upgrade_origin: str | None = None) -> int:
    """One raw HTTP request with exactly these headers; its status code."""
    lines = ["GET / HTTP/1.1", f"Host: {host}"]
    if upgrade_origin is not None:
        lines += ["Upgrade: websocket", "Connection: Upgrade", "Sec-WebSocket-Version: 13",
                  "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==", f"Origin: {upgrade_origin}"]  # fmt: skip
    with socket.create_connection(("127.0.0.1", port), timeout=10) as s:
        s.sendall(("\r\n".join(lines) + "\r\n\r\n").encode())
        status = s.recv(200).split(b"\r\n", 1)[0]
    return int(status.split()[1])


def test_a_raw_client_with_a_foreign_origin_is_refused(studio):
    with pytest.raises(websockets.exceptions.InvalidStatus) as info:
        ws_connect(studio.port, "http://evil.example:8000")
    assert info.value.response.status_code == 403
    assert b"not the studio's own page" in info.value.response.body


@pytest.mark.parametrize("origin", [None, "http://127.0.0.1:{port}", "http://localhost:{port}"])
def test_the_studios_own_page_and_programs_without_an_origin_connect(studio, origin):
    with ws_connect(studio.port, None if origin is None else origin.format(port=studio.port)) as ws:
        assert ws.subprotocol == SUBPROTOCOL
        ws.recv(timeout=10)  # viser talks to it


def test_dns_rebinding_a_foreign_host_is_refused(studio):
    p = studio.port
    assert http_status(p, f"127.0.0.1:{p}") == 200
    assert http_status(p, f"localhost:{p}") == 200
    assert http_status(p, f"rebound.evil.example:{p}") == 403
    assert http_status(p, f"127.0.0.1:{p + 1}") == 403
    assert http_status(p, f"rebound.evil.example:{p}", f"http://rebound.evil.example:{p}") == 403
    # same host, another port's page (another local web app): refused
    assert http_status(p, f"127.0.0.1:{p}", f"http://127.0.0.1:{p + 1}") == 403


def test_the_policy_for_all_interfaces_and_allowed_origins():
    from websockets.datastructures import Headers
    from websockets.http11 import Request

    def req(host: str, origin: str | None = None) -> Request:
        h = Headers([("Host", host)])
        if origin:
            h["Upgrade"], h["Origin"] = "websocket", origin
        return Request("/", h)

    anyif = OriginPolicy.for_server("0.0.0.0")
    assert anyif.refusal(req("192.168.1.7:8080", "http://192.168.1.7:8080"), 8080) is None
    assert anyif.refusal(req("evil.example:8080"), 8080) is not None
    proxied = OriginPolicy.for_server("127.0.0.1", ["https://Studio.Example"])
    assert proxied.refusal(req("studio.example", "https://studio.example"), 8080) is None
    assert proxied.refusal(req("127.0.0.1:8080", "https://other.example"), 8080) is not None
    assert normalize_origin("HTTP://LocalHost:8080/") == "http://localhost:8080"
    with pytest.raises(ValueError):
        normalize_origin("javascript:alert(1)")


def test_a_bad_allow_origin_is_one_line_exit_2(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "serve", "--allow-origin", "not an origin"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert proc.returncode == 2 and "studio serve: error: origin" in proc.stderr


WS_SCRIPT = """
const ws = new WebSocket("ws://127.0.0.1:%d", ["%s"]);
ws.onopen = () => { document.title = "open"; };
ws.onerror = () => { if (document.title !== "open") document.title = "refused"; };
"""
EVIL_PAGE = (
    "<!doctype html><html><head><title>waiting</title></head><body><script>"
    + WS_SCRIPT
    + "</script></body></html>"
)


class _Page(http.server.BaseHTTPRequestHandler):
    page = b""

    def do_GET(self):  # noqa: N802 - http.server's name
        self.send_response(200)
        self.send_header("Content-Type", "text/html")
        self.end_headers()
        self.wfile.write(self.page)

    def log_message(self, *args):
        pass


def _evil_site(studio_port: int) -> tuple[http.server.HTTPServer, int]:
    handler = type("Evil", (_Page,), {"page": (EVIL_PAGE % (studio_port, SUBPROTOCOL)).encode()})
    site = http.server.HTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=site.serve_forever, daemon=True).start()
    return site, site.server_address[1]


@pytest.mark.browser
def test_a_page_on_another_origin_cannot_open_the_studio_in_a_real_browser(studio, tmp_path):
    from conftest_browser import chromium

    site, site_port = _evil_site(studio.port)
    try:
        with chromium() as context:
            page = context.new_page()
            page.goto(f"http://127.0.0.1:{site_port}/")
            page.wait_for_function("document.title !== 'waiting'", timeout=20_000)
            assert page.title() == "refused"
            # the control: the studio's own page opens the same WebSocket
            page.goto(f"http://127.0.0.1:{studio.port}/")
            page.evaluate(WS_SCRIPT % (studio.port, SUBPROTOCOL))
            page.wait_for_function("document.title === 'open'", timeout=20_000)
        # allowed by name: the same foreign page connects
        allowed = Served(tmp_path, "--allow-origin", f"http://127.0.0.1:{site_port}")
        try:
            site.RequestHandlerClass.page = (EVIL_PAGE % (allowed.port, SUBPROTOCOL)).encode()
            with chromium() as context:
                page = context.new_page()
                page.goto(f"http://127.0.0.1:{site_port}/")
                page.wait_for_function("document.title !== 'waiting'", timeout=20_000)
                assert page.title() == "open"
        finally:
            allowed.stop()
    finally:
        site.shutdown()
