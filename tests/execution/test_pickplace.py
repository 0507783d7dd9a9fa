"""Physical pick-and-place in pybullet: every graspable twin into the box and the tray."""

from __future__ import annotations

import json

import numpy as np
import pytest
from command import studio

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.paths import SCENES_DIR
from studio.robot import Command, run_to_completion
from studio.task.model import Param

GRASPABLE = ["red_cube", "blue_cube", "green_cylinder", "red_ball", "yellow_duck", "mug"]


@pytest.fixture(scope="module")
def robot(scene):
    from studio.sim.robot import SimRobot

    r = SimRobot(scene)
    yield r
    r.close()


@pytest.mark.parametrize("release", ["place", "drop"])
@pytest.mark.parametrize("dest", ["box", "tray"])
@pytest.mark.parametrize("obj", GRASPABLE)
def test_every_graspable_twin_goes_into_each_container(robot, scene, obj, dest, release):
    robot.reset()
    outcome = run_blocking(
        robot.cell,
        Execution(robot.cell, scene, PickPlace.with_defaults(scene, obj, dest, release=release)),
    )
    assert outcome.status == "success", outcome.message
    assert outcome.placed_in == dest
    assert robot.cell.world.resting_in(obj) == dest
    assert outcome.sim_seconds > 3.0  # it really moved, at the arm's speed


def test_unreachable_target_changes_nothing(write_scene, scene):
    from studio.scene import load_scene
    from studio.sim.robot import SimRobot

    doc = json.loads(scene.path.read_text())
    doc["twins"][0]["position"] = [1.6, -0.2, 0.025]
    far = load_scene(write_scene(doc))
    robot = SimRobot(far)
    try:
        before_q = robot.joints().copy()
        before = {t: robot.cell.world.pose_of(t).position for t in far.ids}
        out = run_blocking(
            robot.cell, Execution(robot.cell, far, PickPlace.with_defaults(far, "red_cube", "box"))
        )
        assert out.status == "unreachable"
        assert "reach" in out.message
        assert np.allclose(robot.joints(), before_q, atol=1e-3)
        for t, p in before.items():
            assert np.allclose(robot.cell.world.pose_of(t).position, p, atol=1e-3), t
    finally:
        robot.close()


def test_grasp_is_physical_opening_drops_the_object(robot, scene):
    """No weld: open the gripper while carrying and the object falls."""
    robot.reset()
    task = PickPlace.with_defaults(scene, "red_cube", "box")
    ex = Execution(robot.cell, scene, task)
    ex.start()
    while ex.last is not Param.POST:
        robot.advance(1 / 30)
        ex.poll()
    assert robot.held_object() == "red_cube"
    z_held = robot.cell.world.pose_of("red_cube").position[2]
    run_to_completion(robot.cell, Command("open"))
    robot.advance(1.0)
    assert robot.cell.world.pose_of("red_cube").position[2] < z_held - 0.1
    assert robot.held_object() is None


def test_stop_halts_a_motion(robot, scene):
    robot.reset()
    target = robot.kin.fk(robot.joints()).translated(dx=0.3, dz=-0.2)
    cid = robot.submit(Command("move", pose=target))
    robot.advance(0.5)
    robot.submit(Command("stop"))
    assert robot.result(cid).status == "stopped"
    q = robot.joints().copy()
    robot.advance(1.0)
    assert np.max(np.abs(robot.joints() - q)) < 0.02


def run_cli(*args):
    return studio(*args)


def test_cli_pick_prints_one_json_outcome():
    proc = run_cli("pick", "blue_cube", "--to", "tray", "--release", "drop")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert set(out) == {
        "status",
        "object",
        "destination",
        "placed_in",
        "final_position",
        "sim_seconds",
        "wall_seconds",
        "message",
    }
    assert (
        out["status"] == "success"
        and out["placed_in"] == "tray"
        and len(out["final_position"]) == 3
    )


def test_cli_pick_unknown_id_lists_known_ids():
    proc = run_cli("pick", "banana", "--to", "box")
    assert proc.returncode == 2
    assert "banana" in proc.stderr and "red_cube" in proc.stderr and "Traceback" not in proc.stderr
    proc = run_cli("pick", "red_cube", "--to", "mug")
    assert proc.returncode == 2 and "box" in proc.stderr


def test_cli_pick_takes_the_jar_from_under_the_shelf():
    """``studio pick jar --to bin --scene scenes/shelves.json`` on pybullet: out from under the
    low shelf (6 cm over it) and into the bin behind the wall."""
    proc = run_cli("pick", "jar", "--to", "bin", "--scene", str(SCENES_DIR / "shelves.json"))
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["status"] == "success" and out["placed_in"] == "bin", out


