"""The session engine end to end: language + pointing + task model + physics."""

from __future__ import annotations

import json

import pytest
from cells import new_session, robot_lines, settle

from studio.cli.run import parse_script, play
from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.pose import DOWN_WXYZ, Pose
from studio.robot import Command
from studio.task.model import Arm, Gripper, Param


@pytest.fixture()
def session(scene):
    s = new_session(scene)
    yield s
    s.cell.close()


def test_paper_sentence_with_pointing_teaches_object_and_destination(session):
    session.say("robot, could you pick this and place it inside the box")
    session.advance(1.0)
    session.point("red_cube")
    assert session.dialogue_state == "Confirm"
    assert session.highlighted == "red_cube"
    assert session.state.arm is Arm.P_c
    settle(session)
    session.confirm(True)
    assert session.state.memory[Param.O] == "red_cube"
    assert session.dialogue_state == "Confirm" and session.highlighted == "box"
    settle(session)
    session.confirm(True)
    assert session.dialogue_state == "Execute"
    assert (
        session.docs.params_json()["object"] == "red_cube"
        and session.docs.params_json()["destination"] == "box"
    )
    assert session.provenance[Param.O].modality.value == "pointing"
    session.say("go")
    settle(session, 120)
    assert session.dialogue_state == "Done", robot_lines(session)
    assert session.execution_outcome["status"] == "success"
    assert session.cell.world.resting_in("red_cube") == "box"


def test_rejection_offers_the_next_candidate_then_acceptance(session):
    session.say("pick the cube")
    assert session.dialogue_state == "Confirm"
    first = session.highlighted
    assert set(session.choices) == {"red_cube", "blue_cube"}
    settle(session)
    session.say("no")
    assert session.dialogue_state == "Confirm"
    assert session.highlighted != first and session.highlighted in ("red_cube", "blue_cube")
    settle(session)
    session.say("yes")
    assert session.state.memory[Param.O] == session.choices[0] if session.choices else True
    assert Param.O in session.state.confirmed
    assert first not in session.state.memory.values()


def test_correction_no_the_blue_one(session):
    session.say("pick the red cube")
    assert session.highlighted == "red_cube"
    settle(session)
    session.say("no, the blue one")
    assert session.highlighted == "blue_cube"
    session.confirm(True)
    assert session.state.memory[Param.O] == "blue_cube"


def test_fusion_inside_the_window(session):
    session.point("tray")
    session.advance(2.0)
    session.say("pick the red ball and put it there")
    settle(session)
    session.confirm(True)
    settle(session)
    assert session.highlighted == "tray"


def test_pointing_outside_the_window_is_not_fused(session):
    session.say("pick this")
    session.advance(4.0)  # the 3 s window passes: the robot asks
    assert any("point" in line.lower() or "which" in line.lower() for line in robot_lines(session))
    assert Param.O not in session.state.memory and session.state.candidate is None


def test_several_parameters_in_one_input(session):
    session.say("pick the mug gently, lift it 30 cm and drop it into the tray")
    settle(session)
    assert session.highlighted == "mug"
    session.confirm(True)
    settle(session)
    session.confirm(True)
    m = session.state.memory
    assert m[Param.R] == "drop" and m[Param.F] <= 10.0
    assert (
        m[Param.POST].position[2] == pytest.approx(m[Param.G].position[2] + 0.30, abs=1e-6)
        if Param.G in m
        else True
    )


def test_guided_bypass_skips_confirm(session):
    cube = session.cell.world.pose_of("blue_cube").position
    session.guide(Pose((cube[0], cube[1], cube[2] + 0.005), DOWN_WXYZ))
    assert session.state.memory.get(Param.O) == "blue_cube"
    assert Param.O in session.state.confirmed and session.dialogue_state != "Confirm"
    assert session.provenance[Param.O].modality.value == "guiding"
    assert session.state.arm is Arm.P_o
    assert session.confirmations == 0


def test_unreachable_guide_keeps_the_arm(session):
    q = session.robot_state().joints
    msg = session.guide(Pose((3.0, 0.0, 0.2), DOWN_WXYZ))
    assert msg and "reach" in msg
    assert session.robot_state().joints == pytest.approx(q)


