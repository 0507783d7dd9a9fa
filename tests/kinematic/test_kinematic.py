"""The ideal kinematic cell at the robot seam: exact motions, a tracked world, no pybullet.

Everything here goes through :class:`studio.robot.Cell` and
:func:`studio.robot.run_to_completion`, as the engine drives any back end.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pytest

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.grasp import (
    can_grasp,
    default_grasp,
    fits_in,
)
from studio.kinematic import KinematicRobot, kinematic_cell
from studio.kinematic.robot import OPEN_WIDTH
from studio.motion.trajectory import (
    CONTROL_PERIOD,
    joint_waypoints,
    speed_limits,
    trajectory,
)
from studio.paths import SCENES_DIR
from studio.pose import Pose, yaw_of
from studio.robot import Cell, Command, CommandResult, run_to_completion
from studio.scene import Scene, load_scene
from studio.ur10.model import HOME_JOINTS


@pytest.fixture()
def cell(scene) -> Cell:
    return kinematic_cell(scene)


def run(cell: Cell, kind: str, **kw) -> CommandResult:
    return run_to_completion(cell, Command(kind, **kw))


def grasp_poses(cell: Cell, obj: str) -> tuple[Pose, Pose]:
    """World pregrasp and grasp TCP poses of the object's default grasp, where it is now."""
    g = default_grasp(cell.world.scene.twin(obj))  # type: ignore[attr-defined]
    frame = cell.world.pose_of(obj).upright()
    return frame.compose(g.pregrasp), frame.compose(g.grasp)


def pick(cell: Cell, obj: str, force: float = 20.0) -> CommandResult:
    pre, grasp = grasp_poses(cell, obj)
    assert run(cell, "open").status == "ok"
    assert run(cell, "move", pose=pre).status == "ok"
    assert run(cell, "move", pose=grasp, linear=True, speed=0.5).status == "ok"
    return run(cell, "close", force=force)


def tcp(cell: Cell) -> Pose:
    return cell.state().tcp


def over(cell: Cell, xy, z: float) -> Pose:
    """The TCP at ``xy`` and height ``z``, turned as it is now."""
    return Pose((float(xy[0]), float(xy[1]), z), tcp(cell).wxyz)


def close_poses(a: Pose, b: Pose, tol: float) -> bool:
    dp, da = a.distance(b)
    return dp < tol and da < tol


# ----- the whole task, by commands ------------------------------------------------


def test_pick_and_place_by_commands(cell):
    scene = cell.world.scene
    res = pick(cell, "red_cube")
    assert res.status == "ok" and res.held == "red_cube" and "holding the red_cube" in res.message
    assert cell.state().held == "red_cube" and cell.state().gripper_closed
    assert cell.state().gripper_width == pytest.approx(0.05)

    grip = cell.world.pose_of("red_cube").relative_to(tcp(cell))
    cid = cell.submit(Command("move", pose=tcp(cell).translated(dz=0.15), linear=True,
                              watch_held="red_cube"))  # fmt: skip
    z0 = tcp(cell).position[2]
    while (res := cell.result(cid)) is None:
        cell.advance(CONTROL_PERIOD)
        here = cell.world.pose_of("red_cube").relative_to(tcp(cell))
        assert close_poses(here, grip, 1e-9)
    assert res.status == "ok" and res.held == "red_cube"
    assert tcp(cell).position[2] == pytest.approx(z0 + 0.15, abs=1e-9)
    assert cell.world.resting_in("red_cube") is None  # in the air

    box = cell.world.pose_of("box")
    assert run(cell, "move", pose=over(cell, box.position, 0.4), linear=True,
               watch_held="red_cube").status == "ok"  # fmt: skip
    res = run(cell, "move", pose=over(cell, box.position, 0.0), linear=True, speed=0.25,
              until_contact=True, watch_held="red_cube")  # fmt: skip
    assert res.status == "contact" and res.held == "red_cube"
    floor = box.position[2] - scene.twin("box").size[2] / 2 + scene.twin("box").wall
    assert cell.world.pose_of("red_cube").position[2] - 0.025 == pytest.approx(floor, abs=1e-4)

    res = run(cell, "open")
    assert res.status == "ok" and res.held is None
    assert cell.state().held is None and not cell.state().gripper_closed
    assert cell.world.resting_in("red_cube") == "box"
    assert cell.world.pose_of("red_cube").position[2] == pytest.approx(floor + 0.025, abs=1e-9)
    run(cell, "move", pose=tcp(cell).translated(dz=0.12), linear=True)
    assert cell.world.resting_in("red_cube") == "box"  # the retreat leaves it there


