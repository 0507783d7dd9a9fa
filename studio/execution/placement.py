"""From a task's parameter values to robot motions, through the narrow robot interface.

The task model decides *which* transition comes next; this module knows *how*
the arm realises each one: the world poses of P_pre, P_g, P_post, P_d and P_r
computed from object-relative Pregrasp/Grasp/Postgrasp and the object's current
pose, the destination's geometry, and the Release mode. It reads the world
only through the robot seam (:class:`studio.robot.Cell`: arm, gripper, world
model), so it runs the same on the simulator, the kinematic arm, over MQTT, or on
a real arm. Each step it completes is reported as the task model's own parameter
(Pre, G, F, Post, D, R), so the model follows execution by value, not by counting.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from studio.execution import grasp_fit
from studio.formats.taskfile import SurfacePoint
from studio.geometry import support_height
from studio.grasp import (
    MAX_GRASP_WIDTH,
    PAD_REACH,
    GraspPoses,
    default_force,
    default_grasp,
    grasp_width,
    lift_waypoints,
)
from studio.motion.collision import CollisionModel
from studio.motion.planner import the
from studio.pose import Pose, Wxyz, yaw_of
from studio.robot import Cell, WorldModel
from studio.scene import PERSON, Scene, Twin
from studio.task.model import Param, TaskState, value
from studio.world.places import free_spot, handover_point, top_level_centre

#: How near (rad, any joint) a previewed path must start and end to the real arm's joints.
FOLLOW_TOLERANCE = 0.01
RIM_CLEARANCE = 0.05  # object bottom above a container's rim when carried in / dropped
SURFACE_CLEARANCE = 0.08
#: a spot on a rack's level may sit this far above its board and still name it
LEVEL_SLACK = 0.01
RETREAT = 0.12
CARRY_CLEARANCE = 0.05
PALM_CLEARANCE = 0.015  # the palm's bottom this far above a container's rim at the lowest
MAX_CARRY_HEIGHT = 0.65


@dataclass(frozen=True)
class Destination:
    """Where the object goes: a container or surface twin, a point on a surface, or the person."""

    twin: str
    point: tuple[float, float, float] | None = None

    def to_json(self) -> Any:
        return self.twin if self.point is None else {"twin": self.twin, "point": list(self.point)}


@dataclass(frozen=True)
class PickPlace:
    """All seven parameter values, concrete: I = {O, Pre, G, F, Post, D, R}."""

    object: str
    pregrasp: Pose
    grasp: Pose
    postgrasp: Pose
    force: float
    destination: Destination
    release: str = "place"
    #: Pregrasp or Grasp was taught: the planner checks it but never swaps it for another
    taught_grasp: bool = False

    @staticmethod
    def with_defaults(
        scene: Scene, object_id: str, destination: Destination | str, **given: Any
    ) -> PickPlace:
        """Fill whatever was not taught from the object's descriptor (the paper's defaults)."""
        twin = scene.twin(object_id)
        g = default_grasp(
            twin, given.pop("approach", None) or "above", scene.robot_base.position[:2]
        )
        dest = destination if isinstance(destination, Destination) else Destination(destination)
        values: dict[str, Any] = {
            "pregrasp": g.pregrasp,
            "grasp": g.grasp,
            "postgrasp": g.postgrasp,
            "force": default_force(twin),
            "release": "place",
        }
        values.update({k: v for k, v in given.items() if v is not None})
        return PickPlace(object=object_id, destination=dest, **values)


@dataclass(frozen=True)
class Waypoints:
    """World-frame TCP poses of one pick-and-place, computed before anything moves."""

    pregrasp: Pose
    grasp: Pose
    postgrasp: Pose
    above_destination: Pose
    release: Pose
    retreat: Pose
    #: the transit at a safe height: straight up, straight across, then down to P_d
    carry: tuple[Pose, ...] = ()
    #: the straight lines from the grasp to the postgrasp, ending at it (a pull-out from
    #: under a shelf: lift off, draw out level, rise; else straight up)
    lift: tuple[Pose, ...] = ()


class PlanError(ValueError):
    """The task cannot be carried out as given (unknown twin, unreachable pose...)."""

    def __init__(self, status: str, message: str) -> None:
        super().__init__(message)
        self.status = status


def plan_waypoints(cell: Cell, scene: Scene, task: PickPlace) -> Waypoints:
    """All world poses for the task, each checked reachable: nothing moves if one is not."""
    if not scene.has(task.object):
        raise PlanError("error", f"unknown object '{task.object}'")
    obj_twin = scene.twin(task.object)
    if grasp_width(obj_twin) > MAX_GRASP_WIDTH:
        raise PlanError(
            "error",
            f"the {obj_twin.name} is {grasp_width(obj_twin) * 100:.0f} cm wide; "
            f"my gripper opens only {MAX_GRASP_WIDTH * 100:.0f} cm",
        )
    obj = cell.world.pose_of(task.object)
    upright = obj.upright()
    pre, grasp, post = (upright.compose(p) for p in (task.pregrasp, task.grasp, task.postgrasp))
    above, release = destination_poses(cell, scene, task, obj_twin, upright)
    retreat = release.translated(dz=RETREAT)
    carry = carry_path(cell, scene, task, obj_twin, post, above)
    wp = Waypoints(pre, grasp, post, above, release, retreat, carry, lift_waypoints(grasp, post))
    named = [
        (n, getattr(wp, n))
        for n in ("pregrasp", "grasp", "postgrasp", "above_destination", "release")
    ]
    for name, pose in named + [("carry", p) for p in carry] + [("lift", p) for p in wp.lift]:
        if not cell.reachable(pose):
            pos = ", ".join(f"{v:.2f}" for v in pose.position)
            raise PlanError(
                "unreachable",
                f"the {name.replace('_', ' ')} pose ({pos}) is out of the arm's reach",
            )
    return wp


def fit_grasp(cell: Cell, scene: Scene, task: PickPlace) -> tuple[PickPlace, str]:
    """The task with a grasp that touches nothing, and what to say if it is not the task's own
    (:mod:`studio.execution.grasp_fit`); a taught grasp is only checked."""
    own = GraspPoses(task.pregrasp, task.grasp, task.postgrasp)
    fitted = grasp_fit.fit(cell, scene, task.object, own, task.taught_grasp)
    if fitted.poses is not None:
        g = fitted.poses
        return replace(task, pregrasp=g.pregrasp, grasp=g.grasp, postgrasp=g.postgrasp), fitted.note
    twin = scene.twin(task.object)
    taught = "the taught grasp" if task.taught_grasp else "any grasp I know"
    raise PlanError(
        "unreachable",
        f"I can't take the {twin.name} with {taught} without hitting {the(fitted.hit)}",
    )


def check_place(cell: Cell, scene: Scene, task: PickPlace, above: Pose) -> None:
    """Refuse, before anything moves, a place whose way in is blocked at its start: the object
    held above the destination would be in something ("under the bench", from above). Said
    then, not after the object was picked and lifted."""
    kin, world = cell.arm.kinematics, cell.world
    obj = scene.twin(task.object)
    rest = [(t, world.pose_of(t.id)) for t in scene.twins if t.id != task.object]
    holding = CollisionModel.of_cell(kin, scene, rest, (obj, task.grasp.inverse()))
    ik = kin.ik(above, cell.arm.state().joints)
    if ik.joints is None:
        return  # unreachable is said by the motion, in its own words
    hits = [holding.hits(q) for q in ik.solutions]
    if all(h is not None for h in hits):
        hit = holding.hits(ik.joints) or next(h for h in hits if h is not None)
        raise PlanError(
            "unreachable",
            f"I can't bring the {obj.name} down to the {_dest_name(scene, task)} from above "
            f"without hitting {the(hit)}",
        )


def _dest_name(scene: Scene, task: PickPlace) -> str:
    d = task.destination.twin
    return scene.twin(d).name if scene.has(d) else str(d)


def carry_path(
    cell: Cell, scene: Scene, task: PickPlace, obj: Twin, post: Pose, above: Pose
) -> tuple[Pose, ...]:
    """Up, across and down at a height that clears every other twin's top.

    The execution knows no obstacle model beyond the twins, so the transit stays
    above all of them (shelves included) with the carried object's bottom
    ``CARRY_CLEARANCE`` over the highest; straight lines keep that height all the way.
    """
    below_tcp = task.grasp.position[2] + obj.size[2] / 2  # object bottom under the TCP
    tops = [
        cell.world.pose_of(t.id).position[2] + t.size[2] / 2 for t in scene.twins if t.id != obj.id
    ]
    z = max(
        [post.position[2], above.position[2], *(top + below_tcp + CARRY_CLEARANCE for top in tops)]
    )
    z = min(z, MAX_CARRY_HEIGHT)
    up = Pose((post.position[0], post.position[1], z), post.wxyz)
    over = Pose((above.position[0], above.position[1], z), above.wxyz)
    return tuple(p for p in (up, over) if p.distance(post)[0] > 1e-3 or p is over)


def destination_poses(
    cell: Cell, scene: Scene, task: PickPlace, obj: Twin, obj_pose: Pose
) -> tuple[Pose, Pose]:
    """The TCP above the destination, and where it releases (placing: resting; dropping: above)."""
    dest = task.destination
    if dest.twin == PERSON:
        hand = handover_point(scene)
        tcp = Pose(hand, obj_pose.compose(task.grasp).wxyz)
        return tcp, tcp
    if not scene.has(dest.twin):
        raise PlanError("error", f"unknown destination '{dest.twin}'")
    target = scene.twin(dest.twin)
    tpose = cell.world.pose_of(target.id)
    top = tpose.position[2] + target.size[2] / 2
    if target.container:
        floor = tpose.position[2] - target.size[2] / 2 + target.wall
        xy = dest.point[:2] if dest.point else tpose.position[:2]
        lift = top + RIM_CLEARANCE - floor
    else:
        xy = dest.point[:2] if dest.point else free_spot(cell.world, scene, target, obj)
        if target.shelving and not dest.point:  # "on the rack": its top level's middle
            xy = top_level_centre(target, tpose)
        floor = top
        if target.shelving:  # the board the spot is on (a point names its level), else the highest
            ceiling = dest.point[2] + LEVEL_SLACK if dest.point else math.inf
            floor = support_height(target, tpose, xy, ceiling) or top
        lift = SURFACE_CLEARANCE
    wxyz = obj_pose.wxyz
    if not pointing_down(obj_pose.compose(task.grasp)):
        wxyz = _facing_away(scene, task.grasp, obj, target, tpose, xy)
    resting = Pose((xy[0], xy[1], floor + obj.size[2] / 2 + 0.002), wxyz)
    place_tcp = resting.compose(task.grasp)
    above = place_tcp.translated(dz=lift)
    if target.container:
        # a deep container: the palm stays above the rim, the object is let go from there
        lowest = top - PAD_REACH + PALM_CLEARANCE
        if place_tcp.position[2] < lowest:
            place_tcp = Pose((*place_tcp.position[:2], lowest), place_tcp.wxyz)
        if not pointing_down(place_tcp):
            place_tcp = _clear_of(cell, scene, target, place_tcp)
    return above, (above if task.release == "drop" else place_tcp)


#: How far open jaws are drawn back, level, off an object let go from the side (metres).
SIDE_BACK_OFF = 0.08


def backed_off(tcp: Pose, distance: float) -> Pose:
    """The TCP drawn back level the way the gripper came in: lifting open jaws straight up
    from an object held from the side can carry it along (a tilted can wedged between the
    fingers in pybullet); drawn back, they slide off it. Level, so the fingers, released
    above a container's rim, stay above it."""
    approach = tcp.matrix()[:3, 2].copy()
    approach[2] = 0.0
    norm = float(np.linalg.norm(approach))
    if norm < 1e-6:
        return tcp
    dx, dy = (-distance * approach[:2] / norm).tolist()
    return tcp.translated(dx=dx, dy=dy)


