"""The MQTT robot on a broker with no ACL (issue 22, defects 2 and 7).

A retained ``move_joints`` on the command topic moved the arm at every start of
``studio robot``; a command from a client no studio presence vouches for was run;
duplicate detection forgot everything on a restart; and a flood of valid commands
silenced the state stream for seconds. A real Mosquitto and real ``studio robot``
processes; the attacker is a bare paho client.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import paho.mqtt.client as mqtt
import pytest
from waiting import wait_until

from studio.remote.broker import Broker, terminate
from studio.remote.client import STATE_SILENCE, connect_robot
from studio.remote.protocol import Topics, encode
from studio.scene import load_scene

pytestmark = [pytest.mark.mqtt, pytest.mark.timeout(240)]

FAR = [1.2, -1.6, 1.6, -1.571, -1.571, 0.0]
NEAR = [0.3, -1.9, 1.9, -1.571, -1.571, 0.0]


def robot_process(broker: Broker, cell: str, state_dir: Path) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "robot", "--broker", broker.url, "--cell", cell,
         "--time-scale", "4", "--quiet"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ, "TEACHIN_STATE": str(state_dir)},
    )  # fmt: skip


class Peer:
    """A bare paho client: it hears what it subscribes to, with the arrival time."""

    def __init__(self, broker: Broker, subscribe: tuple[str, ...] = ()) -> None:
        self.heard: list[tuple[float, str, dict]] = []
        self.lock = threading.Lock()
        self.c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id=f"peer-{time.time_ns()}")
        self.c.max_queued_messages_set(0)
        self.c.on_message = self._heard
        self.c.connect("127.0.0.1", broker.port)
        self.c.loop_start()
        for topic in subscribe:
            self.c.subscribe(topic, qos=1)
        time.sleep(0.3)

    def _heard(self, _c, _u, m) -> None:
        try:
            data = json.loads(m.payload)
        except ValueError:
            return
        with self.lock:
            self.heard.append((time.monotonic(), m.topic, data))

    def send(self, topic: str, body: dict, retain: bool = False, qos: int = 1) -> None:
        info = self.c.publish(topic, encode(body, 10**9), qos=qos, retain=retain)
        if qos:
            info.wait_for_publish(2)

    def results(self, wire_id: str) -> list[dict]:
        with self.lock:
            return [d for _, t, d in self.heard if t.endswith("/result") and d["id"] == wire_id]

    def close(self) -> None:
        self.c.loop_stop()
        self.c.disconnect()


def command(wire_id: str, client: str, joints: list[float]) -> dict:
    return {"id": wire_id, "client": client, "kind": "move_joints", "pose": None,
            "joints": joints, "force": None, "speed": 1.0, "until_contact": False,
            "linear": False, "watch_held": None}  # fmt: skip


def present(peer: Peer, topics: Topics, client: str) -> None:
    """Announce a studio the way MqttRobot does (retained, on its own connection topic)."""
    body = {"session": client, "role": "studio", "state": "ONLINE"}
    peer.send(topics.studio_connection(client), body, retain=True)


def distance(a, b) -> float:
    return max(abs(x - y) for x, y in zip(a, b, strict=True))


def test_a_retained_command_is_not_run_at_start_up(broker, tmp_path):
    topics = Topics("boot")
    attacker = Peer(broker)
    present(attacker, topics, "evil")  # even with a presence: retained commands are old news
    attacker.send(topics.of("command"), command("evil-1", "evil", FAR), retain=True)
    robot = robot_process(broker, "boot", tmp_path)
    try:
        studio = connect_robot(broker.url, "boot", load_scene(), timeout=60)
        try:
            time.sleep(3.0)  # at time scale 4 the planted move would be over by now
            assert distance(studio.state().joints, FAR) > 0.3
        finally:
            studio.close()
    finally:
        attacker.close()
        terminate(robot)
        assert "Traceback" not in (robot.stderr.read() if robot.stderr else "")


def test_a_command_from_no_present_studio_is_refused_with_a_reason(broker, tmp_path):
    topics = Topics("vouch")
    robot = robot_process(broker, "vouch", tmp_path)
    attacker = Peer(broker, (topics.of("result"),))
    try:
        studio = connect_robot(broker.url, "vouch", load_scene(), timeout=60)
        try:
            start = studio.state().joints
            attacker.send(topics.of("command"), command("stranger-1", "stranger", FAR))
            (result,) = wait_until(lambda: attacker.results("stranger-1"), 10, "the refusal")
            assert result["status"] == "error" and "no studio" in result["message"]
            time.sleep(1.0)
            assert distance(studio.state().joints, start) < 1e-3
        finally:
            studio.close()
    finally:
        attacker.close()
        terminate(robot)


def test_a_command_id_run_before_a_restart_is_not_run_again(broker, tmp_path):
    topics = Topics("ledger")
    peer = Peer(broker, (topics.of("result"), topics.of("state")))
    present(peer, topics, "p1")
    robot = robot_process(broker, "ledger", tmp_path)
    try:
        wait_until(
            lambda: any(t.endswith("/state") for _, t, _ in list(peer.heard)), 60, "the robot"
        )
        peer.send(topics.of("command"), command("p1-move-1", "p1", NEAR))
        (first,) = wait_until(lambda: peer.results("p1-move-1"), 60, "the first result")
        assert first["status"] == "ok", first
        terminate(robot)
        robot = robot_process(broker, "ledger", tmp_path)
        studio = connect_robot(broker.url, "ledger", load_scene(), timeout=60)
        try:
            before = studio.state().joints
            peer.send(topics.of("command"), command("p1-move-1", "p1", FAR))  # the same id
            wait_until(lambda: len(peer.results("p1-move-1")) >= 2, 10, "the answer again")
            time.sleep(2.0)
            assert distance(studio.state().joints, before) < 1e-3  # not run a second time
            again = peer.results("p1-move-1")[-1]
            assert again["status"] == first["status"]
        finally:
            studio.close()
    finally:
        peer.close()
        terminate(robot)


FLOODER = """
import json, sys, time
import paho.mqtt.client as mqtt
from studio.remote.protocol import encode
port, topic, seconds = int(sys.argv[1]), sys.argv[2], float(sys.argv[3])
c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="flooder")
c.max_queued_messages_set(0)
c.connect("127.0.0.1", port)
c.loop_start()
body = {"client": "f1", "kind": "move_joints", "pose": None, "joints": JOINTS, "force": None,
        "speed": 1.0, "until_contact": False, "linear": False, "watch_held": None}