def test_a_drop_from_height_lands_on_the_table_with_its_yaw_kept(cell):
    pick(cell, "red_cube")
    turned = Pose.from_xyz_yaw((0.0, 0.0, 0.0), 0.5).compose(tcp(cell))  # about the base's z
    lifted = Pose((0.6, 0.05, 0.35), turned.wxyz)
    assert run(cell, "move", pose=lifted, watch_held="red_cube").status == "ok"
    yaw_held = _yaw(cell.world.pose_of("red_cube"))
    assert yaw_held == pytest.approx(0.5, abs=1e-6)
    run(cell, "open")
    landed = cell.world.pose_of("red_cube")
    assert landed.position[:2] == pytest.approx((0.6, 0.05), abs=1e-6)
    assert landed.position[2] == pytest.approx(0.025, abs=1e-9)  # the table's top is z = 0
    assert _yaw(landed) == pytest.approx(yaw_held, abs=1e-9)
    assert close_poses(landed, landed.upright(), 1e-9)
    assert cell.world.resting_in("red_cube") == "table"


def test_released_over_another_object_it_lands_on_its_top(cell):
    pick(cell, "red_cube")
    blue = cell.world.pose_of("blue_cube").position
    run(cell, "move", pose=tcp(cell).translated(dz=0.2), linear=True)
    run(cell, "move", pose=over(cell, blue, tcp(cell).position[2]), linear=True)
    run(cell, "open")
    assert cell.world.pose_of("red_cube").position[2] == pytest.approx(0.05 + 0.025, abs=1e-9)
    assert cell.world.resting_in("red_cube") == "blue_cube"


def test_a_guarded_lowering_onto_another_object_stops_at_its_top(cell):
    pick(cell, "red_cube")
    blue = cell.world.pose_of("blue_cube").position
    run(cell, "move", pose=tcp(cell).translated(dz=0.2), linear=True)
    run(cell, "move", pose=over(cell, blue, tcp(cell).position[2]), linear=True)
    res = run(cell, "move", pose=over(cell, blue, 0.0), linear=True, until_contact=True, speed=0.25)
    assert res.status == "contact"
    assert cell.world.pose_of("red_cube").position[2] == pytest.approx(0.075, abs=1e-4)


def test_an_empty_guarded_lowering_stops_with_the_fingertips_on_the_table(cell):
    start = over(cell, (0.6, 0.0), 0.2)
    assert run(cell, "move", pose=start).status == "ok"
    res = run(cell, "move", pose=over(cell, (0.6, 0.0), -0.1), linear=True, until_contact=True)
    assert res.status == "contact" and res.held is None
    assert tcp(cell).position[2] == pytest.approx(0.01, abs=1e-4)  # tips 1 cm below the TCP
    res = run(cell, "move", pose=over(cell, (0.6, 0.0), 0.1), linear=True, until_contact=True)
    assert res.status == "ok"  # up and away: nothing to touch


def test_unreachable_pose_changes_nothing(cell):
    before = cell.state()
    poses = {t: cell.world.pose_of(t) for t in cell.world.scene.ids}  # type: ignore[attr-defined]
    res = run(cell, "move", pose=Pose((2.5, 0.0, 0.3), tcp(cell).wxyz))
    assert res.status == "unreachable" and "reach" in res.message
    after = cell.state()
    assert after.joints == before.joints and not after.busy
    assert all(cell.world.pose_of(t) == p for t, p in poses.items())
    res = run(cell, "move", pose=Pose((2.5, 0.0, 0.3), tcp(cell).wxyz), linear=True)
    assert res.status == "unreachable" and cell.state().joints == before.joints


