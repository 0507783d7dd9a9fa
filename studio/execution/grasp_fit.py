"""Grasps that fit the place: the task's own grasp checked, else another the gripper can make.

The default grasp comes from above. Where that would hit something (a shelf over the
object, a cabinet top, a wall beside it), the gripper turned a quarter, then side grasps
(:func:`studio.grasp.side_grasps`: round the object from the robot's side, level or angled
down, at the middle, high or low) are tried, each with a straight lift or, under something,
a short lift and a pull-out before it rises. A grasp fits when every part of it is free in
the collision model the executor plans with: the pregrasp, the straight approach, each
straight line of the lift (the held object attached) and the Postgrasp. Cheap checks first:
the grasp poses of all candidates in one batch, the lines only for those that pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from studio.geometry import support_height
from studio.grasp import (
    MAX_GRASP_WIDTH,
    SIDE_LIFT,
    GraspPoses,
    default_grasp,
    lift_waypoints,
    pulled_out,
    side_grasp,
    side_grasp_pose,
    side_grasps,
)
from studio.motion.collision import CollisionModel, held_spheres, twin_boxes
from studio.motion.planner import the
from studio.motion.trajectory import linear_waypoints
from studio.pose import Pose
from studio.robot import Cell, Joints
from studio.scene import Scene, Twin
from studio.ur10.kinematics import travel_time

#: How far a side grasp under something draws the object out before it rises, tried in turn.
PULL_OUTS = (0.08, 0.12, 0.16, 0.20, 0.26)
#: At most this many candidates whose grasp pose is free get their lines checked.
MAX_CHECKED = 30
#: Side grasps whose grasp pose is checked in one batch.
CHUNK = 48
#: An object's bottom this near a twin's top stands on it, metres.
SUPPORT_TOLERANCE = 0.01
#: The pads (and the held object) are checked against fixed twins but for this many
#: centimetre steps next to the grasp: there they sit round the object at its support, where
#: their spheres and the twins' boxes are coarser than the parts (the rest of the arm is
#: checked all the way).
NEAR_STEPS = 4
#: The held object's spheres at most this far apart while it is lifted off and pulled out
#: (they overshoot its box by ~7 mm, not the planner's coarse 2 cm): under a shelf every
#: centimetre counts.
SNUG_STEP = 0.02
#: The check's word for a grasp the arm cannot reach (plan_waypoints says so in its own words).
OUT_OF_REACH = "out of reach"


@dataclass(frozen=True)
class Lifting:
    """The collision models one grasp's lift is checked in (built once for its pull-outs)."""

    lines: tuple[CollisionModel, ...]
    post: CollisionModel


@dataclass(frozen=True)
class GraspFit:
    """The grasp to use (None if none fits), what to say about it, and what the task's own
    grasp would hit (None when it is free)."""

    poses: GraspPoses | None
    note: str = ""
    hit: str | None = None


