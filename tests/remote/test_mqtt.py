"""The robot behind a real Mosquitto broker: a whole task, and every fault of issue 7.

Each test starts its own broker on a free loopback port (never the system
service). Simulated robots run at ``TIME_SCALE`` x real time so a pick-and-place
takes seconds; everything on the wire is as with a real-time robot.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

import paho.mqtt.client as mqtt
import pytest
from waiting import wait_until

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.remote.broker import Broker, free_port, terminate
from studio.remote.client import MqttRobot, RobotUnavailable, connect_robot
from studio.remote.protocol import PayloadError, Topics, decode, encode
from studio.remote.server import RobotServer
from studio.robot import Command, CommandResult, run_to_completion
from studio.scene import DEFAULT_SCENE, Scene, load_scene
from studio.sim.robot import SimRobot
from studio.ur10.model import HOME_JOINTS

pytestmark = pytest.mark.mqtt

TIME_SCALE = 4.0
FAR = (1.2, -1.6, 1.6, -1.571, -1.571, 0.0)  # a joint target a couple of seconds away
NEAR = (0.3, -1.9, 1.9, -1.571, -1.571, 0.0)


# ----- fixtures and helpers -----------------------------------------------------------


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene(DEFAULT_SCENE)


@pytest.fixture
def serve(broker: Broker, scene: Scene) -> Iterator[Callable[[str], RobotServer]]:
    """Start in-thread robot servers by cell name; all stopped afterwards."""
    servers: list[RobotServer] = []

    def start(cell: str) -> RobotServer:
        twins, fixed = [t.id for t in scene.twins], [t.id for t in scene.twins if t.static]
        robot = SimRobot(scene)
        servers.append(
            RobotServer(
                robot.cell, broker.url, cell, twins, fixed=fixed, time_scale=TIME_SCALE
            ).start()
        )
        return servers[-1]

    yield start
    for s in servers:
        s.stop()


@pytest.fixture
def studio(broker: Broker, scene: Scene) -> Iterator[Callable[..., MqttRobot]]:
    """Connected clients by cell name; all closed afterwards."""
    clients: list[MqttRobot] = []

    def connect(cell: str, timeout: float = 10.0) -> MqttRobot:
        clients.append(connect_robot(broker.url, cell, scene, timeout=timeout))
        return clients[-1]

    yield connect
    for c in clients:
        c.close()


class Raw:
    """A bare paho client, to play a misbehaving peer by hand."""

    def __init__(self, broker: Broker, subscribe: str | None = None) -> None:
        self.messages: list[tuple[str, bytes]] = []
        self.c = mqtt.Client(
            mqtt.CallbackAPIVersion.VERSION2, client_id=f"raw-{time.monotonic_ns()}"
        )
        self.c.on_message = lambda _c, _u, m: self.messages.append((m.topic, m.payload))
        self.c.connect("127.0.0.1", broker.port)
        if subscribe:
            self.c.subscribe(subscribe, qos=1)
        self.c.loop_start()
        time.sleep(0.2)

    def send(self, topic: str, payload: bytes | dict[str, Any], retain: bool = False) -> None:
        data = encode(payload, 10**9) if isinstance(payload, dict) else payload
        self.c.publish(topic, data, qos=1, retain=retain).wait_for_publish(2)

    def close(self) -> None:
        self.c.loop_stop()
        self.c.disconnect()


def run(robot: MqttRobot, command: Command, timeout: float = 20.0) -> CommandResult:
    return run_to_completion(robot.cell, command, step=1 / 60, timeout=timeout)


def joints_near(robot: MqttRobot, target: tuple[float, ...], tol: float = 0.02) -> bool:
    return max(abs(a - b) for a, b in zip(robot.state().joints, target, strict=True)) < tol


def robot_process(
    broker: Broker, cell: str, time_scale: float = TIME_SCALE
) -> subprocess.Popen[bytes]:
    cmd = [sys.executable, "-m", "studio.cli", "robot", "--broker", broker.url, "--cell", cell,
           "--time-scale", str(time_scale), "--quiet"]  # fmt: skip
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)


def stop_process(proc: subprocess.Popen[bytes]) -> None:
    terminate(proc)


# ----- the whole task -----------------------------------------------------------------


def test_pick_and_place_through_mqtt_succeeds(serve, studio, scene: Scene) -> None:
    serve("cell1")
    robot = studio("cell1")
    task = PickPlace.with_defaults(scene, "red_cube", "box")
    outcome = run_blocking(robot.cell, Execution(robot.cell, scene, task), timeout=60)
    assert outcome.status == "success", outcome.message
    assert outcome.placed_in == "box"
    kinds = [e["kind"] for e in robot.events()]
    assert "grasped" in kinds and "arrived" in kinds
    assert robot.resting_in("red_cube") == "box"
    robot.reset()  # a query: the cell as the scene file describes it
    wait_until(lambda: robot.resting_in("red_cube") == "table", 2, "the cube back on the table")
    assert joints_near(robot, HOME_JOINTS)


def test_the_state_stream_keeps_coming(serve, studio) -> None:
    """30 fresh states arrive, each later in robot time (the rate itself, 30 Hz or more, is
    measured in bench/mqtt_latency.py: no test asserts a wall-clock time)."""
    serve("rate")
    robot = studio("rate")
    t0 = robot.state().time
    seen = {t0}

    def fresh() -> bool:
        seen.add(robot.state().time)
        return len(seen) >= 30

    wait_until(fresh, 30, "30 distinct robot states")
    assert max(seen) > t0


# ----- faults -----------------------------------------------------------------------------


def test_robot_killed_mid_motion_goes_offline_and_a_new_robot_carries_on(broker: Broker) -> None:
    proc = robot_process(broker, "kill", time_scale=1.0)
    robot: MqttRobot | None = None
    try:
        robot = connect_robot(broker.url, "kill", load_scene(DEFAULT_SCENE), timeout=30)
        assert run(robot, Command("open")).status == "ok"
        taught = robot.submit(Command("move_joints", joints=FAR, speed=0.3))
        wait_until(lambda: robot.state().busy, 5, "the motion to start")
        proc.kill()
        proc.wait()
        res = wait_until(lambda: robot.result(taught), 5, "the pending command's result")
        assert res.status == "offline" and "offline" in res.message
        assert robot.state().online is False
        offline = robot.submit(Command("open"))
        assert robot.result(offline).status == "offline"  # at once, nothing waits
        assert robot.result(taught) == res  # nothing lost: the one result stays
        proc = robot_process(broker, "kill")
        assert robot.wait_online(30), "the client did not see the new robot"
        again = run(robot, Command("move_joints", joints=NEAR))
        assert again.status == "ok", again.message
        assert joints_near(robot, NEAR)
    finally:
        stop_process(proc)
        if robot is not None:
            robot.close()


def test_broker_restart_both_sides_reconnect(broker: Broker, serve, studio) -> None:
    server = serve("phoenix")
    robot = studio("phoenix")
    in_flight = robot.submit(Command("move_joints", joints=FAR))
    broker.restart()
    assert wait_until(lambda: server.link.connected, 10, "the robot to reconnect")
    assert robot.wait_online(10), "the studio did not reconnect"
    res = wait_until(lambda: robot.result(in_flight), 10, "the in-flight command's result")
    assert res.status == "ok", res.message
    after = run(robot, Command("move_joints", joints=NEAR))
    assert after.status == "ok", after.message
    assert joints_near(robot, NEAR)


def test_no_answer_in_time_is_a_clear_timeout(broker: Broker) -> None:
    topics, raw = Topics("ghost"), Raw(broker)
    presence = {"session": "ghost1", "role": "robot", "state": "ONLINE"}
    raw.send(topics.of("connection"), presence, retain=True)  # says online, but nobody serves
    robot = MqttRobot(broker.url, "ghost", timeout=0.5)
    try:
        wait_until(lambda: robot.online, 5, "the retained presence")
        cid = robot.submit(Command("close", force=20.0))
        assert robot.result(cid) is None
        robot.advance(0.7)
        res = robot.result(cid)
        assert res is not None and res.status == "timeout"
        assert "no answer" in res.message and "0.5 s" in res.message and "ghost" in res.message
        with pytest.raises(RobotUnavailable, match="no answer"):
            robot.reset()  # a query of the robot's world model
    finally:
        robot.close()
        raw.close()


def test_duplicate_and_stale_messages_are_ignored(broker: Broker, serve, studio) -> None:
    server = serve("dup")
    robot = studio("dup")
    topics, raw = Topics("dup"), Raw(broker, subscribe=Topics("dup").of("result"))
    cid = robot.submit(Command("move_joints", joints=NEAR))
    first = wait_until(lambda: robot.result(cid), 10, "the result")
    assert first.status == "ok"
    # a second result for the same id (say, a redelivery) changes nothing
    fake = {"session": server.session, "id": f"{robot.client}:{cid}", "status": "error",
            "message": "fake", "held": None}  # fmt: skip
    raw.send(topics.of("result"), fake)
    # a state from the past (old sequence number) is not taken
    bogus = {"session": server.session, "joints": [9.0] * 6, "tcp": {"position": [0, 0, 9], "wxyz": [1, 0, 0, 0]},
             "gripper_width": 0.0, "gripper_closed": True, "held": None, "busy": False, "time": 0.0, "active": []}  # fmt: skip
    raw.send(topics.of("state"), encode(bogus, 1))
    time.sleep(0.3)
    assert robot.result(cid) == first
    assert robot.state().joints[0] != 9.0 and robot.ignored >= 2
    # the same command id twice: the stored result again, not executed twice (the raw
    # client announces itself as a studio first: a robot obeys only studios it has seen)
    online = {"session": "raw", "role": "studio", "state": "ONLINE"}
    raw.send(topics.studio_connection("raw"), online, retain=True)
    time.sleep(0.3)
    raw.messages.clear()
    raw.send(
        topics.of("command"),
        {"id": "raw:1", "client": "raw", "kind": "move_joints", "joints": list(FAR)},
    )
    wait_until(lambda: len(raw.messages) == 1, 10, "the raw command's result")
    raw.send(
        topics.of("command"),
        {"id": "raw:1", "client": "raw", "kind": "move_joints", "joints": list(HOME_JOINTS)},
    )
    wait_until(lambda: len(raw.messages) == 2, 5, "the repeated result")
    one, two = (json.loads(p) for _, p in raw.messages)
    assert one == two and one["status"] == "ok"
    time.sleep(0.5)
    assert joints_near(robot, FAR), "the duplicate was executed"
    raw.close()


GARBAGE: list[bytes] = [
    b"not json at all",
    b"\xff\xfe\x00",
    b"[1, 2, 3]",
    b'{"version": "teachin-mqtt/1", "seq": "one", "stamp": -1, "id": 5}',
    b'{"version": "teachin-mqtt/1", "seq": 1, "stamp": 1, "id": "x:1", "client": "x", "kind": "move", "pose": {"position": [NaN, 0, 0], "wxyz": [1, 0, 0, 0]}}',
    b'{"version": "teachin-mqtt/1", "seq": 1, "stamp": 1, "id": "x:2", "client": "x", "kind": "fly"}',
    b"{" + b'"a":' * 1000 + b"1" + b"}" * 1000,
    b'{"pad": "' + b"x" * 1_000_000 + b'"}',
]


def test_malformed_payloads_on_every_topic_are_logged_and_dropped(
    broker: Broker, serve, studio, caplog
) -> None:
    server = serve("junk")
    robot = studio("junk")
    topics, raw = Topics("junk"), Raw(broker)
    kinds = ["command", "query", "result", "state", "event", "connection", "answer"]
    for topic in [*(topics.of(k) for k in kinds), topics.studio_connection("someone")]:
        for payload in GARBAGE:
            raw.send(topic, payload)
    wait_until(lambda: server.link.dropped >= 3 * len(GARBAGE), 5, "the server to drop the garbage")
    wait_until(lambda: robot.link.dropped >= 5 * len(GARBAGE), 5, "the client to drop the garbage")
    assert "dropped a message" in caplog.text
    assert robot.online
    res = run(robot, Command("move_joints", joints=NEAR))
    assert res.status == "ok", res.message
    assert robot.cell.reachable(robot.state().tcp) is True
    raw.close()


def test_a_valid_command_the_robot_cannot_build_gets_an_error_result(serve, studio) -> None:
    serve("bad")
    robot = studio("bad")
    cid = robot.submit(Command("move", pose=None))
    res = wait_until(lambda: robot.result(cid), 5, "the result")
    assert res.status == "error" and "pose" in res.message


def test_two_cells_on_one_broker_each_studio_talks_to_its_own_robot(serve, studio) -> None:
    serve("left")
    serve("right")
    left, right = studio("left"), studio("right")
    a = left.submit(Command("move_joints", joints=FAR))
    b = right.submit(Command("move_joints", joints=NEAR))
    wait_until(lambda: left.result(a) and right.result(b), 15, "both results")
    assert left.result(a).status == right.result(b).status == "ok"
    assert joints_near(left, FAR) and joints_near(right, NEAR)
    assert left.result(b) is None and right.result(a) is None


# ----- starting up ---------------------------------------------------------------------------


def test_connect_robot_says_why_it_cannot(broker: Broker) -> None:
    with pytest.raises(RobotUnavailable, match="no robot online for cell 'nobody'.*studio robot"):
        connect_robot(broker.url, "nobody", load_scene(DEFAULT_SCENE), timeout=1.0)
    with pytest.raises(RobotUnavailable, match="cannot reach the MQTT broker"):
        connect_robot(
            f"mqtt://127.0.0.1:{free_port()}", "nobody", load_scene(DEFAULT_SCENE), timeout=1.0
        )


def test_robot_cli_keeps_retrying_an_unreachable_broker_and_stops_on_sigterm() -> None:
    url = f"mqtt://127.0.0.1:{free_port()}"
    proc = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "robot", "--broker", url, "--cell", "lonely"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    lines: list[str] = []
    reader = threading.Thread(
        target=lambda: lines.extend(ln.decode() for ln in proc.stderr), daemon=True
    )
    reader.start()
    try:
        wait_until(
            lambda: any("cannot reach the MQTT broker" in ln for ln in lines), 20, "the warning"
        )
        assert proc.poll() is None, "it gave up instead of retrying"
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=10) == 0


def test_decode_checks_size_syntax_and_schema() -> None:
    good = encode({"session": "s", "id": "c:1", "ok": True, "message": ""}, 3)
    assert decode("answer", good)["seq"] == 3
    for bad in (b"{", b'{"seq": NaN}', b"x" * 300_000, encode({"id": 1}, 1)):
        with pytest.raises(PayloadError):
            decode("answer", bad)


def test_a_studio_that_vanishes_mid_motion_gets_its_motion_stopped(
    broker: Broker, serve, studio
) -> None:
    serve("deadman")
    observer = studio("deadman")
    topics = Topics("deadman")
    c = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="vanishing-studio")
    will = encode({"session": "vanishing", "role": "studio", "state": "CONNECTIONBROKEN"}, 0)
    c.will_set(topics.studio_connection("vanishing"), will, qos=1, retain=True)
    c.connect("127.0.0.1", broker.port)
    c.loop_start()
    online = {"session": "vanishing", "role": "studio", "state": "ONLINE"}
    c.publish(topics.studio_connection("vanishing"), encode(online, 0), qos=1, retain=True)
    slow = {
        "id": "vanishing:1",
        "client": "vanishing",
        "kind": "move_joints",
        "joints": list(FAR),
        "speed": 0.1,
    }
    c.publish(topics.of("command"), encode(slow, 1), qos=1).wait_for_publish(2)
    wait_until(lambda: observer.state().busy, 5, "the motion to start")
    c.loop_stop()
    c.socket().close()  # gone without a DISCONNECT: the broker sends the last will
    stopped = wait_until(
        lambda: [e for e in observer.events() if e["kind"] == "stopped" and e["command"] == "vanishing:1"],
        10, "the robot to stop the vanished studio's motion",
    )  # fmt: skip
    assert stopped[0]["message"] == "stopped on request"
    wait_until(lambda: not observer.state().busy, 2, "the state stream to show the arm still")
    assert not joints_near(observer, FAR)
