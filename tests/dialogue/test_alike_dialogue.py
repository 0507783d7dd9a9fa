"""The 'say which one' phenomena in whole sessions on scenes/alike.json (several alike things):
what the robot says about absent things and unknown words, numbers bounded when taught, a part
of a twin as the place the object ends up, the robot's view when asked."""

from __future__ import annotations

import pytest
from cells import new_session, robot_lines, settle

from studio.engine.session import Session
from studio.formats.taskfile import SurfacePoint
from studio.paths import ROOT
from studio.scene import load_scene
from studio.task.model import Param


@pytest.fixture()
def alike():
    s = new_session(load_scene(ROOT / "scenes" / "alike.json"))
    yield s
    s.cell.close()


def confirm_all(s: Session) -> None:
    while s.dialogue_state == "Confirm":
        settle(s)
        s.confirm(True)


def test_an_absent_thing_is_named_and_what_is_there_listed(alike):
    alike.say("pick the apple")
    reply = robot_lines(alike)[-1]
    assert reply.startswith("I don't see the apple here; I see ")
    assert "four cups" in reply and "three balls" in reply and "the duck" in reply
    assert Param.O not in alike.state.memory


def test_an_unknown_word_is_set_aside_and_mentioned(alike):
    alike.say("pick the acme red cube")
    assert robot_lines(alike)[-2:] == ["I don't know 'acme'.", "Do you mean the red cube?"]
    assert alike.highlighted == "red_cube"


def test_numbers_are_bounded_when_taught_and_said_so(alike):
    alike.say("pick the red cube")
    confirm_all(alike)
    alike.say("lift it 100 m")
    assert "100 m is higher than I can lift it; I'll lift it 0.5 m." in robot_lines(alike)
    post, grasp = alike.state.memory[Param.POST], alike.docs.values_json()["grasp"]
    assert post.position[2] - grasp["position"][2] == pytest.approx(0.5)
    alike.say("lift it -5 m")
    assert any("-5 m would go down" in line for line in robot_lines(alike))
    assert alike.state.memory[Param.POST] == post  # refused: the taught lift stays
    alike.say("grip it with 1e9 N")
    assert alike.state.memory[Param.F] == 200.0


def test_a_part_is_where_the_object_lands(alike):
    alike.say("put the red cube in the left section of the organizer")
    confirm_all(alike)
    dest = alike.state.memory[Param.D]
    assert isinstance(dest, SurfacePoint) and dest.twin == "organizer"
    alike.say("go")
    settle(alike, 240)
    assert alike.execution_outcome["status"] == "success"
    x, y, _ = alike.cell.world.pose_of("red_cube").position
    assert y == pytest.approx(-0.35, abs=0.03)  # the left section, from the person's view


def test_the_front_of_a_table_without_parts_is_a_spot_towards_the_person(alike):
    alike.say("put the duck on the front of the table")
    confirm_all(alike)
    dest = alike.state.memory[Param.D]
    assert isinstance(dest, SurfacePoint) and dest.twin == "table"
    assert dest.point[0] > 0.3  # towards the person (+x), from the table's centre


def test_the_robot_view_when_asked(alike):
    alike.say("pick the left cup, seen from you")
    assert alike.highlighted == "cup_shelf"
    alike.say("no")
    alike.reset()
    alike.say("pick the left cup")
    assert alike.highlighted == "cup_left"


def test_source_and_destination_from_the_sentence(alike):
    alike.say("take the cup on the shelf and put it on the left tray")
    confirm_all(alike)
    assert alike.state.memory[Param.O] == "cup_shelf"
    assert alike.state.memory[Param.D] == "tray_left"


def test_all_the_cups_is_a_program_announced_as_a_list(alike):
    alike.say("put all the cups on the right tray")
    assert robot_lines(alike)[-1] == "I'll move the four cups. OK?"
    assert len(alike.program.pending) == 3


def test_between_two_landmarks_is_a_spot_between_them(alike):
    alike.say("put the duck between the mug and the box")
    confirm_all(alike)
    dest = alike.state.memory[Param.D]
    assert isinstance(dest, SurfacePoint) and dest.twin == "table"
    alike.say("go")
    settle(alike, 240)
    assert alike.execution_outcome["status"] == "success", robot_lines(alike)
    x, y, z = alike.cell.world.pose_of("duck").position
    assert x == pytest.approx(0.95, abs=0.04) and -0.3 < y < 0.25  # on the segment mug-box
    cube = alike.cell.world.pose_of("green_cube").position  # halfway already: not on it
    assert abs(y - cube[1]) > 0.06 and z < 0.06


def test_a_side_of_the_table_from_the_robot_view(alike):
    alike.say("put the duck on the front of the table, seen from you")
    confirm_all(alike)
    dest = alike.state.memory[Param.D]
    assert isinstance(dest, SurfacePoint) and dest.point[0] < -0.3  # the robot's front: its side