class GraspCheck:
    """The cell's collision models for picking one object, built once for every grasp tried."""

    def __init__(self, cell: Cell, scene: Scene, object_id: str) -> None:
        self.kin, world = cell.arm.kinematics, cell.world
        self.scene, self.object = scene, scene.twin(object_id)
        self.frame = world.pose_of(object_id).upright()
        self.q0 = cell.arm.state().joints
        every = [(t, world.pose_of(t.id)) for t in scene.twins]
        self.rest = [(t, p) for t, p in every if t.id != object_id]
        # the open jaws go round the object, the pads down to what it stands on and past the
        # loose things beside it: the arm but its pads against all but the object, all of it
        # against the fixed twins but the support (lifting off and pulled out level, the held
        # object too: it may pass just over what it stood on, not a container's walls)
        bottom = self.frame.position[2] - self.object.size[2] / 2
        self.fixed = [
            (t, p) for t, p in self.rest if t.static and not _supports(t, p, self.frame, bottom)
        ]
        self.loose = [(t, p) for t, p in self.rest if not t.static]
        self.free = CollisionModel.of_cell(self.kin, scene, every)
        self.around = (
            CollisionModel.of_cell(self.kin, scene, self.rest, pads_touch=True),
            CollisionModel.of_cell(self.kin, scene, self.fixed),
        )
        self.fixed_boxes = self.around[1].obstacles
        self.loose_boxes = [b for t, p in self.loose for b in twin_boxes(t, p)]

    def world(self, g: GraspPoses) -> tuple[Pose, Pose, Pose]:
        return (
            self.frame.compose(g.pregrasp),
            self.frame.compose(g.grasp),
            self.frame.compose(g.postgrasp),
        )

    def obstacle(self, g: GraspPoses) -> str | None:
        """What the grasp would hit anywhere on its way in, at it, or lifting; None if nothing
        (``OUT_OF_REACH`` where the arm cannot get there)."""
        hit, q = self.way_in(g)
        return hit if q is None else self.lift(g, q)

    def way_in(self, g: GraspPoses) -> tuple[str | None, Joints | None]:
        """The pregrasp (the object an obstacle) and the straight approach (the open jaws go
        round it), as the executor will move: its hit, else the joints at the grasp."""
        pre, grasp, _ = self.world(g)
        ik = self.kin.ik(pre, self.q0)
        if ik.joints is None:
            return OUT_OF_REACH, None
        ranked = sorted(ik.solutions, key=lambda s: travel_time(s, self.q0))
        q_pre = next((s for s in ranked if self.free.hits(s) is None), None)
        if q_pre is None:
            return self.free.hits(ik.joints), None
        line = self._line(q_pre, grasp)
        if line is None:
            return OUT_OF_REACH, None
        near = line[:-NEAR_STEPS] or line[:1]
        hit = _first_hit(self.around[:1], line) or _first_hit(self.around[1:], near)
        return (hit, None) if hit else (None, line[-1])

    def lift(self, g: GraspPoses, q: Joints, lifting: Lifting | None = None) -> str | None:
        """Each straight line from the grasp to the Postgrasp with the object held (over its
        support, which it leaves), and the Postgrasp itself against everything."""
        return self.lift_stage(g, q, lifting or self.lifting(g))[0]

    def lifting(self, g: GraspPoses) -> Lifting:
        """The models a lift with this grasp is checked in: the arm but its pads against all
        but the object; all of it and the held object (snug) against the fixed twins but the
        support, and against the loose ones; at the Postgrasp, all against all."""
        held = (self.object, g.grasp.inverse())
        snug = held_spheres(*held, step=SNUG_STEP)
        lines: tuple[CollisionModel, ...] = (
            self.around[0],
            CollisionModel(self.kin, self.fixed_boxes, snug),
        )
        if self.loose_boxes:
            lines += (CollisionModel(self.kin, self.loose_boxes, snug, pads_touch=True),)
        return Lifting(lines, CollisionModel.of_cell(self.kin, self.scene, self.rest, held))

    def lift_stage(self, g: GraspPoses, q: Joints, lifting: Lifting) -> tuple[str | None, bool]:
        """The lift's hit, and whether it is in its last line or at the Postgrasp (a longer
        pull-out may then clear it) rather than on the way there."""
        _, grasp, post = self.world(g)
        lines = lift_waypoints(grasp, post)
        for i, target in enumerate(lines):
            line = self._line(q, target)
            if line is None:
                return OUT_OF_REACH, False
            off = line[NEAR_STEPS:] if i == 0 else line
            m = lifting.lines
            if hit := _first_hit(m[:1], line) or _first_hit(m[1:], off or line[-1:]):
                return hit, i == len(lines) - 1
            q = line[-1]
        return lifting.post.hits(q), True

    def grasp_free(self, grasps: list[Pose]) -> list[bool]:
        """For many object-relative grasp poses at once: whether any arm configuration at the
        grasp is free."""
        sols = [self.kin.ik(self.frame.compose(g), self.q0).solutions for g in grasps]
        flat = [s for ss in sols for s in ss]
        if not flat:
            return [False] * len(grasps)
        qs = np.asarray(flat, float)
        free = self.around[0].free(qs) & self.around[1].free(qs)
        out, i = [], 0
        for ss in sols:
            out.append(bool(free[i : i + len(ss)].any()))
            i += len(ss)
        return out

    def _line(self, q: Joints, target: Pose) -> list[Joints] | None:
        way = linear_waypoints(self.kin, np.asarray(q, float), target)
        if isinstance(way, str):
            return None
        return [tuple(q), *(tuple(float(v) for v in w) for w in way)]


