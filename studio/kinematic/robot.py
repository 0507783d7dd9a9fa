"""The ideal kinematic UR-10: commanded trajectories followed exactly, no physics.

The same min-jerk trajectories as the simulator (:mod:`studio.motion.trajectory`,
same speed fraction, same 120 Hz control period), so a motion takes the same robot
time on either back end; but the joints *are* the set-points, a grasp never slips
and a released twin drops straight down (:class:`studio.tracked_world.TrackedWorld`).
It is a real back end for weak machines and for the dialogue and language tests;
everything about physics (grasps, drops, collisions) stays with the pybullet tests.

As in the simulator, one command runs at a time for arm and gripper together: a
new command replaces the running one, whose result is then ``stopped``.
"""

from __future__ import annotations

from collections.abc import Generator
from dataclasses import dataclass

import numpy as np

from studio.grasp import MAX_GRASP_WIDTH, grasp_width
from studio.motion.commands import CommandMotions, Motion, answer
from studio.motion.trajectory import (
    CONTROL_PERIOD,
)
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
from studio.tracked_world import TrackedWorld
from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.model import FINGER_MAX, HOME_JOINTS

#: The jaws' opening when open, metres (the simulator's finger target).
OPEN_WIDTH = 2 * FINGER_MAX * 0.9
#: Robot time the jaws take: a fixed part (the simulator waits for them to be still) plus the
#: full stroke's travel time, in proportion; 0.4 s for the whole stroke, 0.25 s onto a 5 cm cube,
#: as the pybullet gripper measures.
GRIP_SETTLE = 0.1
GRIP_STROKE_TIME = 0.3
#: The jaws close around an object at most this much wider than their opening, metres.
WIDTH_SLACK = 0.001
MAX_FORCE = 200.0

#: One ``next()`` per control step; returns the command's result.


@dataclass
class _Running:
    command: Command
    motion: Motion


