"""Free moves of the arm outside a task's own steps: the hover over a Confirm candidate,
a guided pose's contacts, the straight move to a checked IK solution.

Each checks the cell's collision model first and plans round what it would touch.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from studio.motion.collision import CollisionModel
from studio.motion.planner import plan_path
from studio.motion.timing import collision_free_blend
from studio.pose import Pose
from studio.robot import Cell, Command, Joints
from studio.scene import Scene
from studio.ur10.kinematics import travel_time


def free_move_command(cell: Cell, scene: Scene, target: Pose, speed: float = 1.0) -> Command | None:
    """A move of the empty-handed arm to ``target`` that touches nothing (the hover over a
    candidate while Confirm asks): straight where free, planned where not, None if neither."""
    q = cell.arm.state().joints
    ik = cell.arm.kinematics.ik(target, q)
    if ik.joints is None:
        return None
    world = cell.world
    held = cell.gripper.state().held
    poses = [(t, world.pose_of(t.id)) for t in scene.twins if t.id != held]
    model = CollisionModel.of_cell(cell.arm.kinematics, scene, poses)
    if not model.state_free(q):  # guided into contact: straight, as before planning
        return Command("move", pose=target, speed=speed)
    goal = free_goal(model, ik.joints, ik.solutions, q)
    path = plan_path(model, q, goal)
    if not path.ok:
        return None
    if not path.planned:
        straight = Command("move", pose=target, speed=speed)
        return straight if goal == ik.joints else replace(straight_to(goal), speed=speed)
    blend = collision_free_blend(model, path.path)
    return Command("move_joints", joints=path.path[-1], via=path.via, blend=blend, speed=speed)


def guided_pose_hits(cell: Cell, scene: Scene, q: Joints) -> str | None:
    """What a guided arm pose would be inside, if anything: a static twin (the table, a shelf,
    a wall), or itself. Loose objects are left out (the jaws are guided round them), and the
    finger pads may rest on a surface as a grasp of a flat object puts them."""
    world = cell.world
    held = cell.gripper.state().held
    poses = [(t, world.pose_of(t.id)) for t in scene.twins if t.static and t.id != held]
    attached = None
    if held is not None and scene.has(held):
        attached = (scene.twin(held), cell.arm.state().tcp.inverse().compose(world.pose_of(held)))
    model = CollisionModel.of_cell(
        cell.arm.kinematics, scene, poses, attached, margin=0.0, pads_touch=True
    )
    return model.hits(q)


def straight_to(goal: Joints) -> Command:
    """The straight joint move to the IK solution the collision check chose. A ``move`` to the
    pose would let the arm take its own nearest solution, which may not be the one checked
    free (it was, on a rack's side panel)."""
    return Command("move_joints", joints=goal)


def free_goal(
    model: CollisionModel, nearest: Joints, solutions: Sequence[Joints], q: Joints
) -> Joints:
    """The IK solution quickest to reach that touches nothing (else the nearest: the planner
    then says what it touches)."""
    ranked = sorted(solutions, key=lambda s: travel_time(s, q))
    return next((s for s in ranked if model.state_free(s)), nearest)
