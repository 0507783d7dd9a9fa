"""The motion segments of a taught task, as a real UR-10 program performs them.

The segments are recorded once, at export time, from the studio's own execution of the
task on an ideal arm (:mod:`studio.urscript.recorded`): the joint targets are the ones
the studio's execution reaches, so a real arm does not flip configuration where the
simulation did not, and a path the planner found round a shelf is the program's path.

Pure: segments are plain data; :mod:`studio.urscript.emit` writes them as URScript.
"""

from __future__ import annotations

from dataclasses import dataclass

from studio.execution.placement import PickPlace
from studio.pose import Pose
from studio.robot import Joints
from studio.ur10.kinematics import LOWER, UPPER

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
class PlannedMove:
    """A collision-free joint path the studio planned: ``movej`` through each of ``via``
    to ``joints``, stopping at each (the polyline the planner checked free)."""

    label: str
    via: tuple[Joints, ...]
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


Segment = JointMove | LinearMove | PlannedMove | Grip | Payload | WaitForPerson


@dataclass(frozen=True)
class Program:
    """A task's segments, in order, with what they were computed from."""

    task: PickPlace
    segments: tuple[Segment, ...]
    start: Joints

    @property
    def motions(self) -> tuple[JointMove | LinearMove | PlannedMove, ...]:
        return tuple(
            s for s in self.segments if isinstance(s, JointMove | LinearMove | PlannedMove)
        )


def check_joint_limits(q: Joints, where: str) -> None:
    """:class:`ProgramError` unless ``q`` is six joints within the UR-10's limits."""
    if len(q) != 6:
        raise ProgramError(f"{where}: {len(q)} joint values, a UR-10 has 6")
    for i, (v, lo, hi) in enumerate(zip(q, LOWER, UPPER, strict=True)):
        if not lo <= v <= hi:
            raise ProgramError(
                f"{where}: joint {i + 1} at {v:.4f} rad is beyond its limits [{lo:.4f}, {hi:.4f}]"
            )