def test_stop_halts_within_one_control_step(cell):
    target = tcp(cell).translated(dx=0.3, dz=-0.2)
    cid = cell.submit(Command("move", pose=target))
    cell.advance(0.5)
    q = cell.state().joints
    sid = cell.submit(Command("stop"))
    assert cell.result(cid).status == "stopped"
    assert cell.result(sid).status == "ok"
    assert not cell.state().busy and cell.state().joints == q
    cell.advance(1.0)
    assert cell.state().joints == q


def test_a_new_command_replaces_the_running_one(cell):
    first = cell.submit(Command("move", pose=tcp(cell).translated(dx=0.3, dz=-0.2)))
    cell.advance(0.3)
    second = run(cell, "move_joints", joints=HOME_JOINTS)
    assert cell.result(first).status == "stopped" and "replaced" in cell.result(first).message
    assert second.status == "ok"
    assert cell.state().joints == pytest.approx(HOME_JOINTS, abs=1e-12)


@pytest.mark.parametrize("force", [0.0, -5.0, 500.0])
def test_close_outside_the_force_range_is_an_error(cell, force):
    _, grasp = grasp_poses(cell, "red_cube")
    run(cell, "move", pose=grasp)
    res = run(cell, "close", force=force)
    assert res.status == "error" and "force" in res.message
    assert cell.state().held is None and not cell.state().gripper_closed
    assert cell.state().gripper_width == pytest.approx(OPEN_WIDTH)


def test_closing_on_nothing_holds_nothing(cell):
    res = run(cell, "close", force=20.0)
    assert res.status == "ok" and res.held is None and res.message == "closed on nothing"
    s = cell.state()
    assert s.gripper_closed and s.held is None and s.gripper_width == pytest.approx(0.0)
    res = run(cell, "move", pose=tcp(cell).translated(dz=0.05), watch_held="red_cube")
    assert res.status == "dropped"  # told to watch a cube it does not hold


def test_the_jaws_take_the_simulators_time(cell):
    """0.4 s for the whole stroke, 0.25 s onto a 5 cm cube and back open (pybullet: 0.39, 0.275)."""

    def timed(cmd: Command) -> float:
        t0 = cell.state().time
        run_to_completion(cell, cmd, step=CONTROL_PERIOD)
        return cell.state().time - t0

    assert timed(Command("close", force=20.0)) == pytest.approx(0.4, abs=CONTROL_PERIOD)
    assert timed(Command("open")) == pytest.approx(0.4, abs=CONTROL_PERIOD)
    assert cell.state().gripper_width == pytest.approx(OPEN_WIDTH)
    assert timed(Command("open")) == pytest.approx(CONTROL_PERIOD)  # already open
    _, grasp = grasp_poses(cell, "red_cube")
    run(cell, "move", pose=grasp)
    assert timed(Command("close", force=20.0)) == pytest.approx(0.25, abs=2 * CONTROL_PERIOD)
    assert timed(Command("open")) == pytest.approx(0.25, abs=2 * CONTROL_PERIOD)


def test_too_wide_for_the_jaws_is_not_held(write_scene):
    office = load_scene(SCENES_DIR / "office.json")
    c = kinematic_cell(office)
    assert pick(c, "notebook").held is None  # 15 cm wide; the jaws open 10 cm