def _supports(twin: Twin, pose: Pose, frame: Pose, bottom: float) -> bool:
    """Whether ``twin`` is what an object at ``frame`` with this bottom stands on (a surface or
    another twin's top; not a container, whose walls are round it)."""
    top = None if twin.container else support_height(twin, pose, frame.position)
    return top is not None and abs(top - bottom) <= SUPPORT_TOLERANCE


def _first_hit(models: tuple[CollisionModel, ...], path: list[Joints]) -> str | None:
    """What the first of ``models`` that a joint path is not free in says it hits."""
    for model in models:
        if not model.path_free(path):
            return model.path_hits(path) or "itself"
    return None


def fit(cell: Cell, scene: Scene, object_id: str, own: GraspPoses, taught: bool) -> GraspFit:
    """The task's own grasp where it is free (or out of reach: that is said elsewhere); a
    taught one is only checked; else the first default alternative that fits, and why."""
    check = GraspCheck(cell, scene, object_id)
    hit = check.obstacle(own)
    if hit in (None, OUT_OF_REACH):
        return GraspFit(own)
    if taught:
        return GraspFit(None, hit=hit)
    twin = scene.twin(object_id)
    why = _why(cell, scene, twin, hit)
    turned = _turned(twin, default_grasp(twin, "above", scene.robot_base.position[:2]))
    if turned is not None and check.obstacle(turned) is None:
        return GraspFit(turned, f"I'll take the {twin.name} with the gripper turned: {why}. ", hit)
    side = _side_fit(check, twin, scene)
    if side is None:
        return GraspFit(None, hit=hit)
    g, angled = side
    how = "from the side, angled down" if angled else "from the side"
    return GraspFit(g, f"I'll take the {twin.name} {how}: {why}. ", hit)


def _side_fit(check: GraspCheck, twin: Twin, scene: Scene) -> tuple[GraspPoses, bool] | None:
    """The first side grasp whose way in and lift are free: lifting straight up, else pulled
    out from under what is above before rising (further while only the rise hits). Taken in
    chunks, best first, so that a grasp that fits early costs little."""
    sides = side_grasps(twin, scene.robot_base.position[:2])
    tried = 0
    for start in range(0, len(sides), CHUNK):
        chunk = sides[start : start + CHUNK]
        free = check.grasp_free([side_grasp_pose(twin, s) for s in chunk])
        for s in (s for s, ok in zip(chunk, free, strict=True) if ok):
            tried += 1
            if tried > MAX_CHECKED:
                return None
            g = side_grasp(twin, s)
            _, q = check.way_in(g)
            if q is None:
                continue
            lifting = check.lifting(g)
            for lift in (g, *(pulled_out(g, d, SIDE_LIFT) for d in PULL_OUTS)):
                hit, rising = check.lift_stage(lift, q, lifting)
                if hit is None:
                    return lift, s.angled
                if not rising and lift is not g:
                    break  # the pull-out itself hits: further will not help
    return None


def _turned(twin: Twin, g: GraspPoses) -> GraspPoses | None:
    """The top-down grasp turned a quarter about the vertical (the jaws across the other way),
    where the jaws open round the object that way too."""
    if max(twin.size[:2]) > MAX_GRASP_WIDTH:
        return None
    turn = Pose((0.0, 0.0, 0.0), Pose.from_xyz_yaw((0.0, 0.0, 0.0), math.pi / 2).wxyz)
    return GraspPoses(*(turn.compose(p) for p in (g.pregrasp, g.grasp, g.postgrasp)))


def _why(cell: Cell, scene: Scene, twin: Twin, hit: str) -> str:
    """'there's a shelf above it' where what the grasp from above hits is over the object,
    else 'from above I'd hit the cabinet'."""
    pose = cell.world.pose_of(twin.id)
    top = pose.position[2] + twin.size[2] / 2
    reach = max(twin.size[:2]) / 2
    for t in scene.twins:
        if t.name != hit or t.id == twin.id:
            continue
        tp = cell.world.pose_of(t.id)
        local = tp.inverse().compose(pose).position
        over = all(abs(local[i]) <= t.size[i] / 2 + reach for i in (0, 1))
        if over and tp.position[2] - t.size[2] / 2 >= top:
            return f"there's {_a(hit)} above it"
    return f"from above I'd hit {the(hit)}"


def _a(name: str) -> str:
    return ("an " if name[:1] in "aeiou" else "a ") + name
