"""The robot seam: what the engine needs of a cell, split by what each part can know.

- an :class:`Arm`: joint and Cartesian motion commands, stop, its state, and its
  kinematics (FK, IK with all solutions, limits) -- what every arm offers, a real
  UR-10 over RTDE included;
- a :class:`Gripper`: open, close with a force, holding something or not;
- a :class:`WorldModel`: where each twin is now and what it rests in. A simulator
  measures it; a real cell without perception tracks it from the scene and from
  what the arm itself did (:class:`studio.tracked_world.TrackedWorld`).

The engine (:class:`studio.engine.session.Session`) and the executor
(:mod:`studio.execution.skill`) take a :class:`Cell` of the three as an argument and
import no back end: the command-line entry points build one (pybullet, the ideal
kinematic arm, a robot process over MQTT). Nothing is probed with ``getattr``:
what an implementation cannot offer is not in the interface.

Commands are asynchronous on purpose: a scripted line with a time stamp, a
browser's Stop button or a drop must be able to interrupt a motion midway. Time
belongs to the arm's controller: :meth:`Arm.advance` lets robot time pass for the
whole cell (the simulator steps its physics once for arm, gripper and objects),
and the gripper and world are read afterwards.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, Protocol

from studio.pose import Pose

if TYPE_CHECKING:
    from studio.ur10.kinematics import UR10Kinematics

ArmCommandKind = Literal["move", "move_joints", "stop"]
GripperCommandKind = Literal["open", "close"]
CommandKind = Literal["move", "move_joints", "open", "close", "stop"]
ResultStatus = Literal[
    "ok", "unreachable", "dropped", "stopped", "contact", "timeout", "offline", "error"
]
GRIPPER_KINDS: frozenset[str] = frozenset(("open", "close"))
Joints = tuple[float, ...]

_ids = itertools.count(1)


class RobotUnavailable(RuntimeError):
    """The robot cannot be asked right now (offline, or no answer in time); says which.

    Back ends raise it from queries (a remote world model, say); the session turns
    it into a spoken "the robot is offline" and keeps everything taught.
    """


def next_command_id() -> str:
    return f"c{next(_ids)}"


@dataclass(frozen=True)
class Command:
    """One command; ``id`` ties it to exactly one :class:`CommandResult`.

    Arm commands:

    - ``move``: TCP to ``pose`` (world frame) along a smooth joint-space path;
      ``until_contact`` stops early when the held object or the fingers touch
      something (a guarded move, for placing); ``linear`` keeps the TCP on a straight
      line (approach, lift, lowering); ``watch_held`` names the object that must stay
      in the gripper (else the result is ``dropped``); ``speed`` scales the joint speed limits.
    - ``move_joints``: to the joint vector ``joints`` (radians), through the joint vectors
      ``via`` first when given (a planned collision-free path: straight joint-space
      segments between them, each corner rounded by ``blend`` radians along its segments
      or, at 0, stopped at; timed by TOPP-RA within the joint speed and acceleration
      limits, see :mod:`studio.motion.timing`). Without ``via``: min-jerk, as ``move``.
    - ``stop`` halts whatever runs.

    Gripper commands: ``open``; ``close`` with ``force`` newtons.
    """

    kind: CommandKind
    pose: Pose | None = None
    joints: Joints | None = None
    via: tuple[Joints, ...] = ()
    blend: float = 0.0
    force: float | None = None
    speed: float = 1.0
    until_contact: bool = False
    linear: bool = False
    watch_held: str | None = None
    id: str = field(default_factory=next_command_id)

    @property
    def for_gripper(self) -> bool:
        return self.kind in GRIPPER_KINDS


@dataclass(frozen=True)
class CommandResult:
    """The one answer to a command. ``held`` is the object in the gripper afterwards."""

    id: str
    status: ResultStatus
    message: str = ""
    held: str | None = None


@dataclass(frozen=True)
class ArmState:
    """The arm now: joints (radians), TCP pose (world), moving or not, reachable or not."""

    joints: Joints
    tcp: Pose
    busy: bool
    online: bool = True
    time: float = 0.0


@dataclass(frozen=True)
class GripperState:
    """The gripper now: opening (m), closed or not, and the twin it holds (if it knows)."""

    width: float
    closed: bool
    held: str | None


@dataclass(frozen=True)
class RobotState:
    """A snapshot of arm and gripper together, as front ends and the wire show it."""

    joints: Joints
    tcp: Pose
    gripper_width: float
    gripper_closed: bool
    held: str | None
    busy: bool
    online: bool = True
    time: float = 0.0

    @staticmethod
    def of(arm: ArmState, gripper: GripperState) -> RobotState:
        return RobotState(
            arm.joints,
            arm.tcp,
            gripper.width,
            gripper.closed,
            gripper.held,
            arm.busy,
            arm.online,
            arm.time,
        )


class Arm(Protocol):
    """What every arm offers: motion, stop, state and kinematics."""

    @property
    def kinematics(self) -> UR10Kinematics:
        """FK, IK with all solutions and the joint limits, in the cell's world frame."""
        ...

    def submit(self, command: Command) -> str:
        """Start ``move``, ``move_joints`` or ``stop`` (a running motion is replaced); its id."""
        ...

    def jog(self, joints: Joints) -> None:
        """Follow the person's guiding drag to ``joints`` as directly as the arm can.

        The simulator puts the arm there; a real arm servoes there at its guiding speed.
        """
        ...

    def advance(self, seconds: float) -> None:
        """Let ``seconds`` of robot time pass for the whole cell (simulated, or waited for)."""
        ...

    def result(self, command_id: str) -> CommandResult | None:
        """The result once the command finished, else None."""
        ...

    def state(self) -> ArmState: ...

    def close(self) -> None: ...