def pointing_down(tcp: Pose) -> bool:
    """Whether the gripper points (nearly) straight down, as a grasp from above holds it."""
    return float(tcp.matrix()[2, 2]) < -0.9


def _facing_away(
    scene: Scene, grasp: Pose, obj: Twin, target: Twin, tpose: Pose, xy: Sequence[float]
) -> Wxyz:
    """The object's orientation at the destination when it is held from the side: turned so
    that the gripper points away from the robot's base there (the arm reaching forward, as it
    reaches best), a quarter turn further where a box would not fit the container that way."""
    along = grasp.matrix()[:3, 2]  # the gripper's approach in the object's frame
    bx, by, _ = scene.robot_base.position
    yaw = math.atan2(xy[1] - by, xy[0] - bx) - math.atan2(along[1], along[0])
    turns = [yaw + k * math.pi / 2 for k in (0, 1, 2, 3)]
    fit = next((y for y in turns if _fits_turned(obj, y, target, tpose)), yaw)
    return Pose.from_xyz_yaw((0.0, 0.0, 0.0), fit).wxyz


def _fits_turned(obj: Twin, yaw: float, target: Twin, tpose: Pose) -> bool:
    """Whether a box turned by ``yaw`` lies within a box container's inner footprint."""
    if not target.container or obj.shape == "cylinder" or target.shape == "cylinder":
        return True
    rel = yaw - yaw_of(tpose.wxyz)
    c, s = abs(math.cos(rel)), abs(math.sin(rel))
    ex = c * obj.size[0] + s * obj.size[1]
    ey = s * obj.size[0] + c * obj.size[1]
    inner = [v - 2 * target.wall - 0.01 for v in target.size[:2]]
    return ex <= inner[0] and ey <= inner[1]


