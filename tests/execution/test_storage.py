"""Shelf levels, room under things and counting, on scenes/storage.json: a stepped rack whose
boards are real in every world (pybullet's bodies, the tracked world's resting heights, the
collision model), so "the middle shelf of the rack" is where the object ends up on both back
ends; "under the bench" is a spot below it with room; "the two cubes" of four is asked about."""

from __future__ import annotations

import pytest
from cells import new_session, robot_lines, settle

from studio.engine.session import Session
from studio.formats.taskfile import SurfacePoint
from studio.geometry import level_of, shelving_parts, support_height
from studio.motion.collision import twin_boxes
from studio.paths import ROOT
from studio.scene import SceneError, load_scene, scene_from_dict
from studio.task.model import Param

SCENE = ROOT / "scenes" / "storage.json"


@pytest.fixture(scope="module")
def storage():
    return load_scene(SCENE)


def confirm_all(s: Session) -> None:
    while s.dialogue_state == "Confirm":
        settle(s)
        s.confirm(True)


def level_reached(s: Session, obj: str) -> str | None:
    """The rack's level the object stands on now (its bottom on that board)."""
    scene, world = s.scene, s.cell.world
    x, y, z = world.pose_of(obj).position
    bottom = z - scene.twin(obj).size[2] / 2 + 0.005
    return level_of(scene.twin("rack"), world.pose_of("rack"), (x, y, bottom))


def test_a_rack_is_its_boards_and_two_side_panels(storage):
    rack = storage.twin("rack")
    halves, offsets = shelving_parts(rack)
    assert len(halves) == len(rack.parts) + 2  # a board per level, two side panels
    boxes = twin_boxes(rack, rack.pose)
    assert len(boxes) == len(halves)  # the collision model sees the same boards
    tops = sorted(round(float(b.center[2] + b.half[2]), 3) for b in boxes[:3])
    assert tops == [0.02, 0.16, 0.3]
    # over the middle board, an object between it and the top of the rack rests on it
    assert support_height(rack, rack.pose, (0.7, 0.4), below=0.25) == pytest.approx(0.16)
    assert support_height(rack, rack.pose, (0.7, 0.4), below=0.1) is None  # no board below
    assert support_height(rack, rack.pose, (0.88, 0.4)) == pytest.approx(0.30)


def test_the_view_draws_the_same_boards(storage):
    from studio.ui.view import twin_parts

    rack = storage.twin("rack")
    drawn = twin_parts(rack, SCENE.parent)
    halves, offsets = shelving_parts(rack)
    assert [kw["position"] for _, kw in drawn] == [tuple(o) for o in offsets]
    assert [kw["dimensions"] for _, kw in drawn] == [tuple(2 * h for h in half) for half in halves]


def test_a_rack_needs_its_boards(storage):
    bad = {
        "format": "teachin-scene/1",
        "name": "bad",
        "twins": [{"id": "rack", "name": "rack", "shelving": True, "size": [0.3, 0.3, 0.3]}],
    }
    with pytest.raises(SceneError, match="field 'shelving'"):
        scene_from_dict(bad)


@pytest.mark.parametrize(
    "level, z",
    [("bottom_shelf", 0.045), ("middle_shelf", 0.185), ("top_shelf", 0.325)],
)
@pytest.mark.parametrize("backend", ["kinematic", "sim"])
def test_the_named_level_is_where_the_cube_is_placed(storage, backend, level, z):
    s = new_session(storage, backend)
    try:
        s.say(f"put the red cube on the {level.replace('_', ' ')} of the rack")
        confirm_all(s)
        s.say("go")
        settle(s, 240)
        assert s.execution_outcome["status"] == "success", s.execution_outcome
        assert s.cell.world.resting_in("red_cube") == "rack"
        assert level_reached(s, "red_cube") == level
        assert s.cell.world.pose_of("red_cube").position[2] == pytest.approx(z, abs=0.006)
    finally:
        s.cell.close()


def test_on_the_rack_is_its_top_level(storage):
    s = new_session(storage)
    try:
        s.say("put the red cube on the rack")
        confirm_all(s)
        s.say("go")
        settle(s, 240)
        assert s.execution_outcome["status"] == "success"
        assert level_reached(s, "red_cube") == "top_shelf"
    finally:
        s.cell.close()


def test_the_level_a_thing_stands_on_picks_it(storage):
    s = new_session(storage)
    try:
        s.say("take the cube on the middle shelf and put it in the box")
        assert s.highlighted == "black_cube"  # the only cube on that board, not the four cubes
        confirm_all(s)
        s.say("go")
        settle(s, 240)
        assert s.cell.world.resting_in("black_cube") == "box"
    finally:
        s.cell.close()