@pytest.mark.parametrize(
    "text",
    [
        "",
        "x" * 10_000,
        "¿Podrías coger el cubo rojo?",
        "🤖🤖📦",
        "\x00\x07\x1b[2J",
        "asdf qwer zxcv",
    ],
)
def test_bad_input_gets_a_reply_and_changes_nothing(session, text):
    session.say("pick the red cube")
    settle(session)
    session.confirm(True)
    memory = dict(session.state.memory)
    session.say(text)
    assert dict(session.state.memory) == memory
    assert session.transcript[-1].who == "robot"


def test_yes_with_nothing_to_confirm_and_ray_at_the_sky(session):
    session.say("yes")
    assert "nothing to confirm" in session.transcript[-1].text
    session.point({"origin": [1.4, 0, 0.5], "direction": [0, 0, 1]})
    assert session.state.candidate is None and not session.state.memory


@pytest.mark.physics
def test_drop_mid_transport_goes_to_drop_state_and_recovers(scene):
    from studio.sim.robot import SimRobot

    robot = SimRobot(scene)
    session = Session(scene, robot.cell, ghost_cell=kinematic_cell)
    session.say("pick the red cube and put it in the box")
    settle(session)
    session.confirm(True)
    settle(session)
    session.confirm(True)
    session.say("go")
    while session.execution is not None and session.execution.last is not Param.POST:
        session.advance(1 / 30)
    assert session.state.gripper is Gripper.CLOSED
    # shove: open the fingers behind the executor's back, as a slipping grasp would
    robot._finger_target = 0.055  # noqa: SLF001 - forcing a fault
    robot._finger_force = 50.0  # noqa: SLF001
    settle(session, 30)
    assert session.state.bad == "Drop" or any("dropped" in line for line in robot_lines(session))
    assert Param.O not in session.state.memory and session.state.memory[Param.D] == "box"
    assert session.dialogue_state == "Request"
    session.say("pick the red cube")
    settle(session)
    session.confirm(True)
    settle(session)
    session.say("go")
    settle(session, 120)
    assert session.execution_outcome["status"] == "success"
    assert session.cell.world.resting_in("red_cube") == "box"


SCRIPT = "\n".join(
    [
        '{"say": "robot, could you pick this and place it inside the box"}',
        '{"point": "red_cube"}',
        '{"confirm": true}',
        '{"confirm": true}',
        '{"say": "go"}',
    ]
)


def test_scripted_teach_and_run(session):
    play(session, parse_script(SCRIPT))
    doc = session.docs.result_json()
    assert doc["state"] == "Done"
    assert doc["confirmations"] == 2
    assert doc["params"]["object"] == "red_cube" and doc["params"]["destination"] == "box"
    assert doc["execution"]["status"] == "success" and doc["execution"]["placed_in"] == "box"
    assert doc["task"]["format"] == "teachin-task/1"
    assert [t["who"] for t in doc["transcript"]][0] == "user"


def test_stop_halts_execution_and_keeps_the_task(session):
    play(session, parse_script("\n".join(SCRIPT.splitlines()[:4])))
    session.say("go")
    session.advance(1.0)
    session.say("stop")
    assert session.execution is None
    assert session.state.memory[Param.O] == "red_cube"
    q = session.robot_state().joints
    session.advance(1.0)
    assert max(abs(a - b) for a, b in zip(q, session.robot_state().joints, strict=True)) < 0.05
    session.cell.submit(Command("stop"))


def test_provenance_of_a_destination_that_rode_along(session):
    session.say("robot, could you pick this and place it inside the box")
    session.point("red_cube")
    settle(session)
    session.confirm(True)
    settle(session)
    session.confirm(True)
    prov = session.docs.provenance_json()
    assert prov["object"]["modality"] == "pointing"
    assert prov["destination"]["modality"] == "typed"
    assert "pregrasp" not in prov  # a default, not taught


def test_a_second_task_after_done_keeps_the_first(session, tmp_path):
    play(session, parse_script(SCRIPT))
    assert session.dialogue_state == "Done"
    session.say("now put the blue cube in the tray")
    assert session.dialogue_state == "Confirm" and session.highlighted == "blue_cube"
    assert session.completed_tasks[0]["parameters"]["object"]["value"] == "red_cube"
    session.save_autosave(tmp_path / "a.json")
    again = new_session(session.scene)
    try:
        again.load_autosave(tmp_path / "a.json")
        assert again.completed_tasks == session.completed_tasks
    finally:
        again.cell.close()


