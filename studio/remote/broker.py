"""A private Mosquitto broker on a free loopback port, for tests, the bench and trying things out.

Never the system service: each :class:`Broker` writes its own small config
(``listener PORT 127.0.0.1``, ``allow_anonymous true``, ``set_tcp_nodelay true``) into a temporary folder,
so a test can stop it and start it again on the same port to play a broker restart.
"""

from __future__ import annotations

import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

MOSQUITTO_CANDIDATES = ("/usr/sbin/mosquitto", "/usr/local/sbin/mosquitto")


class BrokerError(RuntimeError):
    """Mosquitto is missing or would not start; the message says what to do."""


def find_mosquitto() -> str:
    """The mosquitto executable, or a :class:`BrokerError` naming the package to install."""
    found = shutil.which("mosquitto") or next(
        (p for p in MOSQUITTO_CANDIDATES if Path(p).exists()), None
    )
    if found is None:
        raise BrokerError("mosquitto not found: install the Debian package 'mosquitto'")
    return found


def free_port() -> int:
    """A loopback port nobody listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def port_open(port: int, host: str = "127.0.0.1") -> bool:
    try:
        with socket.create_connection((host, port), timeout=0.2):
            return True
    except OSError:
        return False


def terminate(proc: subprocess.Popen, grace: float = 5.0) -> None:
    """SIGTERM, then SIGKILL after ``grace`` seconds; returns once the process is gone."""
    if proc.poll() is not None:
        return
    proc.terminate()
    try:
        proc.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()


class Broker:
    """One mosquitto process; ``start()``/``stop()`` may be repeated (same port each time)."""

    def __init__(self, port: int | None = None) -> None:
        self.port = port or free_port()
        self.executable = find_mosquitto()
        self._dir = Path(tempfile.mkdtemp(prefix="teachin-mosquitto-"))
        self.config = self._dir / "mosquitto.conf"
        # without set_tcp_nodelay, Nagle's algorithm adds ~40 ms to every QoS 1 round trip
        self.config.write_text(
            f"listener {self.port} 127.0.0.1\nallow_anonymous true\nset_tcp_nodelay true\n"
        )
        self.log = self._dir / "mosquitto.log"
        self._proc: subprocess.Popen[bytes] | None = None

    @property
    def url(self) -> str:
        return f"mqtt://127.0.0.1:{self.port}"

    def start(self, wait: float = 5.0) -> Broker:
        """Start mosquitto and wait until it accepts connections."""
        if self._proc is not None and self._proc.poll() is None:
            return self
        with self.log.open("ab") as log:
            self._proc = subprocess.Popen(
                [self.executable, "-c", str(self.config)], stdout=log, stderr=subprocess.STDOUT
            )
        deadline = time.monotonic() + wait
        while not port_open(self.port):
            if self._proc.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise BrokerError(f"mosquitto did not start on port {self.port}: {self.log_tail()}")
            time.sleep(0.02)
        return self

    def stop(self) -> None:
        """Terminate mosquitto (clients see their connection drop) and wait for it."""
        proc, self._proc = self._proc, None
        if proc is not None:
            terminate(proc)

    def restart(self) -> None:
        self.stop()
        self.start()

    @property
    def running(self) -> bool:
        return self._proc is not None and self._proc.poll() is None

    def log_tail(self, lines: int = 5) -> str:
        text = self.log.read_text(errors="replace") if self.log.exists() else ""
        return " | ".join(text.strip().splitlines()[-lines:]) or "(no log)"

    def close(self) -> None:
        self.stop()
        shutil.rmtree(self._dir, ignore_errors=True)

    def __enter__(self) -> Broker:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()
