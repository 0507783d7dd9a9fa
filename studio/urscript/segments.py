"""The motion segments of a taught task, as a real UR-10 program performs them.

The segments are computed once, at export time, with the studio's own planning
(:func:`studio.execution.skill.plan_waypoints`) and the same joint-space and straight-line
IK the simulated arm follows (:mod:`studio.motion.trajectory`), from the arm's start
joints: the joint targets are the ones the studio's execution reaches, so a real arm
does not flip configuration where the simulation did not. They mirror the order of
:class:`studio.execution.skill.Execution` (Pre, G, F, Post, D, R) one for one, with one
difference a real program needs: a *place* lowers to the planned resting pose
(2 mm above contact) instead of the studio's guarded move until contact.

Pure: segments are plain data; :mod:`studio.urscript.emit` writes them as URScript.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from studio.execution.placement import RETREAT, PickPlace, PlanError, plan_waypoints
from studio.motion.trajectory import joint_waypoints, linear_waypoints
from studio.pose import Pose
from studio.robot import Cell, Joints
from studio.scene import PERSON, Scene
from studio.ur10.kinematics import LOWER, UPPER, UR10Kinematics

#: Speed fractions of the studio's own execution, per kind of motion (its Commands' ``speed``).
APPROACH_SPEED = 0.5
LOWER_SPEED = 0.25


class ProgramError(ValueError):
    """The task must not run on a real arm as it is; the message says which target and why."""


@dataclass(frozen=True)
class JointMove:
    """``movej``: to ``joints`` (the six arm joints, radians) along a joint-space path."""

    label: str
    joints: Joints
    speed: float = 1.0


@dataclass(frozen=True)
class LinearMove:
    """``movel``: the TCP to ``pose`` (world frame) on a straight line; ``joints`` is where the
    IK chain along the line ends (the configuration the controller keeps)."""

    label: str
    pose: Pose
    joints: Joints
    speed: float = 1.0


@dataclass(frozen=True)
class Grip:
    """Close the jaws with ``force`` newtons, or open them (``force`` None)."""

    label: str
    close: bool
    force: float | None = None


@dataclass(frozen=True)
class Payload:
    """What the arm carries beyond the gripper: the object's mass once grasped, else 0."""

    label: str
    mass: float


@dataclass(frozen=True)
class WaitForPerson:
    """A hand-over: hold still at the hand-over pose until the person signals (or a timeout)."""

    label: str


Segment = JointMove | LinearMove | Grip | Payload | WaitForPerson


@dataclass(frozen=True)
class Program:
    """A task's segments, in order, with what they were computed from."""

    task: PickPlace
    segments: tuple[Segment, ...]
    start: Joints

    @property
    def motions(self) -> tuple[JointMove | LinearMove, ...]:
        return tuple(s for s in self.segments if isinstance(s, JointMove | LinearMove))


def build_program(cell: Cell, scene: Scene, task: PickPlace) -> Program:
    """Every segment of ``task`` from the cell's current joints; :class:`ProgramError` if any
    target is out of reach or the joint limits, or a straight segment leaves the workspace."""
    try:
        wp = plan_waypoints(cell, scene, task)
    except PlanError as exc:
        raise ProgramError(str(exc)) from None
    kin = cell.arm.kinematics
    start = tuple(float(v) for v in cell.arm.state().joints)
    chain = _Chain(kin, start)
    mass = scene.twin(task.object).mass
    to_person = task.destination.twin == PERSON
    segs: list[Segment] = [
        Payload("nothing held", 0.0),
        Grip("open the jaws", close=False),
        JointMove("start: the studio's home pose", start),
        chain.joint("Pre: above the object", wp.pregrasp),
        chain.linear("G: straight down to the grasp", wp.grasp, APPROACH_SPEED),
        Grip(f"F: close with {task.force:g} N", close=True, force=task.force),
        Payload(f"holding the {task.object}", mass),
        *(chain.linear("Post: lift", p, APPROACH_SPEED) for p in wp.lift or (wp.postgrasp,)),
        *(chain.linear("carry at a safe height", p) for p in wp.carry),
        chain.linear("D: above the destination", wp.above_destination),
    ]
    let_go = wp.above_destination
    if task.release == "place" and not to_person:
        segs.append(chain.linear("R: lower to the resting pose", wp.release, LOWER_SPEED))
        let_go = wp.release
    if to_person:
        segs.append(WaitForPerson("hand-over: wait for the person"))
    segs += [
        Grip(f"R: {'hand over' if to_person else task.release}: open", close=False),
        Payload("nothing held", 0.0),
        chain.linear("retreat straight up", let_go.translated(dz=RETREAT)),
    ]
    return Program(task, tuple(segs), start)


class _Chain:
    """The joints the arm reaches, segment after segment, exactly as the arm plans them."""

    def __init__(self, kin: UR10Kinematics, start: Joints) -> None:
        self.kin = kin
        self.q = np.asarray(start, float)

    def joint(self, label: str, pose: Pose, speed: float = 1.0) -> JointMove:
        self._arrive(label, joint_waypoints(self.kin, self.q, pose))
        return JointMove(label, self._joints(label), speed)

    def linear(self, label: str, pose: Pose, speed: float = 1.0) -> LinearMove:
        self._arrive(label, linear_waypoints(self.kin, self.q, pose))
        return LinearMove(label, pose, self._joints(label), speed)

    def _arrive(self, label: str, path: list[np.ndarray] | str) -> None:
        if isinstance(path, str):
            raise ProgramError(f"{label}: {path}")
        self.q = path[-1]

    def _joints(self, label: str) -> Joints:
        q = tuple(float(v) for v in self.q)
        check_joint_limits(q, label)
        return q


def check_joint_limits(q: Joints, where: str) -> None:
    """:class:`ProgramError` unless ``q`` is six joints within the UR-10's limits."""
    if len(q) != 6:
        raise ProgramError(f"{where}: {len(q)} joint values, a UR-10 has 6")
    for i, (v, lo, hi) in enumerate(zip(q, LOWER, UPPER, strict=True)):
        if not lo <= v <= hi:
            raise ProgramError(
                f"{where}: joint {i + 1} at {v:.4f} rad is beyond its limits [{lo:.4f}, {hi:.4f}]"
            )
