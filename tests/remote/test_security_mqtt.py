"""Issue 14, items 7 and 8: the MQTT robot obeys only the studio's user, over TLS if asked,
and no message kills ``studio robot`` or puts it into a fault loop.

A private Mosquitto with ``allow_anonymous false``, a password file (mosquitto_passwd)
and the ACL of docs/mqtt.md (studio.remote.broker.SECURE_ACL); a real ``studio robot``
process; the studio's side in this process.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import paho.mqtt.client as mqtt
import pytest

from studio.remote.broker import Broker, Tls, terminate
from studio.remote.client import RobotUnavailable, connect_robot
from studio.remote.link import BrokerAuth
from studio.remote.protocol import Topics, encode, parse_broker_url
from studio.robot import Command, run_to_completion
from studio.scene import load_scene

pytestmark = pytest.mark.mqtt

USERS = {"studio": "s3cret-studio", "robot": "s3cret-robot", "viewer": "just-looking"}
NEAR = (0.3, -1.9, 1.9, -1.571, -1.571, 0.0)


def creds(user: str) -> dict[str, str]:
    return {"TEACHIN_MQTT_USERNAME": user, "TEACHIN_MQTT_PASSWORD": USERS[user]}


@pytest.fixture()
def secure_broker() -> Iterator[Broker]:
    b = Broker(users=USERS).start()
    yield b
    b.close()


def robot_process(broker: Broker, cell: str, env: dict[str, str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "robot", "--broker", broker.url, "--cell", cell,
         "--time-scale", "4", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, **env},
    )  # fmt: skip


class Peer:
    """A bare paho client with a user name (or none): an attacker or a clumsy tool."""

    def __init__(self, broker: Broker, user: str | None, subscribe: str | None = None) -> None:
        self.messages: list[tuple[str, bytes]] = []
        self.refused: str | None = None
        self.connected = False
        self.c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id=f"peer-{time.time_ns()}")
        if user is not None:
            self.c.username_pw_set(user, USERS[user])
        self.c.on_message = lambda _c, _u, m: self.messages.append((m.topic, m.payload))
        self.c.on_connect = self._on_connect
        self.c.connect("127.0.0.1", broker.port)
        self.c.loop_start()
        deadline = time.monotonic() + 5
        while not (self.connected or self.refused) and time.monotonic() < deadline:
            time.sleep(0.02)
        if subscribe and self.connected:
            self.c.subscribe(subscribe, qos=1)
            time.sleep(0.2)

    def _on_connect(self, _c, _u, _f, reason, _p) -> None:
        if reason.is_failure:
            self.refused = str(reason)
        else:
            self.connected = True

    def send(self, topic: str, payload: bytes | dict, retain: bool = False) -> None:
        data = encode(payload, 10**9) if isinstance(payload, dict) else payload
        self.c.publish(topic, data, qos=1, retain=retain).wait_for_publish(2)

    def close(self) -> None:
        self.c.loop_stop()
        self.c.disconnect()


def foreign_command(joints) -> dict:
    return {"id": f"evil-{time.time_ns()}", "client": "evil", "kind": "move_joints", "pose": None,
            "joints": list(joints), "force": None, "speed": 1.0, "until_contact": False,
            "linear": False, "watch_held": None}  # fmt: skip


def test_robot_and_studio_work_with_credentials_and_nobody_else_gets_in(secure_broker, monkeypatch):
    scene = load_scene()
    robot = robot_process(secure_broker, "c1", creds("robot"))
    try:
        for k, v in creds("studio").items():
            monkeypatch.setenv(k, v)
        studio = connect_robot(secure_broker.url, "c1", scene, timeout=60)
        try:
            start = studio.state().joints
            # anonymous: refused at the door
            anon = Peer(secure_broker, None)
            assert anon.refused is not None and not anon.connected
            anon.close()
            # an authenticated user the ACL gives no write: a command and a forged OFFLINE
            viewer = Peer(secure_broker, "viewer")
            assert viewer.connected
            topics = Topics("c1")
            far = (1.2, -1.6, 1.6, -1.571, -1.571, 0.0)
            viewer.send(topics.of("command"), foreign_command(far))
            viewer.send(
                topics.of("connection"),
                {"session": "x", "role": "robot", "state": "OFFLINE"},
                retain=True,
            )
            viewer.close()
            time.sleep(1.5)
            assert max(abs(a - b) for a, b in zip(studio.state().joints, start, strict=True)) < 1e-3
            assert studio.online
            # the studio's own command goes through
            res = run_to_completion(studio.cell, Command("move_joints", joints=NEAR), 1 / 30, 30)
            assert res.status == "ok", res.message
        finally:
            studio.close()
        # a new studio still finds the robot online (no forged retained OFFLINE stuck)
        again = connect_robot(secure_broker.url, "c1", scene, timeout=20)
        again.close()
    finally:
        assert robot.poll() is None, robot.stderr.read() if robot.stderr else ""
        terminate(robot)


def test_a_wrong_password_is_one_clear_line(secure_broker, tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text('{"say": "pick the red cube"}\n')
    env = {**os.environ, "TEACHIN_MQTT_USERNAME": "studio", "TEACHIN_MQTT_PASSWORD": "wrong"}
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "run", str(script), "--broker", secure_broker.url],
        capture_output=True, text=True, timeout=60, env=env,
    )  # fmt: skip
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "refused the connection" in proc.stderr and "wrong" not in proc.stderr


def test_the_password_comes_from_a_file_and_never_from_the_url(tmp_path):
    pw = tmp_path / "pw"
    pw.write_text("from-a-file\n")
    auth = BrokerAuth.from_env(
        {"TEACHIN_MQTT_USERNAME": "u", "TEACHIN_MQTT_PASSWORD_FILE": str(pw)}
    )
    assert (auth.username, auth.password) == ("u", "from-a-file")
    with pytest.raises(ValueError, match="no user name or password in it"):
        parse_broker_url("mqtt://u:p@localhost:1883")
    assert parse_broker_url("mqtts://broker.example").port == 8883
    assert parse_broker_url("mqtts://broker.example").tls


def _self_signed(folder: Path) -> Tls:
    cert, key = folder / "cert.pem", folder / "key.pem"
    subprocess.run(
        ["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", str(key),
         "-out", str(cert), "-days", "1", "-subj", "/CN=localhost",
         "-addext", "subjectAltName=DNS:localhost,IP:127.0.0.1"],
        check=True, capture_output=True,
    )  # fmt: skip
    return Tls(cert, key)


def test_mqtts_with_a_ca_file_carries_a_command_and_an_untrusted_certificate_is_refused(
    tmp_path, monkeypatch
):
    tls = _self_signed(tmp_path)
    broker = Broker(users=USERS, tls=tls).start()
    robot = robot_process(
        broker, "tls1", {**creds("robot"), "TEACHIN_MQTT_CA_FILE": str(tls.certfile)}
    )
    try:
        for k, v in {**creds("studio"), "TEACHIN_MQTT_CA_FILE": str(tls.certfile)}.items():
            monkeypatch.setenv(k, v)
        studio = connect_robot(broker.url, "tls1", load_scene(), timeout=60)
        try:
            res = run_to_completion(studio.cell, Command("move_joints", joints=NEAR), 1 / 30, 30)
            assert res.status == "ok", res.message
        finally:
            studio.close()
        monkeypatch.delenv("TEACHIN_MQTT_CA_FILE")  # the self-signed certificate is not trusted
        with pytest.raises(RobotUnavailable):
            connect_robot(broker.url, "tls1", load_scene(), timeout=3).close()
    finally:
        terminate(robot)
        broker.close()


HUGE = "1" + "0" * 400


def test_no_message_kills_studio_robot_or_loops_its_faults(broker):
    robot = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "robot", "--broker", broker.url, "--cell", "tough",
         "--time-scale", "4", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    scene = load_scene()
    try:
        studio = connect_robot(broker.url, "tough", scene, timeout=60)
        peer = Peer(broker, None)
        topic = Topics("tough").of("command")
        header = '{"version": "teachin-mqtt/1", "seq": 5, "stamp": 1.0, '
        body = foreign_command([0.0] * 6)
        for joints in (f"[{HUGE}, 0, 0, 0, 0, 0]", "[1e400, 0, 0, 0, 0, 0]",
                       "[1e308, 1e308, 0, 0, 0, 0]", "[1e11, 0, 0, 0, 0, 0]",
                       "[1e5, 0, 0, 0, 0, 0]"):  # fmt: skip
            fields = {k: v for k, v in body.items() if k != "joints"}
            text = header + json.dumps(fields)[1:-1] + f', "joints": {joints}}}'
            peer.send(topic, text.encode())
        time.sleep(2.0)
        assert robot.poll() is None
        res = run_to_completion(studio.cell, Command("move_joints", joints=NEAR), 1 / 30, 30)
        assert res.status == "ok", res.message
        peer.close()
        studio.close()
    finally:
        alive = robot.poll() is None
        terminate(robot)
        err = robot.stderr.read() if robot.stderr else ""
        assert alive, err[-3000:]
        assert err.count("Traceback") == 0, err[-3000:]
        assert err.count("dropped a message") == 5, err[-3000:]
