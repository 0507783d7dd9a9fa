"""Issue 14, item 18: ``studio run --broker`` whose robot dies mid-task ends at once, offline,
with a non-zero exit code (a real Mosquitto, a real ``studio robot`` killed with SIGKILL)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import paho.mqtt.client as mqtt
import pytest

from studio.kinematic import kinematic_cell
from studio.remote.broker import terminate
from studio.remote.protocol import Topics

pytestmark = pytest.mark.mqtt

SCRIPT = [
    {"say": "pick the red cube and put it in the box"},
    {"confirm": True},
    {"confirm": True},
    {"say": "go"},
    {"wait": 30},
]


def test_run_with_a_robot_killed_mid_task_ends_offline_at_once(broker, tmp_path):
    script = tmp_path / "s.jsonl"
    script.write_text("\n".join(json.dumps(x) for x in SCRIPT) + "\n")
    robot = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "robot", "--broker", broker.url, "--cell", "dies",
         "--quiet"],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    grasped: list[bytes] = []
    watcher = mqtt.Client(mqtt.CallbackAPIVersion.VERSION2, client_id="watcher")
    watcher.on_message = lambda _c, _u, m: (
        grasped.append(m.payload) if b"grasped" in m.payload else None
    )
    watcher.connect("127.0.0.1", broker.port)
    watcher.subscribe(Topics("dies").of("event"), qos=1)
    watcher.loop_start()
    run = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "run", str(script), "--broker", broker.url,
         "--cell", "dies"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env={**os.environ},
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while not grasped and time.monotonic() < deadline and run.poll() is None:
            time.sleep(0.05)
        assert grasped, "the robot never grasped"
        robot.send_signal(signal.SIGKILL)
        killed = time.monotonic()
        out, err = run.communicate(timeout=120)
        took = time.monotonic() - killed
    finally:
        watcher.loop_stop()
        terminate(robot)
        if run.poll() is None:
            run.kill()
    doc = json.loads(out)
    said = " ".join(t["text"] for t in doc["transcript"] if t["who"] == "robot")
    assert "offline" in said, said
    assert doc["execution"]["status"] in ("offline", "error") and "offline" in json.dumps(
        doc["execution"]
    )
    assert run.returncode == 1, err
    # the last will comes after 1.5 x the 5 s keep-alive; the rest of the script is not waited
    # out on a dead robot (the old run waited 376 s and exited 0)
    assert took < 20, took


def test_a_broker_restart_mid_task_does_not_abort_the_execution(broker):
    from test_mqtt import robot_process, stop_process

    from studio.cli.run import parse_script, play
    from studio.engine.session import Session
    from studio.remote.client import connect_robot
    from studio.scene import load_scene

    proc = robot_process(broker, "restart")
    session = None
    try:
        scene = load_scene()
        session = Session(
            scene,
            connect_robot(broker.url, "restart", scene, timeout=30).cell,
            ghost_cell=kinematic_cell,
        )
        play(session, parse_script("\n".join(json.dumps(x) for x in SCRIPT[:3])))
        assert session.dialogue_state == "Execute"
        session.say("go")
        session.advance(1.0)
        assert session.execution is not None
        broker.restart()
        for _ in range(1200):
            session.advance(0.05)
            if session.execution is None:
                break
        outcome = session.execution_outcome
        assert outcome is not None and outcome["status"] == "success", session.transcript[-4:]
        assert session.dialogue_state == "Done"
    finally:
        if session is not None:
            session.cell.close()
        stop_process(proc)
