"""The UR-10 over RTDE (``ur-rtde``), behind the robot seam.

:class:`RtdeRobot` is a :class:`studio.robot.Controller`: the studio's commands become
``moveJ``/``moveL`` (asynchronous, so a Stop can interrupt them), ``stopJ``/``stopL``,
and digital outputs for the gripper; its world model is a
:class:`studio.tracked_world.TrackedWorld` (the scene plus what the arm did: a real cell
here has no perception).

Safety first, in this order for every motion:

1. the studio's own planning: IK within the joint limits, and for a straight move IK
   every centimetre along the line (the same as the simulated arm);
2. the controller's own judgement: ``isJointsWithinSafetyLimits`` on the joint target and
   ``isPoseWithinSafetyLimits`` on the TCP target (safety planes, reach, tool orientation);
   a target either rejects is answered ``unreachable`` and never sent;
3. a reduced speed by default (:data:`studio.ur10.limits.FIRST_RUN_SPEED` of the full speeds).

A guarded move (placing until contact) is the controller's own: the ``moveL`` aims at the
studio's target below the resting pose, and every control tick reads the TCP force
estimate (``getActualTCPForce``); a rise of :data:`CONTACT_FORCE` stops it (``stopL``),
answered ``contact``.

Stop sends ``stopJ``/``stopL`` from :meth:`RtdeRobot.submit` itself, the same control
tick; a protective stop ends the running command with a message the dialogue speaks
(what was taught is kept); a lost connection makes the arm ``online = False``, the
same "robot offline" path as the MQTT robot, and reconnecting is tried every few seconds.

The three ur-rtde interface classes come from a ``connect`` function given to the
constructor (:func:`connect_ur_rtde` by default), so tests can stand in for the
controller at exactly this API boundary; only this module imports ur-rtde.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal, TypeVar

import numpy as np

from studio.motion.trajectory import fmt_position, linear_waypoints
from studio.pose import Pose
from studio.robot import Cell, Command, CommandResult, Joints, ResultStatus, RobotState, cell_of
from studio.rtde.interfaces import Connect, connect_ur_rtde
from studio.scene import Scene
from studio.tracked_world import TrackedWorld
from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.limits import (
    FIRST_RUN_SPEED,
    MOVEJ_ACCELERATION,
    MOVEJ_SPEED,
    MOVEL_ACCELERATION,
    MOVEL_SPEED,
)
from studio.ur10.model import FINGER_MAX, TCP_OFFSET

#: The UR controller's control period (125 Hz on a CB3): how finely time is sliced.
CONTROL_TICK = 1 / 125
#: Deceleration of a stop, rad/s^2 (joint) and m/s^2 (linear): ur-rtde's defaults.
STOP_J_DECELERATION = 2.0
STOP_L_DECELERATION = 10.0
#: A motion counts as arrived when every joint is this close to its target, rad.
ARRIVAL_TOLERANCE = 2e-3
#: A guarded move (place until contact) stops once the TCP force rises this much (N)
#: above what it was when the move began: the controller's own force estimate.
CONTACT_FORCE = 15.0
#: Seconds the jaws of a digital-output gripper are given to close or open.
GRIP_TIME = 0.5
#: Guiding (jog) speed: a fraction of the full joint speed.
GUIDE_SPEED = 0.15
RECONNECT_EVERY = 3.0
#: No async operation and not arrived within this many seconds of sending: the motion ended.
START_GRACE = 0.2
OPEN_WIDTH = 2 * FINGER_MAX * 0.9
PROTECTIVE_STOP = (
    "the arm made a protective stop; clear it on the teach pendant, then say go to carry on"
)
GripperWiring = Literal["tool-do", "controller-do"]
_T = TypeVar("_T")


@dataclass(frozen=True)
class RtdeOptions:
    """How the cell is wired and how fast it may go."""

    speed: float = FIRST_RUN_SPEED
    gripper: GripperWiring = "tool-do"
    gripper_output: int = 0
    gripper_mass: float = 0.925


@dataclass
class _Running:
    command: Command
    kind: Literal["J", "L", "grip"]
    target: Joints
    started: float = 0.0
    until: float = 0.0
    #: a guarded move: the TCP force (N) when it began, else None
    contact_from: float | None = None


class RtdeRobot:
    """A real UR-10 as the studio's :class:`~studio.robot.Controller` (see the module doc)."""

    def __init__(
        self,
        scene: Scene,
        host: str,
        connect: Connect = connect_ur_rtde,
        options: RtdeOptions | None = None,
        sleep: Callable[[float], None] = time.sleep,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.scene, self.host, self.options = scene, host, options or RtdeOptions()
        self._connect, self._sleep, self._clock = connect, sleep, clock
        self.kin = UR10Kinematics(scene.robot_base)
        self.world = TrackedWorld(scene, tcp=self.tcp)
        self.rtde = connect(host)
        self.online = True
        self._t0 = clock()
        self._q: Joints = tuple(float(v) for v in self.rtde.receive.getActualQ())
        self._closed_jaws = False
        self._running: _Running | None = None
        self._results: dict[str, CommandResult] = {}
        self._retry_at = 0.0
        self._configure()

    @property
    def cell(self) -> Cell:
        return cell_of(self, self.world)

    @property
    def kinematics(self) -> UR10Kinematics:
        return self.kin

    # ----- state ---------------------------------------------------------------------
    def tcp(self) -> Pose:
        return self.kin.fk(self._q)

    def state(self) -> RobotState:
        if self.online:
            self._read_joints()
        width = 0.0 if self._closed_jaws else OPEN_WIDTH
        return RobotState(
            self._q,
            self.tcp(),
            width,
            self._closed_jaws,
            self.world.held,
            self._running is not None,
            self.online,
            self._clock() - self._t0,
        )

    def result(self, command_id: str) -> CommandResult | None:
        return self._results.get(command_id)

    # ----- commands ------------------------------------------------------------------------
    def submit(self, command: Command) -> str:
        if not self.online:
            return self._answer(command, "offline", f"no connection to the UR-10 at {self.host}")
        if command.kind == "stop":
            self._halt("stopped", "stopped on request")
            return self._answer(command, "ok", "stopped")
        self._halt("stopped", "replaced by a new command")
        if self._guarded(lambda: self.rtde.receive.isProtectiveStopped()):
            return self._answer(command, "error", PROTECTIVE_STOP)
        if command.for_gripper:
            return self._grip(command)
        return self._move(command)

    def jog(self, joints: Joints) -> None:
        """Guiding: to ``joints`` at the guiding speed, once the controller accepts them."""
        q = [float(v) for v in joints]
        ok = self.online and self._guarded(
            lambda: (
                self.rtde.control.isJointsWithinSafetyLimits(q)
                and self.rtde.control.isPoseWithinSafetyLimits(
                    list(self.kin.to_base_values(self.kin.fk(q)))
                )
            )
        )
        if ok:
            self._halt("stopped", "replaced by guiding")
            speed = MOVEJ_SPEED * GUIDE_SPEED
            self._guarded(
                lambda: self.rtde.control.moveJ(q, speed, MOVEJ_ACCELERATION * GUIDE_SPEED, True)
            )

    def advance(self, seconds: float) -> None:
        """Wait ``seconds`` of real time in control ticks, watching the running command."""
        end = self._clock() + max(0.0, seconds)
        while True:
            self._watch()
            left = end - self._clock()
            if left <= 1e-9:
                return
            self._sleep(min(CONTROL_TICK, left))

    def close(self) -> None:
        if self.online:
            self._halt("stopped", "the studio closed")
        for part in (self.rtde.control, self.rtde.receive, self.rtde.io):
            self._guarded(part.disconnect)

    # ----- motions -----------------------------------------------------------------------
    def _move(self, cmd: Command) -> str:
        if cmd.kind == "move_joints":
            if cmd.joints is None or len(cmd.joints) != 6:
                return self._answer(cmd, "error", "move_joints needs six joint angles")
            goal = tuple(float(v) for v in cmd.joints)
            if cmd.via:
                return self._send_path(cmd, (*cmd.via, goal))
            return self._send_joints(cmd, goal)
        if cmd.pose is None:
            return self._answer(cmd, "error", "move needs a pose")
        pose = cmd.pose
        if not cmd.linear:
            ik = self.kin.ik(pose, self._q)
            if ik.joints is None:
                return self._answer(
                    cmd, "unreachable", f"cannot reach {fmt_position(pose)}: {ik.reason}"
                )
            return self._send_joints(cmd, ik.joints)
        path = linear_waypoints(self.kin, np.asarray(self._q), pose)
        if isinstance(path, str):
            return self._answer(cmd, "unreachable", path)
        target = tuple(float(v) for v in path[-1])
        values = list(self.kin.to_base_values(pose))
        if not self._controller_accepts(target, values):
            return self._rejected(cmd, pose)
        v = MOVEL_SPEED * self.options.speed * cmd.speed
        a = MOVEL_ACCELERATION * self.options.speed
        force = self._tcp_force() if cmd.until_contact else None
        cid = self._start(cmd, "L", target, lambda: self.rtde.control.moveL(values, v, a, True))
        if self._running is not None and self._running.command is cmd:
            self._running.contact_from = force
        return cid

    def _tcp_force(self) -> float | None:
        """The magnitude of the controller's TCP force estimate (N), None if unread."""
        f = self._guarded(lambda: self.rtde.receive.getActualTCPForce())
        return math.hypot(*f[:3]) if f else None

    def _send_joints(self, cmd: Command, q: Joints) -> str:
        if not self._controller_accepts(q, list(self.kin.to_base_values(self.kin.fk(q)))):
            return self._rejected(cmd, self.kin.fk(q))
        v = MOVEJ_SPEED * self.options.speed * cmd.speed
        a = MOVEJ_ACCELERATION * self.options.speed
        return self._start(cmd, "J", q, lambda: self.rtde.control.moveJ(list(q), v, a, True))

    def _send_path(self, cmd: Command, path: tuple[Joints, ...]) -> str:
        """A planned path as one asynchronous ``moveJ`` through its via points, every point
        checked by the controller first. Blend 0: moveJ is linear in joint space between
        points, so the arm stops at each and runs exactly the polyline the planner checked
        (ur-rtde's blend is a tool-space radius, not the joint-space rounding the simulator
        uses)."""
        for q in path:
            if not self._controller_accepts(q, list(self.kin.to_base_values(self.kin.fk(q)))):
                return self._rejected(cmd, self.kin.fk(q))
        v = MOVEJ_SPEED * self.options.speed * cmd.speed
        a = MOVEJ_ACCELERATION * self.options.speed
        entries = [[*map(float, q), v, a, 0.0] for q in path]
        return self._start(cmd, "J", path[-1], lambda: self.rtde.control.moveJ(entries, True))

    def _controller_accepts(self, q: Joints, pose_values: list[float]) -> bool:
        c = self.rtde.control
        return bool(
            self._guarded(
                lambda: (
                    c.isJointsWithinSafetyLimits(list(q))
                    and c.isPoseWithinSafetyLimits(pose_values)
                )
            )
        )

    def _rejected(self, cmd: Command, pose: Pose) -> str:
        return self._answer(
            cmd,
            "unreachable",
            f"the controller's safety limits reject {fmt_position(pose)}; nothing was sent",
        )

    def _start(
        self, cmd: Command, kind: Literal["J", "L"], target: Joints, send: Callable[[], bool]
    ) -> str:
        sent = self._guarded(send)
        if not self.online:
            return self._answer(cmd, "offline", f"lost the UR-10 at {self.host}")
        if not sent:
            return self._answer(cmd, "error", "the controller refused the motion")
        self._running = _Running(cmd, kind, target, started=self._clock())
        return cmd.id

    def _grip(self, cmd: Command) -> str:
        close = cmd.kind == "close"
        n = self.options.gripper_output
        io = self.rtde.io
        setter = (
            io.setToolDigitalOut if self.options.gripper == "tool-do" else io.setStandardDigitalOut
        )
        if not self._guarded(lambda: setter(n, close)):
            return self._answer(
                cmd,
                "offline" if not self.online else "error",
                "the gripper output could not be set",
            )
        self._closed_jaws = close
        self._running = _Running(cmd, "grip", self._q, until=self._clock() + GRIP_TIME)
        return cmd.id

    # ----- watching ----------------------------------------------------------------------
    def _watch(self) -> None:
        """One look at the controller: connection, protective stop, the running command."""
        if not self.online:
            self._try_reconnect()
            return
        connected = self._guarded(
            lambda: self.rtde.control.isConnected() and self.rtde.receive.isConnected()
        )
        if not connected:
            self._lost()
            return
        self._read_joints()
        run = self._running
        if run is None:
            return
        if self._guarded(lambda: self.rtde.receive.isProtectiveStopped()):
            self._finish("stopped", PROTECTIVE_STOP)
        elif run.contact_from is not None and self._touched(run.contact_from):
            self._halt("contact", "stopped at contact")
        elif run.kind == "grip":
            if self._clock() >= run.until:
                self._finish_grip(run.command)
        elif (self._guarded(lambda: self.rtde.control.getAsyncOperationProgress()) or 0) < 0:
            gap = max(abs(a - b) for a, b in zip(self._q, run.target, strict=True))
            if gap <= ARRIVAL_TOLERANCE:
                self._finish("ok", "arrived")
            elif self._clock() - run.started > START_GRACE:
                self._finish("stopped", f"the controller ended the motion {gap:.3f} rad short")

    def _touched(self, before: float) -> bool:
        now = self._tcp_force()
        return now is not None and now - before >= CONTACT_FORCE

    def _finish_grip(self, cmd: Command) -> None:
        tcp = self.tcp()
        if cmd.kind == "close":
            target = self.world.held or self.world.twin_at(tcp)
            if target is not None and self.world.held != target:
                self.world.attach(target, tcp)
            mass = self.scene.twin(target).mass if target else 0.0
        else:
            self.world.release(tcp)
            mass = 0.0
        self._set_payload(mass)
        self._finish("ok", f"holding the {self.world.held}" if self.world.held else "jaws moved")

    def _halt(self, status: ResultStatus, message: str) -> None:
        """Stop whatever moves now (stopJ or stopL), and answer its command."""
        run = self._running
        if run is None:
            return
        if run.kind == "J":
            self._guarded(lambda: self.rtde.control.stopJ(STOP_J_DECELERATION, True))
        elif run.kind == "L":
            self._guarded(lambda: self.rtde.control.stopL(STOP_L_DECELERATION, True))
        self._finish(status, message)

    def _finish(self, status: ResultStatus, message: str) -> None:
        run, self._running = self._running, None
        if run is not None:
            cid = run.command.id
            self._results[cid] = CommandResult(cid, status, message, self.world.held)

    def _answer(self, cmd: Command, status: ResultStatus, message: str) -> str:
        self._results[cmd.id] = CommandResult(cmd.id, status, message, self.world.held)
        return cmd.id

    # ----- the connection ----------------------------------------------------------------
    def _configure(self) -> None:
        """The studio's TCP and the empty gripper's payload on the controller."""
        self._guarded(lambda: self.rtde.control.setTcp([0.0, 0.0, TCP_OFFSET, 0.0, 0.0, 0.0]))
        self._set_payload(self.scene.twin(self.world.held).mass if self.world.held else 0.0)

    def _set_payload(self, carried: float) -> None:
        mass = self.options.gripper_mass + carried
        self._guarded(lambda: self.rtde.control.setPayload(mass, [0.0, 0.0, TCP_OFFSET / 2]))

    def _read_joints(self) -> None:
        q = self._guarded(lambda: self.rtde.receive.getActualQ())
        if self.online and q:
            self._q = tuple(float(v) for v in q)

    def _guarded(self, call: Callable[[], _T]) -> _T | None:
        """A call to the controller; a dropped connection (RuntimeError in ur-rtde) is 'offline'."""
        try:
            return call()
        except RuntimeError:
            self._lost()
            return None

    def _lost(self) -> None:
        if self.online:
            self.online = False
            self._finish("offline", f"lost the connection to the UR-10 at {self.host}")
            self._retry_at = self._clock() + RECONNECT_EVERY

    def _try_reconnect(self) -> None:
        if self._clock() < self._retry_at:
            return
        self._retry_at = self._clock() + RECONNECT_EVERY
        try:
            back = all(p.reconnect() for p in (self.rtde.control, self.rtde.receive, self.rtde.io))
        except RuntimeError:
            back = False
        if back:
            self.online = True
            self._configure()
            self._read_joints()


def rtde_cell(
    scene: Scene, host: str, connect: Connect = connect_ur_rtde, options: RtdeOptions | None = None
) -> Cell:
    """A cell on the real UR-10 at ``host``: ``studio serve|run|robot --ur HOST``."""
    return RtdeRobot(scene, host, connect, options).cell