def test_motions_take_the_simulators_trajectory_time(cell):
    from studio.sim import robot as sim_robot
    from studio.sim.world import TIME_STEP

    # both back ends follow the set-points studio.motion.commands times, at one period
    assert CONTROL_PERIOD == pytest.approx(TIME_STEP * sim_robot.CONTROL_EVERY)
    kin = cell.arm.kinematics
    for target, speed in [(tcp(cell).translated(dx=0.3, dz=-0.2), 1.0),
                          (tcp(cell).translated(dy=0.4), 0.5)]:  # fmt: skip
        q0 = np.asarray(cell.state().joints)
        path = joint_waypoints(kin, q0, target)
        expected = len(trajectory(q0, path, speed_limits(speed), CONTROL_PERIOD)) * CONTROL_PERIOD
        t0 = cell.state().time
        res = run_to_completion(
            cell, Command("move", pose=target, speed=speed), step=CONTROL_PERIOD
        )
        assert res.status == "ok"
        assert cell.state().time - t0 == pytest.approx(expected, abs=CONTROL_PERIOD * 1.01)
        assert close_poses(tcp(cell), target, 1e-9)  # exactly there: the joints are the targets


def test_advance_carries_fractions_of_a_step(cell):
    t0 = cell.state().time
    for _ in range(240):
        cell.advance(1 / 480)  # half a control step each
    assert cell.state().time - t0 == pytest.approx(0.5, abs=1e-9)


def test_jog_sets_the_joints_at_once(cell):
    q = (0.3, -1.7, 1.6, -1.5, -1.571, 0.2)
    cell.arm.jog(q)
    s = cell.state()
    assert s.joints == pytest.approx(q, abs=1e-12) and not s.busy
    assert close_poses(s.tcp, cell.arm.kinematics.fk(q), 1e-12)


def test_reset_restores_the_scene_arm_and_jaws(cell, scene):
    pick(cell, "red_cube")
    run(cell, "move", pose=tcp(cell).translated(dz=0.2, dx=0.1), linear=True)
    run(cell, "open")
    run(cell, "close", force=10.0)
    assert cell.world.pose_of("red_cube") != scene.twin("red_cube").pose
    cell.world.reset()
    s = cell.state()
    assert s.joints == pytest.approx(HOME_JOINTS, abs=1e-12)
    assert not s.gripper_closed and s.held is None and s.gripper_width == pytest.approx(OPEN_WIDTH)
    assert all(cell.world.pose_of(t.id) == t.pose for t in scene.twins)