def test_cli_pick_bad_scene_is_a_clear_error(write_scene):
    path = write_scene("{ not json")
    proc = run_cli("pick", "red_cube", "--to", "box", "--scene", str(path))
    assert (
        proc.returncode == 2 and "not valid JSON" in proc.stderr and "Traceback" not in proc.stderr
    )


@pytest.fixture(scope="module")
def other_cells():
    from studio.scene import load_scene
    from studio.sim.robot import SimRobot

    cells = {}
    for path in sorted(SCENES_DIR.glob("*.json")):
        if path.stem != "workbench":
            s = load_scene(path)
            cells[path.stem] = (s, SimRobot(s))
    yield cells
    for _, r in cells.values():
        r.close()


@pytest.mark.parametrize(
    "cell, obj, dest",
    [
        (
            "office",
            "red_pen",
            "in_tray",
        ),  # 12 mm thin, 10 g: little force, fingertips near the desk
        ("office", "usb_stick", "drawer"),  # 10 mm flat
        ("workshop", "spray_can", "parts_bin"),  # 18 cm tall: grasped high, top clear of the palm
        ("workshop", "nut_b", "toolbox"),  # carried over the shelf's height, into a deep box
        ("kitchen", "remote", "rack"),  # long and flat, turned 10 degrees
        ("kitchen", "soda_can", "basket"),
    ],
)
def test_objects_of_other_cells(other_cells, cell, obj, dest):
    scene, robot = other_cells[cell]
    robot.reset()
    out = run_blocking(
        robot.cell, Execution(robot.cell, scene, PickPlace.with_defaults(scene, obj, dest))
    )
    assert out.status == "success", out.message


def test_an_obstacle_stops_the_arm_and_says_what_it_hit(write_scene, scene):
    """A shelf right over the cube: with planning the arm does not even start towards it and
    says why; without, the simulator's safety net stops it at the shelf. Never shoved."""
    from studio.scene import load_scene
    from studio.sim.robot import SimRobot

    doc = json.loads(scene.path.read_text())
    doc["twins"].append({"id": "shelf", "name": "shelf", "shape": "box", "size": [0.3, 0.3, 0.02],
                         "position": [0.55, -0.18, 0.16], "surface": True, "static": True})  # fmt: skip
    cell = load_scene(write_scene(doc))
    for planning, status in ((True, "unreachable"), (False, "error")):
        robot = SimRobot(cell)
        try:
            shelf = robot.cell.world.pose_of("shelf").position
            task = PickPlace.with_defaults(cell, "red_cube", "box")
            out = run_blocking(robot.cell, Execution(robot.cell, cell, task, planning=planning))
            assert out.status == status and "shelf" in out.message, out.message
            assert np.allclose(robot.cell.world.pose_of("shelf").position, shelf, atol=1e-3)
        finally:
            robot.close()


def test_an_object_on_a_rim_is_not_in_the_container(other_cells):
    """The 16 cm stapler cannot go into an 8 cm pen pot: it must not count as 'in' it."""
    from studio.grasp import fits_in

    scene, robot = other_cells["office"]
    assert not fits_in(scene.twin("stapler"), scene.twin("pen_holder"))
    robot.reset()
    out = run_blocking(
        robot.cell,
        Execution(robot.cell, scene, PickPlace.with_defaults(scene, "stapler", "pen_holder")),
    )
    assert out.status != "success" and out.placed_in != "pen_holder"


def test_too_wide_for_the_gripper_is_refused_before_moving(other_cells):
    scene, robot = other_cells["office"]
    robot.reset()
    q = robot.joints().copy()
    out = run_blocking(
        robot.cell,
        Execution(robot.cell, scene, PickPlace.with_defaults(scene, "notebook", "drawer")),
    )
    assert out.status == "error" and "wide" in out.message
    assert np.allclose(robot.joints(), q, atol=1e-3)


def _every_graspable():
    from studio.grasp import can_grasp, fits_in
    from studio.scene import load_scene

    for path in sorted(SCENES_DIR.glob("*.json")):
        if path.stem == "workbench":  # covered object by object, container by container, above
            continue
        scene = load_scene(path)
        containers = [t for t in scene.twins if t.container]
        for i, t in enumerate(t for t in scene.graspable if can_grasp(t)):
            fitting = [c.id for c in containers if fits_in(t, c)]
            yield pytest.param(path.stem, t.id, fitting[i % len(fitting)], id=f"{path.stem}-{t.id}")


@pytest.mark.parametrize("cell, obj, dest", list(_every_graspable()))
def test_every_graspable_twin_of_every_scene(other_cells, cell, obj, dest):
    """Any shipped scene, any object the jaws can open around, into one of its containers."""
    s, robot = other_cells[cell]
    robot.reset()
    out = run_blocking(robot.cell, Execution(robot.cell, s, PickPlace.with_defaults(s, obj, dest)))
    assert out.status == "success", out.message
