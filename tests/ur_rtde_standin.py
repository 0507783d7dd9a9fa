"""An in-process stand-in for ur-rtde's three interface classes, for testing RtdeRobot.

NOT a UR controller and NOT ur-rtde: it offers the methods RtdeRobot calls, with
ur-rtde's names and argument order, records every call with the stand-in's clock, and
answers with states produced by the studio's ideal kinematic arm standing behind it
(``moveJ``/``moveL`` become that arm's joint and straight-line motions). Tests can
reject targets (safety limits), trigger a protective stop, or drop the connection.

``getActualTCPForce`` models contact: zero in free space, a stiff spring
(:data:`CONTACT_STIFFNESS`) on how far the ideal arm's fingers or held object are pressed
into what is below them; the digital outputs close and open the ideal arm's jaws.

What it cannot tell: how a real controller times, blends, decelerates or judges safety,
or how noisy its force estimate is.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from studio.kinematic.robot import KinematicRobot
from studio.robot import Command
from studio.scene import Scene
from studio.ur10.limits import MOVEJ_SPEED, MOVEL_SPEED

#: Newtons per metre of the stand-in's contact: a stiff support under a stiff gripper.
CONTACT_STIFFNESS = 50_000.0


@dataclass
class Call:
    time: float
    interface: str
    name: str
    args: tuple[Any, ...]


@dataclass
class StandInController:
    """The shared state behind the three stand-in interfaces: one simulated controller."""

    scene: Scene
    arm: KinematicRobot = field(init=False)
    calls: list[Call] = field(default_factory=list)
    connected: bool = True
    protective_stop: bool = False
    #: targets the "controller" refuses: called with the pose vector (base frame) or joints
    rejects_pose: Callable[[list[float]], bool] = lambda pose: False
    rejects_joints: Callable[[list[float]], bool] = lambda q: False
    inputs: dict[int, bool] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.arm = KinematicRobot(self.scene)

    @property
    def now(self) -> float:
        return self.arm.time

    def sleep(self, seconds: float) -> None:
        """The RtdeRobot's ``sleep``: robot time passes for the arm behind the stand-in."""
        if not self.protective_stop:
            self.arm.advance(seconds)
        else:
            self.arm.steps += max(1, round(seconds / (2 / 240)))

    def record(self, interface: str, name: str, *args: Any) -> None:
        if not self.connected:
            raise RuntimeError(f"stand-in: {interface}.{name}: not connected")  # as ur-rtde does
        self.calls.append(Call(self.now, interface, name, args))

    def named(self, name: str) -> list[Call]:
        return [c for c in self.calls if c.name == name]

    def interfaces(self, host: str) -> Any:
        """The ``connect`` factory RtdeRobot takes: the three stand-ins for ``host``."""
        from studio.rtde.interfaces import RtdeInterfaces

        self.record("factory", "connect", host)
        return RtdeInterfaces(
            StandInRTDEControl(self), StandInRTDEReceive(self), StandInRTDEIO(self)
        )