def test_no_pybullet_on_the_kinematic_path():
    code = (
        "import studio.kinematic, studio.tracked_world, studio.motion.trajectory, "
        "studio.geometry, sys; from studio.scene import load_scene; "
        "studio.kinematic.kinematic_cell(load_scene()); assert 'pybullet' not in sys.modules"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


# ----- the tracked world on its own: what a real arm without perception uses ---------------


def test_tracked_world_follows_any_tcp_source(scene):
    """No kinematic arm: a TCP that a test (or an RTDE reader) sets is all it needs."""
    from studio.tracked_world import TrackedWorld

    _, grasp = grasp_poses(kinematic_cell(scene), "red_cube")
    now = {"tcp": grasp}
    world = TrackedWorld(scene, tcp=lambda: now["tcp"])
    assert world.twin_at(grasp) == "red_cube"
    assert world.twin_at(grasp.translated(dz=0.02)) == "red_cube"  # within the studio's 4 cm
    assert world.twin_at(grasp.translated(dz=0.2)) is None
    world.attach("red_cube", grasp)
    assert world.held == "red_cube"
    now["tcp"] = grasp.translated(dx=-0.2, dy=0.8, dz=0.3)  # over the box
    assert world.pose_of("red_cube").position == pytest.approx((0.35, 0.62, 0.325), abs=1e-9)
    box_floor = 0.01
    assert world.clearance(now["tcp"]) == pytest.approx(0.3 - box_floor, abs=1e-9)
    assert world.resting_in("red_cube") is None
    assert world.release(now["tcp"]) == "red_cube" and world.held is None
    assert world.pose_of("red_cube").position[2] == pytest.approx(box_floor + 0.025, abs=1e-9)
    assert world.resting_in("red_cube") == "box"
    world.reset()
    assert world.pose_of("red_cube") == scene.twin("red_cube").pose


# ----- every graspable twin of every shipped scene -----------------------------------------


def pick_and_place(cell: Cell, scene: Scene, obj: str, dest: str, release: str = "place"):
    """The studio's own execution of a pick-and-place (the skill every back end runs), on
    ``cell``: the same code path as ``studio pick``, not a copy of it."""
    task = PickPlace.with_defaults(scene, obj, dest, release=release)
    return run_blocking(cell, Execution(cell, scene, task))


_SCENES = {p.stem: load_scene(p) for p in sorted(SCENES_DIR.glob("*.json"))}


def _every_graspable():
    for name, scene in _SCENES.items():
        containers = [t for t in scene.twins if t.container]
        for t in scene.graspable:
            if not can_grasp(t):
                continue
            for c in containers:
                if fits_in(t, c):
                    # the default scene in the fast tier, every other scene in the full suite
                    marks = () if name == "workbench" else (pytest.mark.matrix,)
                    yield pytest.param(name, t.id, c.id, id=f"{name}-{t.id}-{c.id}", marks=marks)


@pytest.mark.parametrize("release", ["place", "drop"])
@pytest.mark.parametrize("name, obj, dest", list(_every_graspable()))
def test_every_graspable_twin_into_every_container_it_fits(name, obj, dest, release):
    scene = _SCENES[name]
    c = kinematic_cell(scene)
    res = pick_and_place(c, scene, obj, dest, release)
    assert res.status == "success", res.message
    assert c.world.resting_in(obj) == dest
    landed = c.world.pose_of(obj)
    floor = c.world.pose_of(dest).position[2] - scene.twin(dest).size[2] / 2
    assert landed.position[2] - scene.twin(obj).size[2] / 2 == pytest.approx(
        floor + scene.twin(dest).wall, abs=1e-3
    )


def test_an_object_across_a_rim_is_not_in_the_container():
    """The 16 cm stapler cannot go into an 8 cm pen pot: it lies across the rim."""
    scene = _SCENES["office"]
    c = kinematic_cell(scene)
    assert not fits_in(scene.twin("stapler"), scene.twin("pen_holder"))
    pick_and_place(c, scene, "stapler", "pen_holder", "drop")
    rim = c.world.pose_of("pen_holder").position[2] + scene.twin("pen_holder").size[2] / 2
    assert c.world.pose_of("stapler").position[2] == pytest.approx(rim + 0.025, abs=1e-6)
    assert c.world.resting_in("stapler") != "pen_holder"


def test_many_times_faster_than_real_time(scene):
    """A whole pick-and-place by commands (its speed, robot seconds per wall second, is
    measured in bench/sim_speed.py: no test asserts a wall-clock time)."""
    robot = KinematicRobot(scene)
    c = robot.cell
    pick_and_place(c, scene, "red_cube", "box")  # warm caches and imports
    c.world.reset()
    t0, wall0 = c.state().time, time.perf_counter()
    assert pick_and_place(c, scene, "red_cube", "box").status == "success"
    sim, wall = c.state().time - t0, time.perf_counter() - wall0
    assert sim > 5.0 and wall > 0.0


def _yaw(p: Pose) -> float:
    return float(math.remainder(yaw_of(p.wxyz), 2 * math.pi))


@pytest.mark.physics
@pytest.mark.parametrize(
    "obj, dest, release", [("red_cube", "box", "place"), ("green_cylinder", "tray", "drop")]
)
def test_the_same_commands_on_pybullet_end_alike_in_about_the_same_time(scene, obj, dest, release):
    """Same trajectories, so the same robot time within a few per cent; same resting place."""
    from studio.sim.robot import sim_cell

    ends = []
    for make in (kinematic_cell, sim_cell):
        c = make(scene)
        try:
            t0 = c.state().time
            assert pick_and_place(c, scene, obj, dest, release).status == "success"
            ends.append(
                (c.world.resting_in(obj), c.world.pose_of(obj).position, c.state().time - t0)
            )
        finally:
            c.close()
    (kin_in, kin_at, kin_t), (sim_in, sim_at, sim_t) = ends
    assert kin_in == sim_in == dest
    assert np.allclose(kin_at, sim_at, atol=0.005)
    assert kin_t == pytest.approx(sim_t, rel=0.05)