class Gripper(Protocol):
    """What every gripper offers: open, close with a force, and whether it holds something."""

    def submit(self, command: Command) -> str:
        """Start ``open`` or ``close`` (with ``force``); returns its id."""
        ...

    def result(self, command_id: str) -> CommandResult | None: ...

    def state(self) -> GripperState: ...


class WorldModel(Protocol):
    """Where things are: measured in a simulator, tracked on a real cell."""

    def pose_of(self, twin_id: str) -> Pose:
        """Where a twin is now (world frame)."""
        ...

    def resting_in(self, twin_id: str) -> str | None:
        """The container or surface twin the object rests in or on, if any."""
        ...

    def reset(self) -> None:
        """Put the cell back as the scene file describes it (where the back end can)."""
        ...


@dataclass(frozen=True)
class Cell:
    """The arm, its gripper and the world model of one robot cell: what the engine drives."""

    arm: Arm
    gripper: Gripper
    world: WorldModel

    def submit(self, command: Command) -> str:
        """A command to whichever part carries it out."""
        return (self.gripper if command.for_gripper else self.arm).submit(command)

    def result(self, command_id: str) -> CommandResult | None:
        res = self.arm.result(command_id)
        return res if res is not None else self.gripper.result(command_id)

    def advance(self, seconds: float) -> None:
        self.arm.advance(seconds)

    def state(self) -> RobotState:
        return RobotState.of(self.arm.state(), self.gripper.state())

    def reachable(self, pose: Pose) -> bool:
        """Whether inverse kinematics has a solution within the joint limits."""
        return self.arm.kinematics.ik(pose, self.arm.state().joints).ok

    def close(self) -> None:
        self.arm.close()


class Controller(Protocol):
    """One controller that runs an arm and its gripper together (most cells: the
    simulator's physics loop, a robot process over MQTT, the kinematic arm).

    :func:`cell_of` makes the engine's :class:`Arm` and :class:`Gripper` of it.
    """

    @property
    def kinematics(self) -> UR10Kinematics: ...

    def submit(self, command: Command) -> str: ...

    def jog(self, joints: Joints) -> None: ...

    def advance(self, seconds: float) -> None: ...

    def result(self, command_id: str) -> CommandResult | None: ...

    def state(self) -> RobotState: ...

    def close(self) -> None: ...


class ControllerArm:
    """The arm side of a :class:`Controller`."""

    def __init__(self, controller: Controller) -> None:
        self._c = controller

    @property
    def kinematics(self) -> UR10Kinematics:
        return self._c.kinematics

    def submit(self, command: Command) -> str:
        return self._c.submit(command)

    def jog(self, joints: Joints) -> None:
        self._c.jog(joints)

    def advance(self, seconds: float) -> None:
        self._c.advance(seconds)

    def result(self, command_id: str) -> CommandResult | None:
        return self._c.result(command_id)

    def state(self) -> ArmState:
        s = self._c.state()
        return ArmState(s.joints, s.tcp, s.busy, s.online, s.time)

    def close(self) -> None:
        self._c.close()


class ControllerGripper:
    """The gripper side of a :class:`Controller`."""

    def __init__(self, controller: Controller) -> None:
        self._c = controller

    def submit(self, command: Command) -> str:
        return self._c.submit(command)

    def result(self, command_id: str) -> CommandResult | None:
        return self._c.result(command_id)

    def state(self) -> GripperState:
        s = self._c.state()
        return GripperState(s.gripper_width, s.gripper_closed, s.held)


class StepClock:
    """Turns the seconds a front end asks for into whole control steps, carrying the
    remainder over: a 60 Hz UI tick on a 240 Hz (or 125 Hz) controller would otherwise
    round every tick up or down, and robot time would drift from the person's clock."""

    def __init__(self, period: float) -> None:
        self.period = period
        self._owed = 0.0  # seconds asked for but shorter than a control step

    def steps(self, seconds: float) -> int:
        """How many whole steps ``seconds`` more make, the rest kept for the next call."""
        self._owed += max(0.0, seconds)
        n = int((self._owed + 1e-9) / self.period)
        self._owed -= n * self.period
        return n


def cell_of(controller: Controller, world: WorldModel) -> Cell:
    """A :class:`Cell` whose arm and gripper are one controller's."""
    return Cell(ControllerArm(controller), ControllerGripper(controller), world)


def run_to_completion(
    cell: Cell, command: Command, step: float = 1 / 60, timeout: float = 60.0
) -> CommandResult:
    """Submit a command and let time pass until its result arrives (blocking helper)."""
    cid = cell.submit(command)
    waited = 0.0
    while (res := cell.result(cid)) is None:
        if waited >= timeout:
            return CommandResult(cid, "timeout", f"no result within {timeout:.0f} s")
        cell.advance(step)
        waited += step
    return res
