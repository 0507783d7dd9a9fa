"""Issue 14, items 15, 16 and 19: sessions that wedged, and ``studio run``'s exit codes."""

from __future__ import annotations

import json

import pytest
from cells import new_session, robot_lines, settle
from command import studio

from studio.engine.session import Session
from studio.task.model import Param, Phase

TEACH = ["pick the red cube and put it in the box"]


def teach(s: Session, text: str = TEACH[0]) -> None:
    s.say(text)
    s.advance(1.5)
    while s.dialogue_state == "Confirm":
        settle(s)
        s.confirm(True)
    assert s.dialogue_state == "Execute", robot_lines(s)[-3:]


def run_to_done(s: Session) -> None:
    s.say("go")
    settle(s)
    assert s.dialogue_state == "Done", robot_lines(s)[-3:]
    assert s.execution_outcome["status"] == "success"


@pytest.fixture()
def session(scene):
    s = new_session(scene)
    yield s
    s.cell.close()


def test_undo_after_a_finished_task_does_not_wedge_the_session(session):
    teach(session)
    run_to_done(session)
    session.say("undo")
    assert session.state.phase is Phase.DONE
    assert "That task is done" in robot_lines(session)[-1]
    # the next task is taught and runs: before the fix, undo left a phantom execute phase and
    # every new task was refused with "say stop first"
    teach(session, "pick the blue cube and put it in the tray")
    run_to_done(session)
    assert session.cell.world.resting_in("blue_cube") == "tray"


def test_undo_after_a_stopped_execution_stays_in_teaching(session):
    teach(session)
    session.say("go")
    session.advance(1.0)
    session.say("stop")
    settle(session)
    session.say("undo")
    assert session.state.phase is Phase.TEACH
    run_to_done(session)


@pytest.mark.parametrize("backend", ["kinematic", "sim"])
def test_start_over_while_carrying_lets_go_says_so_and_the_next_task_works(scene, backend):
    s = new_session(scene, backend)
    try:
        teach(s)
        s.say("go")
        t = 0.0
        while s.cell.gripper.state().held != "red_cube" and t < 60:
            s.advance(1 / 30)
            t += 1 / 30
        assert s.cell.gripper.state().held == "red_cube"
        s.advance(0.5)  # carrying it away
        s.reset()
        assert "let go of the red cube" in robot_lines(s)[-1]
        settle(s)
        grip = s.cell.gripper.state()
        assert grip.held is None and not grip.closed
        assert Param.O not in s.state.memory
        teach(s, "pick the blue cube and put it in the tray")
        run_to_done(s)
    finally:
        s.cell.close()


def write_script(path, lines):
    path.write_text("\n".join(json.dumps(line) for line in lines) + "\n")
    return path


@pytest.mark.parametrize(
    "lines, code, state",
    [
        (
            [
                {"say": "pick the red cube and put it in the box"},
                *[{"confirm": True}] * 2,
                {"say": "go"},
            ],
            0,
            "Done",
        ),
        ([{"say": "pick the red cube and put it in the box"}], 3, "Confirm"),
        (
            # stopped mid-execution: the last execution did not succeed
            [
                {"say": "pick the red cube and put it in the box"},
                *[{"confirm": True}] * 2,
                {"say": "go"},
                {"t": 12.0, "say": "stop"},
            ],
            None,
            None,
        ),
    ],
)
def test_run_exit_codes_tell_done_failed_and_unfinished(tmp_path, lines, code, state):
    script = write_script(tmp_path / "s.jsonl", lines)
    proc = studio("run", str(script), "--robot", "kinematic")
    doc = json.loads(proc.stdout)
    if code is None:  # stopped mid-execution: a failed run (stopped), never 0
        assert doc["execution"]["status"] == "error" and proc.returncode == 1, proc.stderr
        return
    assert proc.returncode == code, proc.stderr
    assert doc["state"] == state


def test_run_refuses_an_unwritable_result_before_running(tmp_path):
    script = write_script(tmp_path / "s.jsonl", [{"say": "pick the red cube"}])
    for bad in ("/nonexistent/o.json", str(tmp_path)):
        proc = studio("run", str(script), "--result", bad, "--robot", "kinematic", timeout=60)
        assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
        assert "studio run: error:" in proc.stderr and proc.stdout == ""
    proc = studio("run", str(script), "--export", "/nonexistent/t.json", "--robot", "kinematic")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


def test_run_writes_the_result_atomically(tmp_path):
    script = write_script(tmp_path / "s.jsonl", [{"say": "pick the red cube"}])
    out = tmp_path / "o.json"
    proc = studio("run", str(script), "--result", str(out), "--robot", "kinematic")
    assert proc.returncode == 3, proc.stderr
    assert json.loads(out.read_text())["state"] == "Confirm"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.json", "s.jsonl"]
