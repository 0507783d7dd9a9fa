"""The simulated UR-10: a :class:`studio.robot.Controller` over a pybullet :class:`World`.

A command becomes a *motion*: a generator that sets motor targets once per
physics step and finally yields its :class:`CommandResult`. ``advance(dt)``
steps physics and the running motion together, so a motion can be interrupted
(stop, a new command, a detected drop) at any step.

Cheap checks run every step (setting targets); contact queries, the costly part,
run every few steps only, keeping the project's overhead over bare
``stepSimulation`` small (bench/sim_speed.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pybullet as pb

from studio.geometry import inside_container
from studio.motion.commands import CommandMotions, Motion, answer
from studio.pose import Pose
from studio.robot import (
    Cell,
    Command,
    CommandResult,
    Joints,
    ResultStatus,
    RobotState,
    StepClock,
    cell_of,
)
from studio.scene import Scene
from studio.sim.world import TIME_STEP, World
from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.model import FINGER_MAX, HOME_JOINTS

ARM_EFFORT = (330.0, 330.0, 150.0, 54.0, 54.0, 54.0)
CHECK_EVERY = 8  # physics steps between contact checks (30 Hz at 240 Hz)
CONTROL_EVERY = 2  # physics steps per arm set-point (120 Hz control, as on the real UR's 125 Hz)
OPEN_FORCE = 40.0


@dataclass
class _Running:
    command: Command
    motion: Motion


class SimRobot(CommandMotions):
    """The simulated arm, gripper and cell; a :class:`studio.robot.Controller`."""

    def __init__(self, scene: Scene, world: World | None = None) -> None:
        self.scene = scene
        self.world = world or World(scene)
        self.kin = UR10Kinematics(scene.robot_base)
        self._initial = self.world.snapshot()
        self._clock = StepClock(TIME_STEP)
        self._running: _Running | None = None
        self._results: dict[str, CommandResult] = {}
        self._q_target = np.array(HOME_JOINTS, dtype=float)
        self._finger_target = FINGER_MAX * 0.9
        self._finger_force = OPEN_FORCE
        self._closed = False
        self._held: str | None = None
        self._step_count = 0
        self._sent_arm: np.ndarray | None = None
        self._sent_fingers: tuple[float, float] | None = None
        #: set to a list to record every motor set-point sent (step, arm targets, fingers),
        #: so a benchmark can replay the same motion on a bare world
        self.trace: list[tuple[int, list[float] | None, tuple[float, float] | None]] | None = None
        self.events: list[
            tuple[float, str, str]
        ] = []  # (time, kind, detail): arrived, grasped, dropped...

    # ----- the core: one physics loop for arm, gripper and objects -----
    @property
    def cell(self) -> Cell:
        """This simulation as the engine's seam: its arm, gripper and world model."""
        return cell_of(self, SimWorld(self))

    @property
    def kinematics(self) -> UR10Kinematics:
        return self.kin

    def jog(self, joints: Joints) -> None:
        """Guiding: the arm is put there at once (no dynamics in between)."""
        self.set_joints(joints)

    def submit(self, command: Command) -> str:
        if command.kind == "stop":
            self._finish_running("stopped", "stopped on request")
            self._q_target = self.joints()
            self._results[command.id] = CommandResult(command.id, "ok", "stopped", self._held)
            return command.id
        self._finish_running("stopped", "replaced by a new command")
        self._running = _Running(command, self._motion_for(command))
        return command.id

    def advance(self, seconds: float) -> None:
        """Whole physics steps; a remainder is carried over, so the clock never drifts."""
        for _ in range(self._clock.steps(seconds)):
            self._step_once()

    def result(self, command_id: str) -> CommandResult | None:
        return self._results.get(command_id)

    def state(self) -> RobotState:
        q = self.joints()
        return RobotState(
            joints=tuple(float(v) for v in q),
            tcp=self.kin.fk(q),
            gripper_width=self.gripper_width(),
            gripper_closed=self._closed,
            held=self._held,
            busy=self._running is not None,
            time=self.world.time,
        )

    def reset(self) -> None:
        self._finish_running("stopped", "reset")
        self.world.restore(self._initial)
        self._q_target = np.array(HOME_JOINTS, dtype=float)
        self._finger_target, self._finger_force, self._closed, self._held = (
            FINGER_MAX * 0.9,
            OPEN_FORCE,
            False,
            None,
        )

    def close(self) -> None:
        self.world.close()

    # ----- state helpers -------------------------------------------------
    def joints(self) -> np.ndarray:
        c, rid = self.world.client, self.world.robot
        return np.array([s[0] for s in c.getJointStates(rid, self.world.arm_joints)])

    def finger_positions(self) -> tuple[float, float]:
        c, rid = self.world.client, self.world.robot
        a, b = c.getJointStates(rid, self.world.finger_joints)
        return float(a[0]), float(b[0])

    def gripper_width(self) -> float:
        return float(sum(self.finger_positions()))

    def held_object(self) -> str | None:
        """The graspable twin touched by both finger pads, if any."""
        w = self.world
        touching: list[set[int]] = []
        for link in w.finger_joints:
            touching.append({cp[2] for cp in w.contacts(w.robot, link_a=link)})
        both = touching[0] & touching[1]
        for body in both:
            tid = w.body_to_id.get(body)
            if tid and w.bodies[tid].twin.graspable:
                return tid
        return None

    def set_joints(self, q: tuple[float, ...] | np.ndarray) -> None:
        """Teleport the arm (guiding by IK in the browser; no dynamics in between)."""
        c, rid = self.world.client, self.world.robot
        for j, v in zip(self.world.arm_joints, q, strict=True):
            c.resetJointState(rid, j, float(v))
        self._q_target = np.asarray(q, dtype=float)

    @property
    def busy(self) -> bool:
        return self._running is not None

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def held(self) -> str | None:
        return self._held

    # ----- stepping -------------------------------------------------------
    def _step_once(self) -> None:
        self._apply_targets()
        self.world.step()
        self._step_count += 1
        if self._running is None:
            return
        try:
            next(self._running.motion)
        except StopIteration as done:
            res: CommandResult = done.value
            self._results[self._running.command.id] = res
            self.events.append((self.world.time, res.status, self._running.command.kind))
            self._running = None

    def _apply_targets(self) -> None:
        """Send motor targets to pybullet, only when they changed (targets persist there)."""
        c, w = self.world.client, self.world
        arm = self._q_target
        if self.trace is not None and (
            arm is not self._sent_arm
            or (self._finger_target, self._finger_force) != self._sent_fingers
        ):
            self.trace.append(
                (self._step_count, arm.tolist(), (self._finger_target, self._finger_force))
            )
        if arm is not self._sent_arm:
            c.setJointMotorControlArray(
                w.robot, w.arm_joints, pb.POSITION_CONTROL, targetPositions=arm.tolist(),
                forces=ARM_EFFORT, positionGains=[0.3] * 6,
            )  # fmt: skip
            self._sent_arm = arm
        fingers = (self._finger_target, self._finger_force)
        if fingers != self._sent_fingers:
            c.setJointMotorControlArray(
                w.robot, w.finger_joints, pb.POSITION_CONTROL, targetPositions=[fingers[0]] * 2,
                forces=[fingers[1]] * 2, positionGains=[0.05] * 2, velocityGains=[1.0] * 2,
            )  # fmt: skip
            self._sent_fingers = fingers

    def _finish_running(self, status: ResultStatus, message: str) -> None:
        if self._running is not None:
            cid = self._running.command.id
            self._results[cid] = CommandResult(cid, status, message, self._held)
            self._running = None

    # ----- motions ----------------------------------------------------------
    def _plan_from(self) -> np.ndarray:
        return self._q_target

    def _follow(self, cmd: Command, setpoints: np.ndarray) -> Motion:
        """The set-points, one a control step; watch for drops and contact; then settle."""
        for q in setpoints:
            self._q_target = q
            for _ in range(CONTROL_EVERY):
                yield
            if self._step_count % CHECK_EVERY < CONTROL_EVERY:
                verdict = self._watch(cmd)
                if verdict is not None:
                    self._q_target = self.joints()
                    return verdict
        for _ in range(int(0.25 / TIME_STEP)):  # settle on the final target
            yield
            if self._step_count % CHECK_EVERY == 0 and (verdict := self._watch(cmd)) is not None:
                return verdict
            if (
                self._step_count % 4 == 0
                and float(np.max(np.abs(self.joints() - self._q_target))) < 2e-3
            ):
                break
        self._held = self.held_object() if self._closed else None
        return CommandResult(cmd.id, "ok", "arrived", self._held)

    def _watch(self, cmd: Command) -> CommandResult | None:
        blocked = self._collision(cmd)
        if blocked is not None:
            return CommandResult(
                cmd.id,
                "error",
                f"blocked: the arm touched the {blocked}; stopped",
                self.held_object(),
            )
        if cmd.watch_held and self._closed and self.held_object() != cmd.watch_held:
            if not self._still_held_soon(cmd.watch_held):
                self._held = None
                return CommandResult(
                    cmd.id, "dropped", f"dropped the {cmd.watch_held} during the motion", None
                )
        if cmd.until_contact and self._touches_something(cmd.watch_held):
            self._held = self.held_object() if self._closed else None
            return CommandResult(cmd.id, "contact", "stopped at contact", self._held)
        return None

    def _collision(self, cmd: Command) -> str | None:
        """A twin the arm (not just the finger pads) or the held object runs into, if any.

        The planner knows no obstacles, so this is the safety net: the motion stops
        and says what it hit, instead of shoving on (or silently losing the object).
        The pads may brush things and press lightly (grasping, placing); the held
        object may touch its destination only in a guarded move.
        """
        w = self.world
        fingers = set(w.finger_joints)
        for cp in w.contacts(w.robot):
            other = cp[2]
            if other == w.robot or (cmd.until_contact and cp[3] in fingers):
                continue
            tid = w.body_to_id.get(other)
            if tid is None or tid == self._held or tid == cmd.watch_held:
                continue
            # the pads may brush things (a flat object's table, the object they close on);
            # any other link touching, or the pads ramming, is a collision
            depth, force = (0.006, 25.0) if cp[3] in fingers else (0.002, 1.0)
            if cp[8] < -depth or cp[9] > force:
                return w.bodies[tid].twin.name
        if self._held and not (cmd.linear or cmd.until_contact):  # in transit it touches nothing
            for cp in w.contacts(w.bodies[self._held].body):
                tid = w.body_to_id.get(cp[2])
                if tid is not None and tid != self._held:
                    return w.bodies[tid].twin.name
        return None

    def _still_held_soon(self, twin_id: str) -> bool:
        """Contacts flicker for a step or two in a firm grasp: confirm a loss over a few steps."""
        for _ in range(3):
            self._apply_targets()
            self.world.step()
            if self.held_object() == twin_id:
                return True
        return False

    def _touches_something(self, held: str | None) -> bool:
        """The held object (or the fingertips) touching anything but the gripper."""
        w = self.world
        if held is not None:
            body = w.bodies[held].body
            return any(cp[2] != w.robot for cp in w.contacts(body))
        return any(
            cp[2] != w.robot for link in w.finger_joints for cp in w.contacts(w.robot, link_a=link)
        )

    def _open(self, cmd: Command) -> Motion:
        self._closed, self._held = False, None
        self._finger_target, self._finger_force = FINGER_MAX * 0.9, OPEN_FORCE
        for i in range(int(1.5 / TIME_STEP)):
            yield
            if i % 4 == 3 and self.gripper_width() >= 2 * FINGER_MAX * 0.88:
                break
        return CommandResult(cmd.id, "ok", "opened", None)

    def _close(self, cmd: Command) -> Motion:
        force = float(cmd.force if cmd.force is not None else 20.0)
        if not (0.0 < force <= 200.0):
            return (
                yield from answer(
                    CommandResult(cmd.id, "error", f"force {force} N outside 0-200 N")
                )
            )
        self._finger_target, self._finger_force, self._closed = 0.0, force, True
        last, still = self.gripper_width(), 0
        for i in range(int(2.0 / TIME_STEP)):
            yield
            if i % 4:
                continue
            width = self.gripper_width()
            still = still + 1 if abs(width - last) < 8e-5 else 0
            last = width
            if still > 6 or width < 1e-3:
                break
        self._held = self.held_object()
        msg = f"holding the {self._held}" if self._held else "closed on nothing"
        return CommandResult(cmd.id, "ok", msg, self._held)


def resting_place(world: World, twin_id: str) -> str | None:
    """The container the object is in (bottom below the rim, inside the walls), else
    the surface it touches. Lying *on* a container's rim is not "in" it."""
    pose = world.twin_pose(twin_id)
    obj = world.bodies[twin_id].twin
    for tb in world.bodies.values():
        t = tb.twin
        if (
            t.container
            and t.id != twin_id
            and inside_container(obj, pose, t, world.twin_pose(t.id))
        ):
            return t.id
    body = world.bodies[twin_id].body
    for cp in world.contacts(body):
        other = world.body_to_id.get(cp[2])
        if other and world.bodies[other].twin.surface:
            return other
    return None


class SimWorld:
    """Where twins are, measured in pybullet (:class:`studio.robot.WorldModel`)."""

    def __init__(self, core: SimRobot) -> None:
        self._core = core

    def pose_of(self, twin_id: str) -> Pose:
        return self._core.world.twin_pose(twin_id)

    def resting_in(self, twin_id: str) -> str | None:
        return resting_place(self._core.world, twin_id)

    def reset(self) -> None:
        self._core.reset()


def sim_cell(scene: Scene) -> Cell:
    """A fresh pybullet cell for ``scene``: the default back end."""
    return SimRobot(scene).cell
