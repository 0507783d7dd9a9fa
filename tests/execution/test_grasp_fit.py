"""Grasps that fit the place (#12): under a low shelf the jar is taken from the side, with
the jaws closing level, a short lift and a straight pull-out before it rises, every line
checked on the collision model, and said; a taught grasp still wins, but is checked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from studio.execution.placement import PickPlace, PlanError, fit_grasp
from studio.execution.skill import Execution, run_blocking
from studio.grasp import (
    LIFT_OFF,
    SideGrasp,
    default_grasp,
    lift_waypoints,
    pulled_out,
    side_grasp,
    side_grasps,
    side_heights,
)
from studio.paths import SCENES_DIR
from studio.pose import Pose
from studio.scene import load_scene

SHELVES = SCENES_DIR / "shelves.json"


@pytest.fixture
def shelves():
    from studio.kinematic import kinematic_cell

    scene = load_scene(SHELVES)
    return scene, kinematic_cell(scene)


def test_the_shelf_is_a_low_shelf_with_the_jar_under_it(shelves):
    """The case the scene is for: 6 cm between the jar's top and the board's underside."""
    scene, _ = shelves
    jar, board = scene.twin("jar"), scene.twin("shelf")
    headroom = (board.position[2] - board.size[2] / 2) - (jar.position[2] + jar.size[2] / 2)
    assert headroom == pytest.approx(0.06, abs=1e-6)
    assert abs(jar.position[0] - board.position[0]) < board.size[0] / 2
    assert abs(jar.position[1] - board.position[1]) < board.size[1] / 2


def test_the_jar_under_the_shelf_is_taken_from_the_side_and_pulled_out(shelves):
    scene, cell = shelves
    task, note = fit_grasp(cell, scene, PickPlace.with_defaults(scene, "jar", "bin"))
    assert note.startswith("I'll take the jar from the side") and "there's a shelf above it" in note
    jar = cell.world.pose_of("jar").upright()
    grasp, post = jar.compose(task.grasp), jar.compose(task.postgrasp)
    m = grasp.matrix()
    assert abs(m[2, 1]) < 1e-9  # the jaws close level
    assert m[2, 2] > -0.5  # the gripper points along, at most angled down, not from above
    lines = lift_waypoints(grasp, post)
    assert len(lines) == 3  # lift off, draw out level, rise
    assert lines[0].position[2] - grasp.position[2] == pytest.approx(LIFT_OFF)
    assert lines[1].position[2] == pytest.approx(lines[0].position[2])
    # drawn out from under the board before it rises
    board = scene.twin("shelf")
    jar_twin = scene.twin("jar")
    out_y = board.position[1] - board.size[1] / 2 - jar_twin.size[1] / 2
    assert lines[1].position[1] < out_y and lines[2].position[2] > lines[1].position[2]


def test_the_fitted_grasp_is_free_all_along_in_the_collision_model(shelves):
    """The approach, the lift off, the pull-out and the rise, sampled on the executor's own
    straight lines: nothing but the jar itself is touched (its support by the held jar only
    as it leaves it)."""
    from studio.execution.placement import plan_waypoints
    from studio.motion.collision import CollisionModel
    from studio.motion.trajectory import linear_waypoints

    scene, cell = shelves
    task, _ = fit_grasp(cell, scene, PickPlace.with_defaults(scene, "jar", "bin"))
    wp = plan_waypoints(cell, scene, task)
    kin = cell.arm.kinematics
    others = [(t, t.pose) for t in scene.twins if t.id != "jar"]
    fixed = [(t, p) for t, p in others if t.static and t.id != "bench"]
    arm = CollisionModel.of_cell(kin, scene, others, pads_touch=True)
    q = np.asarray(kin.ik(wp.pregrasp, cell.arm.state().joints).joints)
    for target in (wp.grasp, *wp.lift):
        way = linear_waypoints(kin, q, target)
        assert not isinstance(way, str), way
        assert arm.path_hits([tuple(q), *map(tuple, way)]) is None
        held = CollisionModel.of_cell(kin, scene, fixed, (scene.twin("jar"), task.grasp.inverse()))
        if target is not wp.grasp:
            assert held.path_hits([tuple(w) for w in way[2:]] or [tuple(way[-1])]) is None
        q = way[-1]


def test_the_dialogue_says_why_it_takes_the_jar_from_the_side():
    """ "put the jar in the bin", go: the robot says how and why before it moves, and does it."""
    from cells import new_session

    s = new_session(load_scene(SHELVES))
    s.say("put the jar in the bin")
    t = 0.0
    while s.dialogue_state == "Confirm" and t < 10:
        s.confirm(True)
        t += 1
    s.say("go")
    said = " ".join(x.text for x in s.transcript)
    assert "I'll take the jar from the side" in said and "there's a shelf above it" in said, said
    t = 0.0
    while s.busy and t < 120:
        s.advance(1 / 30)
        t += 1 / 30
    assert s.execution_outcome["status"] == "success", s.execution_outcome


def test_a_taught_grasp_that_would_hit_the_shelf_is_refused_not_swapped(shelves):
    """The taught top-down grasp of the jar under the shelf: checked, refused, named; nothing
    moves, and no other grasp is put in its place."""
    scene, cell = shelves
    task = PickPlace.with_defaults(scene, "jar", "bin", taught_grasp=True)
    with pytest.raises(PlanError, match="the taught grasp without hitting the shelf"):
        fit_grasp(cell, scene, task)
    q = cell.arm.state().joints
    out = run_blocking(cell, Execution(cell, scene, task))
    assert out.status == "unreachable" and "taught grasp" in out.message
    assert cell.arm.state().joints == pytest.approx(q)


def test_a_taught_grasp_that_fits_wins_over_the_default(shelves):
    """A taught side grasp of the free-standing can is used exactly as taught, although the
    default from above fits too."""
    scene, cell = shelves
    can = scene.twin("can")
    g = side_grasp(can, SideGrasp(heading=math.radians(20), pitch=math.radians(15), height=0.01))
    task = PickPlace.with_defaults(
        scene, "can", "bin", pregrasp=g.pregrasp, grasp=g.grasp, postgrasp=g.postgrasp,
        taught_grasp=True,
    )  # fmt: skip
    fitted, note = fit_grasp(cell, scene, task)
    assert fitted == task and note == ""
    out = run_blocking(cell, Execution(cell, scene, task))
    assert out.status == "success", out.message


def test_taking_the_jar_from_the_side_as_said_is_checked_too():
    """ "take the jar from the side": the person's own side grasp (level, at the middle, lifting
    straight up 20 cm) cannot be made there; the robot says what it would hit instead of
    swapping it for one that fits."""
    from cells import new_session

    s = new_session(load_scene(SHELVES))
    s.say("take the jar from the side and put it in the bin")
    t = 0.0
    while s.dialogue_state == "Confirm" and t < 10:
        s.confirm(True)
        t += 1
    s.say("go")
    t = 0.0
    while s.busy and t < 60:
        s.advance(1 / 30)
        t += 1 / 30
    said = " ".join(x.text for x in s.transcript)
    assert s.execution_outcome["status"] != "success"
    assert "I can't take the jar with the taught grasp without hitting the" in said, said


# ----- the side grasps themselves (pure maths) -----------------------------------------------


def test_side_heights_span_the_object_between_its_support_and_its_top():
    scene = load_scene(SHELVES)
    bottle, cube = scene.twin("bottle"), scene.twin("cube")
    hs = side_heights(bottle)
    assert hs[0] == 0.0 and max(hs) > 0.05 and min(hs) < -0.05  # middle first, high and low
    assert all(-0.08 + 0.02 - 1e-9 <= z <= 0.08 - 0.0125 for z in hs)
    assert all(-0.025 + 0.02 - 1e-9 <= z <= 0.025 - 0.0125 for z in side_heights(cube))


def test_side_grasps_start_from_the_robot_level_at_the_middle():
    scene = load_scene(SHELVES)
    can = scene.twin("can")
    first = side_grasps(can)[0]
    toward = math.atan2(can.position[1], can.position[0])
    assert first.heading == pytest.approx(toward) and first.pitch == 0.0 and first.height == 0.0
    g = side_grasp(can, first)
    assert g.pregrasp.position[2] == pytest.approx(g.grasp.position[2])  # level approach
    angled = side_grasp(can, SideGrasp(toward, math.radians(30), 0.0))
    assert angled.pregrasp.position[2] - angled.grasp.position[2] == pytest.approx(0.05)


def test_a_pull_out_draws_back_the_way_the_gripper_came_in():
    can = load_scene(SHELVES).twin("can")
    g = side_grasp(can, SideGrasp(0.0, math.radians(15), 0.0))
    p = pulled_out(g, 0.12, 0.04).postgrasp.position
    assert p == pytest.approx((-0.12, 0.0, LIFT_OFF + 0.04))


def test_a_lift_straight_up_is_one_line():
    top = default_grasp(load_scene(SHELVES).twin("cube"))
    assert lift_waypoints(top.grasp, top.postgrasp) == (top.postgrasp,)
    g = Pose((0.5, 0.0, 0.1))
    assert lift_waypoints(g, g.translated(dz=0.0005)) == (g.translated(dz=0.0005),)


def _low_shelf(headroom: float, depth: float) -> dict:
    """A 6 x 10 cm can ``depth`` behind the front edge of a board on two sides, ``headroom``
    between its top and the board; the bin (bench/grasp_headroom.py's cell)."""
    under = 0.1 + headroom
    side = {"shape": "box", "size": [0.02, 0.3, under], "static": True, "name": "shelf side"}
    return {
        "format": "teachin-scene/1",
        "name": "low shelf",
        "twins": [
            {"id": "can", "name": "can", "shape": "cylinder", "size": [0.06, 0.06, 0.1],
             "position": [0.48, 0.37 + depth, 0.05], "mass": 0.15},
            {"id": "shelf", "name": "shelf", "shape": "box", "size": [0.36, 0.3, 0.02],
             "position": [0.48, 0.52, under + 0.01], "surface": True, "static": True},
            {"id": "left", **side, "position": [0.31, 0.52, under / 2]},
            {"id": "right", **side, "position": [0.65, 0.52, under / 2]},
            {"id": "bin", "name": "bin", "shape": "box", "size": [0.3, 0.22, 0.12],
             "position": [0.42, -0.62, 0.06], "container": True, "static": True},
            {"id": "tray", "name": "tray", "shape": "box", "size": [0.32, 0.26, 0.03],
             "position": [0.2, -0.5, 0.015], "container": True, "static": True},
            {"id": "bench", "name": "bench", "shape": "box", "size": [1.6, 1.8, 0.04],
             "position": [0.6, 0.0, -0.02], "surface": True, "static": True},
        ],
    }  # fmt: skip


def test_a_can_with_4_cm_over_it_comes_out_from_under_the_shelf_on_pybullet():
    """The headroom the fitting reaches, in physics: a can 8 cm under a board with 4 cm over
    it is taken out and put in the tray, and nothing of the robot or the can touches the shelf
    or its sides on the way (read from pybullet's contacts every step). The tray, not the bin:
    held from the side, an object is let go with its bottom at a deep container's rim (the
    wrist must clear the walls), and a can let go there may catch the rim and stay leaning
    (a known limit, docs/motion.md)."""
    from studio.scene import scene_from_dict
    from studio.sim.robot import SimRobot

    scene = scene_from_dict(_low_shelf(headroom=0.04, depth=0.08))
    robot = SimRobot(scene)
    w = robot.world
    shelf = {w.bodies[t].body: t for t in ("shelf", "left", "right")}
    touched: set[str] = set()
    try:
        ex = Execution(robot.cell, scene, PickPlace.with_defaults(scene, "can", "tray"))
        ex.start()
        t = 0.0
        while (out := ex.poll()) is None and t < 60:
            robot.cell.advance(1 / 120)
            t += 1 / 120
            for body in (w.robot, w.bodies["can"].body):
                touched |= {shelf[cp[2]] for cp in w.contacts(body) if cp[2] in shelf}
    finally:
        robot.close()
    assert out is not None and out.status == "success", out
    assert ex.note.startswith("I'll take the can from the side") and touched == set(), touched
