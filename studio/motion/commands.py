"""Arm and gripper commands as motions: one generator per command, one step per control tick.

The simulator and the ideal kinematic arm run commands the same way: a command
becomes a generator that sets targets once per control step and finally returns
its :class:`studio.robot.CommandResult`, so a motion can be interrupted (stop, a
new command, a detected drop) at any step. What a move plans (the nearest IK
solution, a straight line, a planned path) is decided here once; how a back end
follows a path, opens and closes is its own.

Every move becomes its set-points here, one per control period: a straight move (joint
line or TCP line) by min-jerk timing, a planned path through via points by TOPP-RA along
its rounded corners (:mod:`studio.motion.timing`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Generator

import numpy as np

from studio.motion.timing import acceleration_limits, timed_path, velocity_limits
from studio.motion.trajectory import (
    CONTROL_PERIOD,
    joint_waypoints,
    linear_waypoints,
    move_joints_path,
    speed_fraction,
    speed_limits,
    trajectory,
)
from studio.robot import Command, CommandResult
from studio.ur10.kinematics import UR10Kinematics

Motion = Generator[None, None, CommandResult]


def answer(result: CommandResult) -> Motion:
    """A motion that ends at its first step with ``result`` (nothing moves)."""
    if False:  # pragma: no cover - makes this a generator that returns at once
        yield
    return result


class CommandMotions(ABC):
    """The dispatch from a command to its motion, shared by every stepped back end."""

    kin: UR10Kinematics

    @property
    @abstractmethod
    def held(self) -> str | None: ...

    @abstractmethod
    def _plan_from(self) -> np.ndarray:
        """The joints a new motion starts from (the last set-point)."""

    @abstractmethod
    def _follow(self, cmd: Command, setpoints: np.ndarray) -> Motion:
        """Send ``setpoints`` (one joint vector a row, one a control period), the last one
        the goal, watching what ``cmd`` asks to be watched."""

    @abstractmethod
    def _open(self, cmd: Command) -> Motion: ...

    @abstractmethod
    def _close(self, cmd: Command) -> Motion: ...

    def _motion_for(self, cmd: Command) -> Motion:
        if cmd.kind == "move":
            return self._move(cmd)
        if cmd.kind == "move_joints":
            return self._move_joints(cmd)
        if cmd.kind == "open":
            return self._open(cmd)
        if cmd.kind == "close":
            return self._close(cmd)
        return answer(CommandResult(cmd.id, "error", f"unknown command kind {cmd.kind!r}"))

    def _move(self, cmd: Command) -> Motion:
        if cmd.pose is None:
            return (yield from answer(CommandResult(cmd.id, "error", "move needs a pose")))
        plan = linear_waypoints if cmd.linear else joint_waypoints
        start = self._plan_from().copy()
        path = plan(self.kin, start, cmd.pose)
        if isinstance(path, str):
            return (yield from answer(CommandResult(cmd.id, "unreachable", path, self.held)))
        return (yield from self._follow(cmd, _min_jerk(cmd, start, path)))

    def _move_joints(self, cmd: Command) -> Motion:
        path = move_joints_path(cmd)
        if isinstance(path, str):
            return (yield from answer(CommandResult(cmd.id, "error", path)))
        start = self._plan_from().copy()
        if not cmd.via:
            return (yield from self._follow(cmd, _min_jerk(cmd, start, path)))
        fraction = speed_fraction(cmd.speed)
        points = np.vstack([start, *path])
        setpoints = timed_path(points, cmd.blend, velocity_limits(fraction),
                               acceleration_limits(fraction), CONTROL_PERIOD)  # fmt: skip
        return (yield from self._follow(cmd, setpoints))


def _min_jerk(cmd: Command, start: np.ndarray, waypoints: list[np.ndarray]) -> np.ndarray:
    return trajectory(start, waypoints, speed_limits(cmd.speed), CONTROL_PERIOD)