#: How far a release may be raised to keep the arm out of a container, metres.
MAX_RELEASE_RAISE = 0.25


def _clear_of(cell: Cell, scene: Scene, container: Twin, tcp: Pose) -> Pose:
    """The release raised (centimetre by centimetre) until the arm and the gripper are clear of
    the container's walls: held from the side, the wrist lies level with the jaws, and the
    object is let go from higher up."""
    kin, q = cell.arm.kinematics, cell.arm.state().joints
    model = CollisionModel.of_cell(kin, scene, [(container, cell.world.pose_of(container.id))])
    for k in range(int(MAX_RELEASE_RAISE * 100) + 1):
        p = tcp.translated(dz=k / 100)
        ik = kin.ik(p, q)
        if ik.joints is not None and any(model.state_free(s) for s in ik.solutions):
            return p
    return tcp


def pick_place_of(state: TaskState, world: WorldModel) -> PickPlace:
    """The concrete task of a taught state: every value, taught or default, and where a
    surface point is now (it is kept in its surface's frame)."""
    v = {p: value(state, p) for p in Param}
    dest = v[Param.D]
    if isinstance(dest, SurfacePoint):
        at = world.pose_of(dest.twin).compose(Pose(dest.point)).position
        destination = Destination(dest.twin, at)
    else:
        destination = Destination(str(dest))
    return PickPlace(
        object=v[Param.O],
        pregrasp=v[Param.PRE],
        grasp=v[Param.G],
        postgrasp=v[Param.POST],
        force=float(v[Param.F]),
        destination=destination,
        release=str(v[Param.R] or "place"),
        taught_grasp=Param.G in state.memory or Param.PRE in state.memory,
    )


# ----- running it ------------------------------------------------------------
