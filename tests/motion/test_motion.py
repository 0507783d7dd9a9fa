"""Collision-free motion: the collision model is sound against pybullet's meshes, the
planner goes round what the straight line hits, and the executor uses it (#12)."""

from __future__ import annotations

import numpy as np
import pytest

from studio.motion.arm_spheres import (
    fit_robot_spheres,
    fit_self_collision_pairs,
    robot_spheres,
    self_collision_pairs,
)
from studio.motion.collision import CollisionModel
from studio.motion.planner import plan_path
from studio.paths import SCENES_DIR
from studio.scene import load_scene
from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.model import HOME_JOINTS

SHELVES = SCENES_DIR / "shelves.json"
#: what the objects the contact tests pick stand on in shelves.json (the jar stands under the
#: shelf: the shelf is an obstacle to it, never excused)
SUPPORTS = ("bench",)


def _model(scene_name: str = "shelves") -> tuple[CollisionModel, UR10Kinematics]:
    scene = load_scene(SCENES_DIR / f"{scene_name}.json")
    kin = UR10Kinematics(scene.robot_base)
    return CollisionModel.of_cell(kin, scene, [(t, t.pose) for t in scene.twins]), kin


def test_the_stored_spheres_are_the_fit_of_the_urdf():
    """robots/ur10_collision_spheres.json is what fitting the URDF's meshes gives today."""
    stored, fitted = robot_spheres(), fit_robot_spheres()
    assert np.array_equal(stored.links, fitted.links)
    assert np.allclose(stored.centers, fitted.centers, atol=1e-4)
    assert np.allclose(stored.radii, fitted.radii, atol=1e-4)
    assert self_collision_pairs() == fit_self_collision_pairs(robot_spheres(coarse=True))


@pytest.mark.parametrize("scene_name", ["workbench", "kitchen", "office", "workshop", "shelves"])
def test_home_is_free_in_every_shipped_scene(scene_name):
    model, _ = _model(scene_name)
    assert model.hits(HOME_JOINTS) is None


def test_the_model_never_calls_free_what_pybullet_sees_touching():
    """600 random poses (upper arm above the shoulder, as the planner samples): every one
    in which pybullet finds an arm link (shoulder and beyond) touching a twin, the sphere
    model calls colliding too. Conservative, never optimistic."""
    from studio.sim.world import World

    scene = load_scene(SHELVES)
    world = World(scene)
    model, _ = _model()
    rng = np.random.default_rng(5)
    qs = rng.uniform(-np.pi, np.pi, (600, 6))
    qs[:, 1] = rng.uniform(-np.pi, 0.0, 600)
    free = model.free(qs)
    c, missed, touching = world.client, 0, 0
    try:
        for q, ok in zip(qs, free, strict=True):
            for j, v in zip(world.arm_joints, q, strict=True):
                c.resetJointState(world.robot, j, float(v))
            c.performCollisionDetection()
            hit = any(
                cp[3] >= 2
                for tb in world.bodies.values()
                for cp in c.getClosestPoints(world.robot, tb.body, 0.0)
            )
            touching += hit
            missed += hit and bool(ok)
    finally:
        world.close()
    assert touching > 50  # the sample does touch things
    assert missed == 0


def test_the_planner_goes_round_the_post():
    """Home to above the can: the straight joint line runs into the post; the plan does not."""
    from studio.execution.placement import PickPlace

    model, kin = _model()
    scene = load_scene(SHELVES)
    task = PickPlace.with_defaults(scene, "cube", "bin")
    pre = scene.twin("cube").pose.upright().compose(task.pregrasp)
    goal = kin.ik(pre, HOME_JOINTS).joints
    assert model.path_hits([HOME_JOINTS, goal]) == "post"
    plan = plan_path(model, HOME_JOINTS, goal)
    assert plan.ok and plan.planned and plan.blocked_by == "post"
    assert plan.path[0] == HOME_JOINTS and np.allclose(plan.path[-1], goal)
    assert model.path_hits(list(plan.path)) is None


def test_a_goal_inside_an_obstacle_is_refused_with_its_name():
    model, kin = _model()
    from studio.pose import Pose

    inside = kin.ik(Pose((0.7, -0.4, 0.3), (0.0, 1.0, 0.0, 0.0)), HOME_JOINTS).joints
    plan = plan_path(model, HOME_JOINTS, inside)
    assert not plan.ok and plan.blocked_by == "wall" and "wall" in plan.reason


def test_a_free_straight_line_is_not_planned():
    """Where nothing is in the way the motion stays today's straight joint move."""
    model, kin = _model("workbench")
    from studio.pose import Pose

    goal = kin.ik(Pose((0.55, -0.18, 0.2), (0.0, 1.0, 0.0, 0.0)), HOME_JOINTS).joints
    plan = plan_path(model, HOME_JOINTS, goal)
    assert plan.ok and not plan.planned and len(plan.path) == 2