class StandInRTDEControl:
    """Stands in for ``rtde_control.RTDEControlInterface``."""

    def __init__(self, ctl: StandInController) -> None:
        self.ctl = ctl

    def moveJ(self, q, *args) -> bool:  # noqa: ANN001 (ur-rtde's two overloads)
        """``moveJ(q, speed, acceleration, async)``, or ``moveJ(path, async)`` with each entry
        six joints, speed, acceleration and blend, as ur-rtde takes them."""
        self.ctl.record("control", "moveJ", q, *args)
        if self.ctl.protective_stop:
            return False
        if q and isinstance(q[0], list):  # a path: through every point, stopping at each
            assert all(len(e) == 9 for e in q), "a moveJ path entry is 6 joints, v, a, blend"
            points = [tuple(e[:6]) for e in q]
            speed = q[0][6]
            self.ctl.arm.submit(
                Command("move_joints", joints=points[-1], via=tuple(points[:-1]),
                        speed=speed / (MOVEJ_SPEED * 0.25))
            )  # fmt: skip
            return True
        speed = args[0]
        self.ctl.arm.submit(
            Command("move_joints", joints=tuple(q), speed=speed / (MOVEJ_SPEED * 0.25))
        )
        return True

    def moveL(
        self, pose: list[float], speed: float, acceleration: float, asynchronous: bool
    ) -> bool:
        self.ctl.record("control", "moveL", pose, speed, acceleration, asynchronous)
        if self.ctl.protective_stop:
            return False
        world = self.ctl.arm.kin.from_base_values(pose)
        self.ctl.arm.submit(
            Command("move", pose=world, linear=True, speed=speed / (MOVEL_SPEED * 0.25))
        )
        return True

    def stopJ(self, a: float, asynchronous: bool) -> None:
        self.ctl.record("control", "stopJ", a, asynchronous)
        self.ctl.arm.submit(Command("stop"))

    def stopL(self, a: float, asynchronous: bool) -> None:
        self.ctl.record("control", "stopL", a, asynchronous)
        self.ctl.arm.submit(Command("stop"))

    def isPoseWithinSafetyLimits(self, pose: list[float]) -> bool:
        self.ctl.record("control", "isPoseWithinSafetyLimits", pose)
        return (
            not self.ctl.rejects_pose(pose)
            and self.ctl.arm.kin.ik(self.ctl.arm.kin.from_base_values(pose)).ok
        )

    def isJointsWithinSafetyLimits(self, q: list[float]) -> bool:
        self.ctl.record("control", "isJointsWithinSafetyLimits", q)
        return not self.ctl.rejects_joints(q)

    def getAsyncOperationProgress(self) -> int:
        self.ctl.record("control", "getAsyncOperationProgress")
        return 0 if self.ctl.arm.busy and not self.ctl.protective_stop else -1

    def setTcp(self, tcp_offset: list[float]) -> bool:
        self.ctl.record("control", "setTcp", tcp_offset)
        return True

    def setPayload(self, mass: float, cog: list[float]) -> bool:
        self.ctl.record("control", "setPayload", mass, cog)
        return True

    def isConnected(self) -> bool:
        return self.ctl.connected

    def reconnect(self) -> bool:
        return self.ctl.connected

    def disconnect(self) -> None:
        self.ctl.record("control", "disconnect")


class StandInRTDEReceive:
    """Stands in for ``rtde_receive.RTDEReceiveInterface``."""

    def __init__(self, ctl: StandInController) -> None:
        self.ctl = ctl

    def getActualQ(self) -> list[float]:
        if not self.ctl.connected:
            raise RuntimeError("stand-in: receive: not connected")
        return list(self.ctl.arm.joints())

    def isProtectiveStopped(self) -> bool:
        return self.ctl.protective_stop

    def getActualTCPForce(self) -> list[float]:
        """The force a controller would estimate at the TCP: none in free space; pressing on
        a support, a stiff spring on the depth the ideal arm's clearance shows (the held
        object's underside, or the fingers', below what is under them)."""
        self.ctl.record("receive", "getActualTCPForce")
        arm = self.ctl.arm
        gap = arm.world.clearance_matrix(arm.kin.fk_matrix(arm.q))
        return [0.0, 0.0, CONTACT_STIFFNESS * max(0.0, -gap), 0.0, 0.0, 0.0]

    def isConnected(self) -> bool:
        return self.ctl.connected

    def reconnect(self) -> bool:
        return self.ctl.connected

    def disconnect(self) -> None:
        self.ctl.record("receive", "disconnect")


class StandInRTDEIO:
    """Stands in for ``rtde_io.RTDEIOInterface``."""

    def __init__(self, ctl: StandInController) -> None:
        self.ctl = ctl

    def setToolDigitalOut(self, output_id: int, signal_level: bool) -> bool:
        self.ctl.record("io", "setToolDigitalOut", output_id, signal_level)
        self._jaws(signal_level)
        return True

    def setStandardDigitalOut(self, output_id: int, signal_level: bool) -> bool:
        self.ctl.record("io", "setStandardDigitalOut", output_id, signal_level)
        self._jaws(signal_level)
        return True

    def _jaws(self, close: bool) -> None:
        """The gripper on the output: the ideal arm's jaws close (on what is between them) or
        open, so what it holds counts in the contact force."""
        self.ctl.arm.submit(Command("close", force=40.0) if close else Command("open"))

    def reconnect(self) -> bool:
        return self.ctl.connected

    def disconnect(self) -> None:
        self.ctl.record("io", "disconnect")
