"""Programs of several moves: taught in one utterance or several turns, run in order, exported
as teachin-program/1, replayed after the objects moved, exported as one state chart."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cells import new_session, robot_lines, settle
from command import studio

from studio.cli.run import parse_script, play
from studio.engine.session import Session
from studio.formats.autosave import read_autosave
from studio.formats.program_file import FORMAT, program_chart, program_from_json
from studio.formats.taskfile import TaskFileError
from studio.paths import ROOT
from studio.scene import load_scene

SESSIONS = Path(__file__).parents[1] / "data" / "sessions"


@pytest.fixture()
def session(scene):
    s = new_session(scene)
    yield s
    s.cell.close()


def teach_two(s: Session) -> None:
    """The issue's sentence, each new object and destination confirmed once."""
    s.say("put the red cube in the box and the blue cube in the tray")
    asked = []
    while s.dialogue_state == "Confirm":
        settle(s)
        asked.append(s.highlighted)
        s.confirm(True)
    assert asked == ["red_cube", "box", "blue_cube", "tray"]


def test_one_utterance_teaches_two_moves_and_runs_both(session):
    teach_two(session)
    assert session.dialogue_state == "Execute"
    assert "the red cube into the box, then the blue cube into the tray" in robot_lines(session)[-1]
    program = session.docs.export_program_json()
    assert program is not None and program["format"] == FORMAT and len(program["steps"]) == 2
    session.say("go")
    settle(session, 240)
    assert session.dialogue_state == "Done", robot_lines(session)
    assert session.cell.world.resting_in("red_cube") == "box"
    assert session.cell.world.resting_in("blue_cube") == "tray"
    assert robot_lines(session)[-1] == "The program is done: 2 steps carried out."


def test_stop_during_a_step_resumes_that_step_then_the_next(session):
    teach_two(session)
    session.say("go")
    for _ in range(60):
        session.advance(1 / 30)
    session.say("stop")
    settle(session)
    assert session.program.running == 0 and session.dialogue_state != "Done"
    session.say("go")
    settle(session, 240)
    assert session.cell.world.resting_in("red_cube") == "box"
    assert session.cell.world.resting_in("blue_cube") == "tray"


def test_do_the_same_with_in_a_later_turn(session):
    session.say("put the red cube in the box")
    while session.dialogue_state == "Confirm":
        settle(session)
        session.confirm(True)
    session.say("do the same with the blue cube")
    while session.dialogue_state == "Confirm":
        settle(session)
        session.confirm(True)
    program = session.program.program
    assert program is not None
    assert [(t.values["object"], t.values["destination"]) for t in program.steps] == [
        ("red_cube", "box"),
        ("blue_cube", "box"),
    ]


def test_all_the_cubes_is_confirmed_as_a_list_then_the_box_once(session):
    session.say("put all the cubes in the box")
    assert robot_lines(session)[-1] == "I'll move the red cube and the blue cube. OK?"
    session.say("yes")
    asked = []
    while session.dialogue_state == "Confirm":
        settle(session)
        asked.append(session.highlighted)
        session.confirm(True)
    assert asked == ["box"]  # the cubes were confirmed as a list; the box once, not per move
    program = session.program.program
    assert program is not None
    assert [t.values["object"] for t in program.steps] == ["red_cube", "blue_cube"]
    assert [t.values["destination"] for t in program.steps] == ["box", "box"]


def test_no_to_the_list_keeps_nothing(session):
    session.say("put all the cubes in the box")
    session.confirm(False)
    assert session.program.pending == [] and session.program.program is None
    assert "Param.O" not in str(session.state.memory)


def test_the_autosave_and_the_task_panel_show_the_whole_program(session, tmp_path):
    from studio.ui.panels import panel_model

    session.say("put the red cube in the box and the blue cube in the tray")
    settle(session)
    session.confirm(True)
    settle(session)
    session.confirm(True)  # the first move is taught: it is a step, the second is being taught
    assert session.docs.program_lines() == ["the red cube into the box", "(being taught)"]
    with session.lock:
        assert "**Program** (2 steps)" in panel_model(session).task
    path = tmp_path / "autosave.json"
    session.save_autosave(path)
    again = new_session(session.scene)
    try:
        again.load_autosave(path)
        assert [t.values["object"] for t in again.program.steps] == ["red_cube"]
    finally:
        again.cell.close()


def test_a_single_task_stays_a_single_task(session):
    session.say("pick up the red cube and put it in the box")
    while session.dialogue_state == "Confirm":
        settle(session)
        session.confirm(True)
    assert session.dialogue_state == "Execute"
    assert session.docs.export_program_json() is None and session.docs.program_lines() == []
    assert session.docs.result_json()["task"]["format"] == "teachin-task/1"
    assert "program_steps" not in session.docs.autosaved().to_json(session.scene)


def test_scripted_program_session_ends_with_both_placed(scene):
    s = new_session(load_scene(ROOT / "scenes" / "workbench.json"))
    try:
        play(s, parse_script((SESSIONS / "program_two_moves.jsonl").read_text()))
        assert s.cell.world.resting_in("red_cube") == "box"
        assert s.cell.world.resting_in("blue_cube") == "tray"
    finally:
        s.cell.close()


def _exported(tmp_path: Path) -> Path:
    s = new_session(load_scene(ROOT / "scenes" / "workbench.json"))
    try:
        teach_two(s)
        program = s.docs.export_program_json()
    finally:
        s.cell.close()
    path = tmp_path / "two.program.json"
    path.write_text(json.dumps(program), encoding="utf-8")
    return path


