"""The teaching session with its robot behind a real Mosquitto broker, in another process."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_mqtt import robot_process, stop_process

from studio.cli.run import parse_script, play
from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.remote.broker import Broker
from studio.remote.client import connect_robot
from studio.scene import load_scene
from studio.task.model import Param

pytestmark = pytest.mark.mqtt
SESSIONS = Path(__file__).parents[1] / "data" / "sessions"


def remote_session(broker: Broker, cell: str) -> Session:
    scene = load_scene()
    return Session(
        scene, connect_robot(broker.url, cell, scene, timeout=30).cell, ghost_cell=kinematic_cell
    )


def test_scripted_teach_and_run_passes_unchanged_over_mqtt(broker):
    proc = robot_process(broker, "cellA")
    session = None
    try:
        session = remote_session(broker, "cellA")
        play(session, parse_script((SESSIONS / "paper_sentence.jsonl").read_text()))
        doc = session.docs.result_json()
        expected = json.loads((SESSIONS / "paper_sentence.expected.json").read_text())["expect"]
        assert doc["state"] == expected["state"], doc["transcript"]
        assert doc["confirmations"] == expected["confirmations"]
        assert doc["params"]["object"] == "red_cube" and doc["params"]["destination"] == "box"
        assert doc["execution"]["status"] == "success" and doc["execution"]["placed_in"] == "box"
    finally:
        if session is not None:
            session.cell.close()
        stop_process(proc)


def test_robot_killed_mid_motion_keeps_the_task_and_carries_on(broker):
    proc = robot_process(broker, "cellB")
    session = None
    try:
        session = remote_session(broker, "cellB")
        play(
            session,
            parse_script(
                "\n".join((SESSIONS / "paper_sentence.jsonl").read_text().splitlines()[:4])
            ),
        )
        assert session.dialogue_state == "Execute"
        session.say("go")
        session.advance(1.0)
        proc.kill()
        proc.wait()
        for _ in range(120):  # the pending command ends ``offline`` (after OFFLINE_GRACE at most)
            session.advance(0.05)
            said = any("offline" in t.text for t in session.transcript if t.who == "robot")
            if said and session.execution is None:
                break
        assert any("offline" in t.text for t in session.transcript if t.who == "robot")
        assert (
            session.state.memory[Param.O] == "red_cube" and session.state.memory[Param.D] == "box"
        )
        assert session.execution is None
        proc = robot_process(broker, "cellB")  # a robot comes back (a fresh cell: objects at home)
        for _ in range(400):
            session.advance(0.05)
            if session.cell.state().online and any(
                "back online" in t.text for t in session.transcript
            ):
                break
        assert any("back online" in t.text for t in session.transcript)
        session.say("go")
        for _ in range(1200):
            session.advance(0.05)
            if session.execution is None and session.execution_outcome:
                break
        assert session.execution_outcome["status"] == "success", session.transcript[-3:]
    finally:
        if session is not None:
            session.cell.close()
        stop_process(proc)


def test_studio_run_with_broker_flag(broker, tmp_path):
    """`studio run SCRIPT --broker ... --cell ...`: the same script, the same result document."""
    import subprocess
    import sys

    proc = robot_process(broker, "cellC")
    try:
        out = tmp_path / "result.json"
        run = subprocess.run(
            [sys.executable, "-m", "studio.cli", "run", str(SESSIONS / "paper_sentence.jsonl"),
             "--broker", broker.url, "--cell", "cellC", "--result", str(out)],
            capture_output=True, text=True, timeout=240,
        )  # fmt: skip
        assert run.returncode == 0, run.stderr
        doc = json.loads(out.read_text())
        assert doc["state"] == "Done" and doc["execution"]["placed_in"] == "box"
    finally:
        stop_process(proc)


def test_serve_and_run_with_no_robot_say_so_clearly(broker, tmp_path):
    import subprocess
    import sys

    for args in (["serve", "--port", "0"], ["run", str(SESSIONS / "paper_sentence.jsonl")]):
        proc = subprocess.run(
            [sys.executable, "-m", "studio.cli", *args, "--broker", broker.url, "--cell", "nobody"],
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
        assert proc.returncode == 2, proc.stderr
        assert "nobody" in proc.stderr and "Traceback" not in proc.stderr
