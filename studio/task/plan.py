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
import time
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import viser.transforms as tf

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
from studio.motion.planner import JointPath, plan_path, the
from studio.motion.timing import collision_free_blend
from studio.motion.trajectory import linear_waypoints
from studio.pose import Pose, Wxyz
from studio.robot import Cell, Command, CommandResult, Joints, WorldModel
from studio.scene import Scene, Twin
from studio.task import grasp_fit
from studio.task.model import Param, TaskState, value
from studio.task.taskfile import SurfacePoint
from studio.ur10.kinematics import travel_time

PERSON = "person"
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
HANDOVER_DISTANCE = 0.9
HANDOVER_HEIGHT = 0.35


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
    (:mod:`studio.task.grasp_fit`); a taught grasp is only checked."""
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
    if not _pointing_down(obj_pose.compose(task.grasp)):
        wxyz = _facing_away(scene, task.grasp, obj, target, tpose, xy)
    resting = Pose((xy[0], xy[1], floor + obj.size[2] / 2 + 0.002), wxyz)
    place_tcp = resting.compose(task.grasp)
    above = place_tcp.translated(dz=lift)
    if target.container:
        # a deep container: the palm stays above the rim, the object is let go from there
        lowest = top - PAD_REACH + PALM_CLEARANCE
        if place_tcp.position[2] < lowest:
            place_tcp = Pose((*place_tcp.position[:2], lowest), place_tcp.wxyz)
        if not _pointing_down(place_tcp):
            place_tcp = _clear_of(cell, scene, target, place_tcp)
    return above, (above if task.release == "drop" else place_tcp)


#: How far open jaws are drawn back, level, off an object let go from the side (metres).
SIDE_BACK_OFF = 0.08


def _backed_off(tcp: Pose, distance: float) -> Pose:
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


def _pointing_down(tcp: Pose) -> bool:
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
    rel = yaw - float(tf.SO3(np.asarray(tpose.wxyz)).compute_yaw_radians())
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


def top_level_centre(rack: Twin, pose: Pose) -> tuple[float, float]:
    """Where "on the rack" puts a thing: the middle of its highest board."""
    top = max(rack.parts, key=lambda p: p.center[2] + p.size[2] / 2)
    x, y, _ = pose.compose(Pose(top.center)).position
    return x, y


def handover_point(scene: Scene) -> tuple[float, float, float]:
    """Between the robot and the person, within easy reach of both."""
    bx, by, _ = scene.robot_base.position
    px, py, _ = scene.person_position
    d = math.hypot(px - bx, py - by) or 1.0
    k = min(HANDOVER_DISTANCE, 0.8 * d) / d
    return (bx + (px - bx) * k, by + (py - by) * k, HANDOVER_HEIGHT)


def free_spot(world: WorldModel, scene: Scene, surface: Twin, obj: Twin) -> tuple[float, float]:
    """A reachable point on a surface as far as possible from every other twin."""
    sp = world.pose_of(surface.id).position
    others = [world.pose_of(t.id).position for t in scene.twins if not t.surface and t.id != obj.id]
    radii = [max(t.size[0], t.size[1]) / 2 for t in scene.twins if not t.surface and t.id != obj.id]
    bx, by, _ = scene.robot_base.position
    px, py, _ = scene.person_position
    toward = np.array([px - bx, py - by]) / (math.hypot(px - bx, py - by) or 1.0)
    best, best_score = (sp[0], sp[1]), -1e9
    for gx in np.linspace(-surface.size[0] / 2 + 0.05, surface.size[0] / 2 - 0.05, 15):
        for gy in np.linspace(-surface.size[1] / 2 + 0.05, surface.size[1] / 2 - 0.05, 15):
            x, y = sp[0] + gx, sp[1] + gy
            r = math.hypot(x - bx, y - by)
            if not 0.45 <= r <= 0.9 or np.dot([x - bx, y - by], toward) < 0.3 * r:
                continue  # within easy reach, on the person's side of the robot
            clear = min(
                (
                    math.hypot(x - o[0], y - o[1]) - rad
                    for o, rad in zip(others, radii, strict=True)
                ),
                default=1.0,
            )
            score = min(clear, 0.25) - 0.05 * abs(r - 0.65)
            if score > best_score:
                best, best_score = (float(x), float(y)), score
    return best


def spot_beside(
    world: WorldModel,
    scene: Scene,
    landmark: Twin,
    obj: Twin,
    towards: tuple[float, float] | None = None,
) -> tuple[float, float]:
    """A point next to ``landmark`` ("next to the mug"): the clear, reachable side nearest the
    robot; with ``towards`` (a floor-plan direction), a side within 60 degrees of it if one is
    clear ("to the left of the mug"), else any side."""
    lp = world.pose_of(landmark.id).position
    gap = max(landmark.size[:2]) / 2 + max(obj.size[:2]) / 2 + 0.04
    others = [(world.pose_of(t.id).position, max(t.size[:2]) / 2) for t in scene.twins
              if not t.surface and t.id not in (obj.id, landmark.id)]  # fmt: skip
    bx, by, _ = scene.robot_base.position
    best, best_score = None, -1e9
    for k in range(12):
        a = 2 * math.pi * k / 12
        if towards is not None and math.cos(a) * towards[0] + math.sin(a) * towards[1] < 0.5:
            continue
        x, y = lp[0] + gap * math.cos(a), lp[1] + gap * math.sin(a)
        r = math.hypot(x - bx, y - by)
        if not 0.4 <= r <= 1.0:
            continue
        clear = min((math.hypot(x - o[0], y - o[1]) - rad for o, rad in others), default=1.0)
        score = min(clear, 0.15) - 0.1 * abs(r - 0.7)
        if clear > max(obj.size[:2]) / 2 + 0.01 and score > best_score:
            best, best_score = (float(x), float(y)), score
    if best is None and towards is not None:
        return spot_beside(world, scene, landmark, obj)
    return best if best is not None else (float(lp[0]), float(lp[1]))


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


@dataclass
class Outcome:
    """What ``studio pick`` prints: the result of one execution."""

    status: str
    object: str
    destination: str
    placed_in: str | None = None
    final_position: tuple[float, float, float] | None = None
    sim_seconds: float = 0.0
    wall_seconds: float = 0.0
    message: str = ""

    def to_json(self) -> dict[str, Any]:
        pos = None if self.final_position is None else [round(v, 4) for v in self.final_position]
        return {
            "status": self.status,
            "object": self.object,
            "destination": self.destination,
            "placed_in": self.placed_in,
            "final_position": pos,
            "sim_seconds": round(self.sim_seconds, 3),
            "wall_seconds": round(self.wall_seconds, 3),
            "message": self.message,
        }


#: The parameter whose transition the robot just carried out (Pre, G, F, Post, D, R);
#: the task model takes exactly that transition (a mismatch is a bug and raises).
StepCallback = Callable[[Param], None]
#: The order execution walks, as the paper's task model does.
EXECUTION_ORDER = (Param.PRE, Param.G, Param.F, Param.POST, Param.D, Param.R)


@dataclass
class Execution:
    """One pick-and-place in progress; :meth:`poll` after each ``robot.advance``.

    A generator walks the paper's order (Pre, G, F, Post, D, R), submitting one
    command at a time and waiting for its single result, so the caller owns time:
    a script line, a Stop button or a drop can step in between any two steps.
    """

    cell: Cell
    scene: Scene
    task: PickPlace
    on_step: StepCallback | None = None
    #: plan collision-free free-space motions (off: straight moves only, as before #12)
    planning: bool = True
    outcome: Outcome | None = None
    #: the last parameter carried out (None before the first)
    last: Param | None = None
    #: every free-space motion that needed the planner, in order
    planned: list[JointPath] = field(default_factory=list)
    #: what the person should hear before it moves ("I'll take it from the side: ..."), or ""
    note: str = ""
    #: planned paths to follow, in order, instead of planning (a preview's; each is checked
    #: free again and used only where it starts where the arm is)
    follow: list[JointPath] = field(default_factory=list)
    #: the via points of the planned way to the pregrasp (the carry may leave by them)
    _way_in: tuple[Joints, ...] = ()
    _gen: Generator[Command, CommandResult, Outcome] | None = field(default=None, repr=False)
    _pending: str | None = None
    _t0: float = 0.0
    _wall0: float = 0.0

    def start(self) -> None:
        self._t0, self._wall0 = self.cell.arm.state().time, time.perf_counter()
        self._gen = self._steps()
        self._submit(next(self._gen))

    def poll(self) -> Outcome | None:
        if self.outcome is not None or self._gen is None or self._pending is None:
            return self.outcome
        res = self.cell.result(self._pending)
        if res is None:
            return None
        try:
            self._submit(self._gen.send(res))
        except StopIteration as done:
            self._finish(done.value)
        return self.outcome

    def abort(self, status: str, message: str) -> Outcome:
        self.cell.submit(Command("stop"))
        outcome = self._outcome(status, message)
        self._finish(outcome)
        return outcome

    def _submit(self, cmd: Command) -> None:
        self._pending = self.cell.submit(cmd)

    def _finish(self, outcome: Outcome) -> None:
        self._gen, self._pending = None, None
        outcome.sim_seconds = self.cell.arm.state().time - self._t0
        outcome.wall_seconds = time.perf_counter() - self._wall0
        self.outcome = outcome

    def _reached(self, p: Param) -> None:
        self.last = p
        if self.on_step:
            self.on_step(p)

    @property
    def progress(self) -> float:
        """0 before the first step, 1 once released."""
        return (
            0.0
            if self.last is None
            else (EXECUTION_ORDER.index(self.last) + 1) / len(EXECUTION_ORDER)
        )

    def _steps(self) -> Generator[Command, CommandResult, Outcome]:
        try:
            wp = plan_waypoints(self.cell, self.scene, self.task)  # the task's own terms first
            if self.planning and self.cell.gripper.state().held != self.task.object:
                self.task, fitted = fit_grasp(self.cell, self.scene, self.task)
                self.note += fitted
                wp = plan_waypoints(self.cell, self.scene, self.task)
                check_place(self.cell, self.scene, self.task, wp.above_destination)
            t = self.task
        except PlanError as exc:
            yield Command("stop")
            return self._outcome(exc.status, str(exc))
        held = t.object
        if self.cell.gripper.state().held == held:
            # resumed after a stop with the object still in the gripper: carry on from here
            for p in (Param.PRE, Param.G, Param.F, Param.POST):
                self._reached(p)
            here = self.cell.arm.state().tcp
            wp = replace(
                wp,
                carry=carry_path(
                    self.cell, self.scene, t, self.scene.twin(held), here, wp.above_destination
                ),
            )
        else:
            failure = yield from self._pick(wp, held)
            if failure is not None:
                return failure
        for cmd in self._carry(wp, held):
            if isinstance(cmd, Outcome):
                return cmd
            res = yield cmd
            if res.status != "ok":
                return self._outcome(_status(res), res.message)
        self._reached(Param.D)
        if t.release == "place" and t.destination.twin != PERSON:
            res = yield Command(
                "move",
                pose=wp.release.translated(dz=-0.01),
                linear=True,
                speed=0.25,
                watch_held=held,
                until_contact=True,
            )
            if res.status not in ("ok", "contact"):
                return self._outcome(_status(res), res.message)
        yield Command("open")
        self._reached(Param.R)
        tcp = self.cell.arm.state().tcp
        if not _pointing_down(tcp):  # held from the side: slide the jaws off it, then rise
            tcp = _backed_off(tcp, SIDE_BACK_OFF)
            yield Command("move", pose=tcp, linear=True)
        yield Command("move", pose=tcp.translated(dz=RETREAT), linear=True)
        for _ in range(3):  # let the object come to rest before judging where it is
            res = yield Command("open")
        return self._judge()

    def _pick(self, wp: Waypoints, held: str) -> Generator[Command, CommandResult, Outcome | None]:
        """Pre, G, F and Post: approach, grasp with force F, lift. None when it all went well."""
        yield Command("open")
        move = self._free_move(wp.pregrasp, None, f"reach the {self._name(held)}")
        if isinstance(move, Outcome):
            return move
        res = yield move
        if res.status != "ok":
            return self._outcome(_status(res), res.message)
        self._reached(Param.PRE)
        res = yield Command("move", pose=wp.grasp, linear=True, speed=0.5)
        if res.status != "ok":
            return self._outcome(_status(res), res.message)
        self._reached(Param.G)
        res = yield Command("close", force=self.task.force)
        if res.held != held:
            yield Command("open")
            return self._outcome("missed", f"the gripper closed but is not holding the {held}")
        self._reached(Param.F)
        for pose in wp.lift or (wp.postgrasp,):
            res = yield Command("move", pose=pose, watch_held=held, linear=True, speed=0.5)
            if res.status != "ok":
                return self._outcome(_status(res), res.message)
        self._reached(Param.POST)
        return None

    # ----- free-space motions: straight where free, planned where not -----

    def _name(self, twin_id: str) -> str:
        return self.scene.twin(twin_id).name if self.scene.has(twin_id) else twin_id

    def _model(self, held: str | None) -> CollisionModel:
        """The cell as it is now: every twin where the world model says, the held one attached."""
        world, kin = self.cell.world, self.cell.arm.kinematics
        poses = [(t, world.pose_of(t.id)) for t in self.scene.twins if t.id != held]
        attached = None
        if held is not None:
            in_tcp = self.cell.arm.state().tcp.inverse().compose(world.pose_of(held))
            attached = (self.scene.twin(held), in_tcp)
        return CollisionModel.of_cell(kin, self.scene, poses, attached)

    def _free_move(
        self, target: Pose, held: str | None, doing: str, retrace: tuple[Joints, ...] = ()
    ) -> Command | Outcome:
        """A move to ``target`` that touches nothing: today's straight joint move where that is
        free, a planned joint path where it is not, or an outcome naming what is in the way.
        ``retrace``: the way in, reversed, to leave by (see :func:`plan_path`)."""
        straight = Command("move", pose=target, watch_held=held)
        if not self.planning:
            return straight
        q = self.cell.arm.state().joints
        ik = self.cell.arm.kinematics.ik(target, q)
        if ik.joints is None:
            return straight  # the arm itself says why it cannot reach
        model = self._model(held)
        if not model.state_free(q):
            return straight  # guided into contact (the jaws round the object): no way to plan out
        goal = free_goal(model, ik.joints, ik.solutions, q)
        path = self._previewed(model, q, goal) or plan_path(model, q, goal, retrace=retrace)
        if not path.ok:
            return self._outcome(
                "unreachable",
                f"I can't {doing} without hitting {the(path.blocked_by)}: {path.reason}",
            )
        if not path.planned:
            return straight if goal == ik.joints else replace(straight_to(goal), watch_held=held)
        self.planned.append(path)
        if held is None:
            self._way_in = path.via
        blend = collision_free_blend(model, path.path)
        return Command(
            "move_joints", joints=path.path[-1], via=path.via, blend=blend, watch_held=held
        )

    def _previewed(self, model: CollisionModel, q: Joints, goal: Joints) -> JointPath | None:
        """The next path to follow, if it starts where the arm is, ends at ``goal`` and is
        still free; the straight line wins where it is free (as when it was previewed)."""
        if not self.follow or model.segment_free(q, goal):
            return None
        nxt = self.follow[0]
        starts = max(abs(a - b) for a, b in zip(nxt.path[0], q, strict=True)) < FOLLOW_TOLERANCE
        ends = max(abs(a - b) for a, b in zip(nxt.path[-1], goal, strict=True)) < FOLLOW_TOLERANCE
        if not (starts and ends):
            return None
        path = replace(nxt, path=(q, *nxt.path[1:]), seconds=0.0)
        if not model.path_free(path.path):
            return None
        self.follow.pop(0)
        return path

    def _carry(self, wp: Waypoints, held: str) -> list[Command | Outcome]:
        """Up, across and down at the carry height where those lines are free, else planned."""
        lines = [Command("move", pose=p, watch_held=held, linear=True)
                 for p in (*wp.carry, wp.above_destination)]  # fmt: skip
        if not self.planning:
            return list(lines)
        kin = self.cell.arm.kinematics
        q = np.asarray(self.cell.arm.state().joints)
        joints: list[tuple[float, ...]] = [tuple(q)]
        for cmd in lines:
            assert cmd.pose is not None
            way = linear_waypoints(kin, np.asarray(joints[-1]), cmd.pose)
            if isinstance(way, str):
                break
            joints += [tuple(float(v) for v in w) for w in way]
        else:
            if self._model(held).path_hits(joints) is None:
                return list(lines)
        dest = self._name(self.task.destination.twin)
        doing = f"carry the {self._name(held)} to the {dest}"
        return [self._free_move(wp.above_destination, held, doing, self._way_in[::-1])]

    def _judge(self) -> Outcome:
        return judge(self.cell.world, self.scene, self.task.object, self.task.destination.twin)

    def _outcome(self, status: str, message: str) -> Outcome:
        t = self.task
        return outcome_in(
            self.cell.world, self.scene, t.object, t.destination.twin, status, message
        )


def judge(world: WorldModel, scene: Scene, obj: str, dest: str) -> Outcome:
    """The outcome once ``obj`` was let go: where it came to rest, against the destination.

    Public so that anything else that moves the arm through a task (the dry run of an
    exported URScript program) judges its end exactly as an execution does.
    """
    if dest == PERSON:
        return outcome_in(world, scene, obj, dest, "success", f"handed the {obj} over")
    placed = world.resting_in(obj)
    if placed == dest:
        where = "in" if scene.twin(dest).container else "on"
        return outcome_in(world, scene, obj, dest, "success", f"the {obj} is {where} the {dest}")
    where = f"in/on the {placed}" if placed else "somewhere else"
    message = f"released the {obj}, but it came to rest {where}"
    return outcome_in(world, scene, obj, dest, "dropped", message)


def outcome_in(
    world: WorldModel, scene: Scene, obj: str, dest: str, status: str, message: str
) -> Outcome:
    """An :class:`Outcome` with the object's position and resting place as the world has them."""
    pos = world.pose_of(obj).position if scene.has(obj) else None
    placed = world.resting_in(obj) if scene.has(obj) else None
    return Outcome(status, obj, dest, placed, pos, message=message)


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


def _status(res: CommandResult) -> str:
    return {"unreachable": "unreachable", "dropped": "dropped"}.get(res.status, "error")


def run_blocking(
    cell: Cell, execution: Execution, step: float = 1 / 30, timeout: float = 120.0
) -> Outcome:
    """Run an execution to its end as fast as the robot allows (headless CLI, tests)."""
    execution.start()
    elapsed = 0.0
    while (out := execution.poll()) is None:
        if elapsed > timeout:
            return execution.abort("error", f"the task did not finish within {timeout:.0f} s")
        cell.advance(step)
        elapsed += step
    return out