def _studio(*args: str):
    return studio(*args, cwd=ROOT)


@pytest.mark.physics
def test_exported_program_replays_after_moving_both_cubes(tmp_path):
    path = _exported(tmp_path)
    done = _studio(
        "replay", str(path), "--move", "red_cube=0.6,-0.3", "--move", "blue_cube=0.65,0.3"
    )
    assert done.returncode == 0, done.stderr
    outcomes = json.loads(done.stdout)["program"]
    assert [o["placed_in"] for o in outcomes] == ["box", "tray"]
    assert [o["object"] for o in outcomes] == ["red_cube", "blue_cube"]


def test_program_statechart_is_one_chart_of_all_steps(tmp_path):
    path = _exported(tmp_path)
    done = _studio("statechart", str(path))
    assert done.returncode == 0, done.stderr
    chart = json.loads(done.stdout)
    assert chart["initial"] == "step_1"
    assert chart["states"]["step_1"]["onDone"] == {"target": "step_2"}
    assert chart["states"]["step_2"]["onDone"] == {"target": "done"}
    assert chart["states"]["done"]["type"] == "final"
    assert chart["states"]["step_1"]["states"]["P_r"]["type"] == "final"
    program = program_from_json(
        json.loads(path.read_text()), load_scene(ROOT / "scenes/workbench.json")
    )
    assert program_chart(program) == chart


def test_a_bad_program_file_is_refused_with_its_step(tmp_path):
    path = _exported(tmp_path)
    data = json.loads(path.read_text())
    data["steps"][1]["parameters"]["object"]["value"] = "unicorn"
    with pytest.raises(TaskFileError, match="step 2"):
        program_from_json(data, load_scene(ROOT / "scenes" / "workbench.json"))
    data["steps"] = []
    with pytest.raises(TaskFileError, match="steps"):
        program_from_json(data, load_scene(ROOT / "scenes" / "workbench.json"))


def test_parse_batch_gives_a_program_only_for_several_moves(tmp_path):
    lines = tmp_path / "two.jsonl"
    lines.write_text(
        json.dumps({"text": "put the red cube in the box and the blue cube in the tray"})
        + "\n"
        + json.dumps({"text": "pick up the red cube and put it in the box"})
        + "\n",
        encoding="utf-8",
    )
    done = _studio("parse", "--batch", str(lines))
    assert done.returncode == 0, done.stderr
    several, single = (json.loads(line) for line in done.stdout.splitlines())
    assert [(m["object"], m["destination"]) for m in several["program"]] == [
        ("red_cube", "box"),
        ("blue_cube", "tray"),
    ]
    assert several["params"]["object"] == "red_cube"  # the frame is the first move's
    assert "program" not in single and single["params"]["destination"] == "box"


def test_the_moves_said_but_not_taught_survive_the_autosave(session, tmp_path):
    """The studio stops while the first move is taught: the second move (said, not taught) is in
    the file, and the restored session teaches it after the first, without the words being said
    again."""
    session.say("put the red cube in the box and the blue cube in the tray")
    settle(session)
    session.confirm(True)  # the red cube; the box is still to confirm
    path = tmp_path / "autosave.json"
    session.save_autosave(path)
    data = json.loads(path.read_text())
    assert data["format"] == "teachin-autosave/1"
    assert data["pending_moves"] == [
        {"values": {"object": "blue_cube", "destination": "tray"}, "listed": False}
    ]
    kept = read_autosave(path, session.scene)
    assert kept.to_json(session.scene)["pending_moves"] == data["pending_moves"]
    again = new_session(session.scene)
    try:
        again.load_autosave(path)  # the kept task is complete: it is a step, the next begins
        assert again.docs.program_lines() == ["the red cube into the box", "(being taught)"]
        asked = []
        while again.dialogue_state == "Confirm":
            settle(again)
            asked.append(again.highlighted)
            again.confirm(True)
        assert asked == ["blue_cube", "tray"]
        program = again.program.program
        assert program is not None
        assert [(t.values["object"], t.values["destination"]) for t in program.steps] == [
            ("red_cube", "box"),
            ("blue_cube", "tray"),
        ]
    finally:
        again.cell.close()


def test_an_unanswered_list_is_asked_again_after_a_restart(session, tmp_path):
    session.say("put all the cubes in the box")
    path = tmp_path / "autosave.json"
    session.save_autosave(path)
    data = json.loads(path.read_text())
    assert data["list_unconfirmed"] is True
    assert [m["values"]["object"] for m in data["pending_moves"]] == ["red_cube", "blue_cube"]
    again = new_session(session.scene)
    try:
        again.load_autosave(path)
        assert robot_lines(again)[-1] == "I'll move the red cube and the blue cube. OK?"
        again.say("yes")
        while again.dialogue_state == "Confirm":
            settle(again)
            again.confirm(True)
        program = again.program.program
        assert program is not None
        assert [t.values["object"] for t in program.steps] == ["red_cube", "blue_cube"]
    finally:
        again.cell.close()


def test_a_kept_move_whose_object_left_the_scene_is_dropped(session, tmp_path):
    from studio.formats.autosave import autosave_from_json

    session.say("put the red cube in the box and the blue cube in the tray")
    data = session.docs.autosaved().to_json(session.scene)
    data["pending_moves"][0]["values"]["object"] = "no_such_twin"
    saved = autosave_from_json(data, session.scene)
    again = new_session(session.scene)
    try:
        again.resume(saved)
        assert again.program.pending == []
    finally:
        again.cell.close()