def _run_with_contacts(obj: str, planning: bool):
    """One pick into the bin on pybullet; every contact of the arm, the gripper or the held
    object with a static twin during the whole execution, read each control step."""
    from studio.execution.placement import PickPlace
    from studio.execution.skill import Execution
    from studio.sim.robot import SimRobot

    scene = load_scene(SHELVES)
    robot = SimRobot(scene)
    cell = robot.cell
    w = robot.world
    static = {tb.body: tid for tid, tb in w.bodies.items() if tb.twin.static}
    contacts: set[str] = set()
    ex = Execution(cell, scene, PickPlace.with_defaults(scene, obj, "bin"), planning=planning)
    try:
        ex.start()
        t = 0.0
        while (out := ex.poll()) is None and t < 60:
            cell.advance(1 / 120)
            t += 1 / 120
            for cp in w.contacts(w.robot):
                # the base stands on the bench; the open pads may brush the object's support
                pads_on_support = cp[3] in w.finger_joints and static.get(cp[2]) in SUPPORTS
                if cp[2] in static and cp[3] > 0 and not pads_on_support:
                    contacts.add(f"arm link {cp[3]} on {static[cp[2]]}")
            for cp in w.contacts(w.bodies[obj].body):
                if cp[2] in static and static[cp[2]] not in (*SUPPORTS, "bin"):
                    contacts.add(f"the {obj} on {static[cp[2]]}")
        return out, contacts, ex
    finally:
        robot.close()


@pytest.mark.parametrize("obj, obstacle", [("cube", "post"), ("bottle", "post"), ("jar", "shelf")])
def test_planning_is_what_gets_round_the_obstacles(obj, obstacle):
    """The proof: the same pick with planning off is blocked by an obstacle; with planning on
    it succeeds, and nothing of the robot or what it carries touches any static twin (but
    the object its own support and the bin it goes into) during the whole execution."""
    out, _, _ = _run_with_contacts(obj, planning=False)
    assert out.status != "success" and obstacle in out.message, out.message
    out, contacts, ex = _run_with_contacts(obj, planning=True)
    assert out.status == "success", out.message
    assert ex.planned and contacts == set(), contacts


def test_a_guided_pose_inside_the_table_is_refused_and_the_arm_stays():
    """Guiding to z = -0.1 once put the gripper and wrist silently inside the table; now it
    is refused where dragged, said, the arm keeps its last valid pose, and a grasp taught
    right after is the valid pose, not the refused one."""
    from cells import new_session

    from studio.pose import DOWN_WXYZ, Pose

    session = new_session(load_scene(SCENES_DIR / "workbench.json"))
    cube = session.cell.world.pose_of("red_cube").position
    ok = Pose((cube[0], cube[1], 0.2), DOWN_WXYZ)
    assert session.guide(ok) is None
    q = session.robot_state().joints
    msg = session.guide(Pose((cube[0], cube[1], -0.1), DOWN_WXYZ))
    assert msg and "table" in msg
    assert session.transcript[-1].text == msg
    assert session.robot_state().joints == pytest.approx(q)
    assert session.robot_state().tcp.position[2] == pytest.approx(0.2, abs=1e-6)


def test_guiding_the_jaws_round_a_flat_object_on_the_table_is_allowed():
    """The pads may rest beside a flat object on the table, as its default grasp puts them."""
    from cells import new_session

    from studio.grasp import default_grasp

    scene = load_scene(SCENES_DIR / "workshop.json")
    session = new_session(scene)
    nut = scene.twin("nut_a")
    grasp = nut.pose.upright().compose(default_grasp(nut).grasp)
    assert session.guide(grasp) is None
    assert session.robot_state().tcp.distance(grasp)[0] < 1e-6


def test_a_planned_path_goes_over_the_wire_intact():
    """teachin-mqtt/1 carries the via points of a planned move (schema-checked both ways)."""
    from studio.remote.protocol import command_body, command_from, decode, encode
    from studio.robot import Command

    cmd = Command(
        "move_joints", joints=(0.1,) * 6, via=((0.2,) * 6, (0.3, 0.1, 0.2, 0.3, 0.4, 0.5))
    )
    back = command_from(decode("command", encode(command_body(cmd, "w1", "studio"), seq=1)))
    assert back.via == cmd.via and back.joints == cmd.joints


def test_the_kinematic_arm_follows_the_via_points():
    """The same planned joint path on the ideal arm: it passes through every via point."""
    from studio.kinematic import kinematic_cell
    from studio.robot import Command

    cell = kinematic_cell(load_scene(SCENES_DIR / "workbench.json"))
    via = ((0.6, -1.6, 1.6, -1.571, -1.571, 0.0),)
    goal = (0.6, -1.9, 1.9, -1.571, -1.571, 0.6)
    cid = cell.submit(Command("move_joints", joints=goal, via=via))
    nearest = np.inf
    while cell.result(cid) is None:
        cell.advance(1 / 120)
        nearest = min(nearest, float(np.max(np.abs(np.subtract(cell.state().joints, via[0])))))
    assert cell.result(cid).status == "ok"
    assert nearest < 0.02
    assert cell.state().joints == pytest.approx(goal, abs=1e-6)


@pytest.mark.parametrize("obj", ["cube", "bottle", "can", "shelf_box", "jar"])
def test_every_shelves_object_on_the_kinematic_arm(obj):
    """The planner serves every arm, not just pybullet: the kinematic cell picks them all."""
    from studio.execution.placement import PickPlace
    from studio.execution.skill import Execution, run_blocking
    from studio.kinematic import kinematic_cell

    scene = load_scene(SHELVES)
    cell = kinematic_cell(scene)
    out = run_blocking(cell, Execution(cell, scene, PickPlace.with_defaults(scene, obj, "bin")))
    assert out.status == "success", out.message