class KinematicRobot(CommandMotions):
    """The core of the ideal cell: joints, jaws and clock, and the tracked world they move.

    A :class:`studio.robot.Controller`: with its :class:`TrackedWorld` it makes the
    :class:`studio.robot.Cell` (:attr:`cell`).
    """

    def __init__(self, scene: Scene) -> None:
        self.scene = scene
        self.kin = UR10Kinematics(scene.robot_base)
        self.world = TrackedWorld(scene, tcp=self.tcp, on_reset=self._home)
        self.q = np.array(HOME_JOINTS, dtype=float)
        self.width = OPEN_WIDTH
        self.closed = False
        self.steps = 0  # control steps since start: the robot clock
        self._clock = StepClock(CONTROL_PERIOD)
        self._running: _Running | None = None
        self._results: dict[str, CommandResult] = {}

    @property
    def cell(self) -> Cell:
        return cell_of(self, self.world)

    @property
    def kinematics(self) -> UR10Kinematics:
        return self.kin

    def state(self) -> RobotState:
        q = self.joints()
        return RobotState(
            q, self.kin.fk(q), self.width, self.closed, self.held, self.busy, True, self.time
        )

    def close(self) -> None:
        """Nothing to release: no process, no connection."""

    # ----- state ---------------------------------------------------------
    @property
    def time(self) -> float:
        return self.steps * CONTROL_PERIOD

    @property
    def busy(self) -> bool:
        return self._running is not None

    @property
    def held(self) -> str | None:
        return self.world.held

    def tcp(self) -> Pose:
        return self.kin.fk(self.q)

    def joints(self) -> Joints:
        return tuple(float(v) for v in self.q)

    # ----- commands and time -------------------------------------------------
    def submit(self, command: Command) -> str:
        if command.kind == "stop":
            self._finish_running("stopped", "stopped on request")
            self._results[command.id] = CommandResult(command.id, "ok", "stopped", self.held)
            return command.id
        self._finish_running("stopped", "replaced by a new command")
        self._running = _Running(command, self._motion_for(command))
        return command.id

    def result(self, command_id: str) -> CommandResult | None:
        return self._results.get(command_id)

    def advance(self, seconds: float) -> None:
        """Whole control steps; a remainder is carried over, so the clock never drifts."""
        for _ in range(self._clock.steps(seconds)):
            self._step()

    def jog(self, joints: Joints) -> None:
        """Put the arm there at once (guiding: the person's drag, not a planned motion)."""
        self.q = np.asarray(joints, dtype=float)

    def reset(self) -> None:
        """The scene's twins back in place, the arm home, the jaws open (the world's reset)."""
        self.world.reset()

    def _home(self) -> None:
        self._finish_running("stopped", "reset")
        self.q = np.array(HOME_JOINTS, dtype=float)
        self.width, self.closed = OPEN_WIDTH, False

    def _step(self) -> None:
        self.steps += 1
        if self._running is None:
            return
        try:
            next(self._running.motion)
        except StopIteration as done:
            self._results[self._running.command.id] = done.value
            self._running = None

    def _finish_running(self, status: ResultStatus, message: str) -> None:
        if self._running is not None:
            cid = self._running.command.id
            self._results[cid] = CommandResult(cid, status, message, self.held)
            self._running.motion.close()
            self._running = None

    # ----- motions: generators, one yield per control step ----------------------
    def _plan_from(self) -> np.ndarray:
        return self.q

    def _follow(self, cmd: Command, setpoints: np.ndarray) -> Motion:
        """Exactly the simulator's set-points, one per control step; the last one is arrival.

        An ideal gripper never drops what it holds, so ``watch_held`` fails only when
        the named twin was not held to begin with.
        """
        if cmd.watch_held and self.closed and self.held != cmd.watch_held:
            msg = f"dropped the {cmd.watch_held} during the motion"
            return (yield from answer(CommandResult(cmd.id, "dropped", msg, self.held)))
        gap = self._clearance() if cmd.until_contact else 0.0
        for i, q in enumerate(setpoints):
            before, self.q = self.q, q
            if cmd.until_contact:
                now = self._clearance()
                if now <= 0.0:
                    self._back_to_contact(before, q, gap, now)
                    return CommandResult(cmd.id, "contact", "stopped at contact", self.held)
                gap = now
            if i + 1 < len(setpoints):
                yield
        return CommandResult(cmd.id, "ok", "arrived", self.held)

    def _clearance(self) -> float:
        return self.world.clearance_matrix(self.kin.fk_matrix(self.q))

    def _back_to_contact(
        self, before: np.ndarray, after: np.ndarray, gap: float, now: float
    ) -> None:
        """Within the last control step, the joints where the clearance was zero (linearly);
        where the motion began when it started in contact."""
        self.q = before + (after - before) * (gap / (gap - now)) if gap > 0.0 else before

    def _close(self, cmd: Command) -> Motion:
        force = float(cmd.force if cmd.force is not None else 20.0)
        if not (0.0 < force <= MAX_FORCE):
            msg = f"force {force} N outside 0-{MAX_FORCE:.0f} N"
            return (yield from answer(CommandResult(cmd.id, "error", msg)))
        self.closed = True
        tcp = self.tcp()
        target = self.held or self.world.twin_at(tcp)
        if target is not None:
            w = grasp_width(self.scene.twin(target))
            if w > MAX_GRASP_WIDTH or w > self.width + WIDTH_SLACK:
                target = None  # too wide for the jaws: they close beside or onto it, not around
        final = grasp_width(self.scene.twin(target)) if target else 0.0
        yield from self._move_jaws(final)
        if target is not None and self.held != target:
            self.world.attach(target, tcp)
        msg = f"holding the {target}" if target else "closed on nothing"
        return CommandResult(cmd.id, "ok", msg, target)

    def _open(self, cmd: Command) -> Motion:
        self.closed = False
        self.world.release(self.tcp())
        yield from self._move_jaws(OPEN_WIDTH)
        return CommandResult(cmd.id, "ok", "opened", None)

    def _move_jaws(self, final: float) -> Generator[None, None, None]:
        """The jaws from their width to ``final`` at the simulator's pace (one step if there)."""
        start = self.width
        travel = abs(final - start)
        seconds = GRIP_SETTLE + GRIP_STROKE_TIME * travel / OPEN_WIDTH if travel > 1e-4 else 0.0
        n = max(1, round(seconds / CONTROL_PERIOD))
        for i in range(1, n + 1):
            self.width = start + (final - start) * i / n
            if i < n:
                yield


def kinematic_cell(scene: Scene) -> Cell:
    """A fresh ideal cell for ``scene``: ``studio serve --robot kinematic``."""
    return KinematicRobot(scene).cell