start, n = time.monotonic(), 0
while time.monotonic() - start < seconds:
    c.publish(topic, encode({"id": f"f1-{n}", **body}, n + 1), qos=0)
    n += 1
time.sleep(0.5)
c.loop_stop()
print(n, flush=True)
""".replace("JOINTS", json.dumps(NEAR))


def test_a_flood_of_commands_never_silences_the_state_stream(broker, tmp_path):
    topics = Topics("flood")
    robot = robot_process(broker, "flood", tmp_path)
    listener = Peer(broker, (topics.of("state"), topics.of("result")))
    try:
        studio = connect_robot(broker.url, "flood", load_scene(), timeout=60)
        present(listener, topics, "f1")
        time.sleep(0.5)
        start = time.monotonic()
        flood = subprocess.run(
            [sys.executable, "-c", FLOODER, str(broker.port), topics.of("command"), "5"],
            capture_output=True, text=True, timeout=60,
            env={**os.environ, "PYTHONPATH": str(Path(__file__).resolve().parents[2])},
        )  # fmt: skip
        end = time.monotonic()

        def refusals() -> list[dict]:  # results queue behind QoS 1's in-flight window: late
            with listener.lock:
                return [d for _, tp, d in listener.heard
                        if tp.endswith("/result") and "too many commands" in d["message"]]  # fmt: skip

        wait_until(refusals, 30, "a refusal saying why")
        with listener.lock:
            states = [t for t, topic, _ in listener.heard if topic.endswith("/state")]
            results = [d for _, topic, d in listener.heard if topic.endswith("/result")]
        sent = int(flood.stdout.split()[-1])
        assert sent > 5000, flood.stderr
        gaps = [b - a for a, b in zip(states, states[1:], strict=False) if start <= a <= end]
        # a studio marks a robot offline after STATE_SILENCE (2 s) without a state: the flood
        # made it 10 s; the bar is that silence itself (what a studio acts on), not a speed
        assert gaps and max(gaps) < STATE_SILENCE, (
            max(gaps, default=None),
            len(states),
            sent,
        )
        assert studio.online
        assert all(r["status"] == "error" for r in refusals())
        assert len(results) < sent  # the excess was refused or dropped, not run
        studio.close()
    finally:
        listener.close()
        terminate(robot)
        assert "Traceback" not in (robot.stderr.read() if robot.stderr else "")
