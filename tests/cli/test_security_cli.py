"""Smaller defects of the second sweep (issue 22, defect 8).

- ``studio robot`` with a wrong password retried for ever; ``studio run`` exits 2.
- An Import task (or a Reset) from a second tab during execution stopped the
  running program silently.
- ``studio parse ... | head`` ended in a BrokenPipeError traceback.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from cells import new_session, settle

from studio.formats.script import Event
from studio.scene import load_scene

ROOT = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}
STUDIO = [sys.executable, "-m", "studio.cli"]


@pytest.mark.mqtt
@pytest.mark.timeout(120)
def test_studio_robot_with_a_wrong_password_is_one_line_and_exit_2(tmp_path):
    from studio.remote.broker import Broker

    broker = Broker(users={"robot": "right"}).start()
    try:
        env = {**ENV, "TEACHIN_MQTT_USERNAME": "robot", "TEACHIN_MQTT_PASSWORD": "wrong",
               "TEACHIN_STATE": str(tmp_path)}  # fmt: skip
        proc = subprocess.run(
            [*STUDIO, "robot", "--broker", broker.url, "--cell", "pw", "--quiet"],
            capture_output=True, text=True, timeout=90, env=env,
        )  # fmt: skip
    finally:
        broker.close()
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and "wrong" not in proc.stderr
    errors = [line for line in proc.stderr.splitlines() if "error" in line]
    assert len(errors) == 1 and "refused the connection" in errors[0], proc.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["parse", "--batch", "BATCH"],
        ["--help"],
        ["statechart", "--model"],
    ],
)
def test_a_closed_pipe_ends_every_command_quietly(tmp_path, args):
    batch = tmp_path / "b.jsonl"
    batch.write_text(
        "".join(json.dumps({"text": "pick up the red cube"}) + "\n" for _ in range(3000))
    )
    argv = [str(batch) if a == "BATCH" else a for a in args]
    producer = subprocess.Popen(
        [*STUDIO, *argv], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=ENV, cwd=ROOT
    )
    assert producer.stdout is not None
    producer.stdout.readline()
    producer.stdout.close()  # what `| head -1` does once it has its line
    _, err = producer.communicate(timeout=120)
    assert b"Traceback" not in err and b"BrokenPipe" not in err, err.decode()[-2000:]
    assert producer.returncode in (0, 141), producer.returncode


def running_session():
    session = new_session(load_scene())
    session.say("pick up the red cube and put it in the box")
    while session.dialogue_state == "Confirm":
        session.confirm(True)
    assert session.dialogue_state == "Execute"
    task = session.docs.export_task_json()
    session.run_task()
    for _ in range(20):
        session.advance(1 / 30)
    assert session.executor.execution is not None
    return session, task


@pytest.mark.parametrize("press", ["import", "reset"])
def test_an_import_or_reset_during_execution_stops_the_run_visibly(press):
    """It stopped the run silently; now "Stopped" is said in the transcript every tab shows,
    then the import loads its task (kept, not lost) or the reset starts over as asked."""
    session, task = running_session()
    try:
        other = {**task, "parameters": {**task["parameters"], "destination": {"value": "tray"}}}
        if press == "import":
            assert session.apply(Event(0.0, "import", json.dumps(other), None)) is None
        else:
            session.apply(Event(0.0, "press", "reset", None))
        assert session.executor.execution is None
        said = [t.text for t in session.transcript if t.who == "robot"][-2:]
        assert said[0].startswith("Stopped:") and "executing" in said[0], said
        assert session.execution_outcome is None or session.execution_outcome["status"] == "error"
        kept = session.docs.export_task_json()
        if press == "import":
            assert said[1].startswith("Task loaded") and kept is not None
            assert kept["parameters"]["destination"]["value"] == "tray"
        else:
            assert kept is None and "start over" in said[1]
        settle(session)
    finally:
        session.cell.close()