@pytest.mark.parametrize(
    "text, reply",
    [("thanks!", "welcome"), ("hello robot", "Hello"), ("qwerty uiop", "didn't understand")],
)
def test_small_talk_gets_a_fitting_reply(session, text, reply):
    session.say(text)
    assert reply in session.transcript[-1].text
    assert not session.state.memory


def test_replies_say_why_a_reference_was_not_used(session):
    session.say("pick up the box")
    assert "can't pick up the box" in session.transcript[-1].text
    session.say("pick the red cube")
    session.confirm(True)
    session.say("put it on the blue cube")
    assert "isn't something I can put things in or on" in session.transcript[-1].text
    session.say("grip it with 500 newtons")
    assert any("most I can grip" in t.text for t in session.transcript[-2:])
    assert session.state.memory[Param.F] == 200.0


def test_an_object_too_wide_for_the_jaws_is_not_taught():
    from studio.paths import SCENES_DIR
    from studio.scene import load_scene

    s = new_session(load_scene(SCENES_DIR / "office.json"))
    try:
        s.say("pick up the notebook")
        assert "15 cm wide" in s.transcript[-1].text and s.transcript[-2].who == "user"
        assert Param.O not in s.state.memory and s.state.candidate is None
    finally:
        s.cell.close()


def test_go_while_a_candidate_waits_asks_for_the_answer(session):
    session.say("give me the red ball")
    session.confirm(True)
    session.say("go")
    assert session.transcript[-1].text.startswith("First, please answer")
    assert session.execution is None


def test_go_after_a_stop_while_carrying_carries_on(session):
    play(session, parse_script("\n".join(SCRIPT.splitlines()[:4])))
    session.say("go")
    while not (session.execution and session.execution.last is Param.POST):
        session.advance(1 / 30)
    session.say("stop")
    assert session.cell.gripper.state().held == "red_cube"
    session.say("go")
    assert "still holding" in session.transcript[-1].text
    settle(session, 60)
    assert session.execution_outcome["status"] == "success"
    assert session.cell.world.resting_in("red_cube") == "box"


def test_autosave_is_versioned_and_a_foreign_file_is_refused(session, tmp_path):
    from studio.formats.autosave import FORMAT, AutosaveError

    session.say("pick the red cube")
    session.confirm(True)
    path = tmp_path / "a.json"
    session.save_autosave(path)
    doc = json.loads(path.read_text())
    assert doc["format"] == FORMAT and doc["scene"]["name"] == session.scene.name
    assert doc["memory"]["object"] == "red_cube"
    assert not list(tmp_path.glob("*.tmp"))  # written under a unique name, then renamed
    task_file = tmp_path / "task.json"
    task_file.write_text(json.dumps({"format": "teachin-task/1", "scene": {}, "parameters": {}}))
    with pytest.raises(AutosaveError, match="not a teachin-autosave/1 file"):
        session.load_autosave(task_file)
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(AutosaveError, match="not valid JSON"):
        session.load_autosave(tmp_path / "bad.json")
    legacy = tmp_path / "legacy.json"
    legacy.write_text(
        json.dumps({"memory": {"object": "red_cube"}, "provenance": {}, "completed_tasks": []})
    )
    session.load_autosave(legacy)
    assert session.state.memory[Param.O] == "red_cube"


def test_a_destination_is_stamped_when_it_is_confirmed_not_when_it_was_said(scene):
    """The Destination rode in with the Object and joined S_m on the Object's confirmation;
    its provenance time is its own confirmation's (the Task panel showed the Object's)."""
    s = new_session(scene)
    s.say("pick the red cube and put it in the box")
    s.advance(1.0)
    s.confirm(True)  # the cube
    assert s.state.candidate is not None and s.state.candidate.param is Param.D
    s.advance(1.0)
    s.confirm(True)  # the box
    o, d = s.provenance[Param.O], s.provenance[Param.D]
    assert d.session_s == pytest.approx(s.clock) and d.session_s > o.session_s
    assert str(d.modality) == "typed"