def test_under_the_bench_is_a_spot_below_it_with_room(storage):
    s = new_session(storage)
    try:
        s.say("put the red ball under the bench")
        assert robot_lines(s)[0] == (
            "There's room under the bench, but I place from above, so the bench will be in my "
            "way when I run it."
        )
        confirm_all(s)
        dest = s.state.memory[Param.D]
        assert isinstance(dest, SurfacePoint) and dest.twin == "table"
        x, y, z = s.where.destination_point(dest)
        bench = storage.twin("bench")
        assert abs(x - bench.position[0]) < bench.size[0] / 2  # within its footprint,
        assert abs(y - bench.position[1]) < bench.size[1] / 2 - bench.wall  # between its legs
        assert z == pytest.approx(0.0)  # on the table, below the seat
        s.say("go")
        settle(s, 240)
        outcome = s.execution_outcome
        assert outcome["status"] == "unreachable" and "the bench" in outcome["message"]
        assert "from above" in outcome["message"]  # refused before the pick, not after it
        assert s.cell.world.pose_of("red_ball").position == storage.twin("red_ball").position
    finally:
        s.cell.close()


@pytest.mark.parametrize(
    "said, reply",
    [
        ("put the bottle under the bench", "There's no room under the bench for the bottle."),
        ("put the red cube under the box", "There's no room under the box for the red cube."),
        ("put the red cube under the table", "There's no room under the table for the red cube."),
    ],
)
def test_no_room_under_it_is_said_and_nothing_is_taught(storage, said, reply):
    s = new_session(storage)
    try:
        s.say(said)
        assert reply in robot_lines(s)
        assert Param.D not in s.state.memory
    finally:
        s.cell.close()


def test_both_balls_are_confirmed_as_a_list_and_both_placed(storage):
    s = new_session(storage)
    try:
        s.say("put both balls in the box")
        assert robot_lines(s)[-1] == "I'll move the red ball and the white ball. OK?"
        s.say("yes")
        confirm_all(s)
        s.say("go")
        settle(s, 480)
        assert s.cell.world.resting_in("red_ball") == "box"
        assert s.cell.world.resting_in("white_ball") == "box"
    finally:
        s.cell.close()


@pytest.mark.parametrize(
    "said, reply",
    [
        ("put the two cubes in the box", "I see four cubes; which two?"),
        ("put both cubes in the box", "I see four cubes; which two?"),
        ("pick up the two red cubes", "I see only one red cube, not two; which do you mean?"),
    ],
)
def test_a_count_that_does_not_fit_is_asked_about(storage, said, reply):
    s = new_session(storage)
    try:
        s.say(said)
        assert reply in robot_lines(s)
        assert Param.O not in s.state.memory and s.state.candidate is None
        assert s.program.pending == []
    finally:
        s.cell.close()


def test_two_cubes_said_without_the_are_chosen_and_confirmed_as_a_list(storage):
    s = new_session(storage)
    try:
        s.say("put two cubes in the box")
        assert robot_lines(s)[-1] == "I'll move the red cube and the blue cube. OK?"
        s.say("yes")
        confirm_all(s)
        program = s.program.program
        assert program is not None
        assert [t.values["object"] for t in program.steps] == ["red_cube", "blue_cube"]
    finally:
        s.cell.close()


def test_the_two_cubes_on_the_left_are_picked_by_the_spatial_cue(storage):
    s = new_session(storage)
    try:
        s.say("put the two cubes on the left in the tray")
        assert robot_lines(s)[-1] == "I'll move the red cube and the green cube. OK?"
    finally:
        s.cell.close()


def test_which_two_is_answered_by_naming_them(storage):
    """After "I see four cubes; which two?", "the red cube and the blue cube" is two moves to the
    box said before: the second goes where the first goes."""
    s = new_session(storage)
    try:
        s.say("put the two cubes in the box")
        s.say("the red cube and the blue cube")
        confirm_all(s)
        program = s.program.program
        assert program is not None
        assert [(t.values["object"], t.values["destination"]) for t in program.steps] == [
            ("red_cube", "box"),
            ("blue_cube", "box"),
        ]
    finally:
        s.cell.close()


def test_a_level_already_used_gets_a_clear_spot(storage):
    s = new_session(storage)
    try:
        for cube in ("red", "blue"):
            s.say(f"put the {cube} cube on the middle shelf of the rack")
            confirm_all(s)
            s.say("go")
            settle(s, 240)
            assert s.execution_outcome["status"] == "success", s.execution_outcome
            assert level_reached(s, f"{cube}_cube") == "middle_shelf"
        world = s.cell.world
        red, blue = world.pose_of("red_cube").position, world.pose_of("blue_cube").position
        assert ((red[0] - blue[0]) ** 2 + (red[1] - blue[1]) ** 2) ** 0.5 > 0.06  # side by side
    finally:
        s.cell.close()
