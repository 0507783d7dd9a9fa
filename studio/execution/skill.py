"""The pick-and-place skill as it runs: one :class:`Execution` walks the paper's order
(Pre, G, F, Post, D, R) through the robot seam, and :func:`judge` says how it ended.

Each step it completes is reported as the task model's own parameter, so the model
follows execution by value, not by counting.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from studio.execution.free_moves import free_goal, straight_to
from studio.execution.placement import (
    FOLLOW_TOLERANCE,
    RETREAT,
    SIDE_BACK_OFF,
    PickPlace,
    PlanError,
    Waypoints,
    backed_off,
    carry_path,
    check_place,
    fit_grasp,
    plan_waypoints,
    pointing_down,
)
from studio.motion.collision import CollisionModel
from studio.motion.planner import JointPath, plan_path, the
from studio.motion.timing import collision_free_blend
from studio.motion.trajectory import linear_waypoints
from studio.pose import Pose
from studio.robot import Cell, Command, CommandResult, Joints, WorldModel
from studio.scene import PERSON, Scene
from studio.task.model import Param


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
        if not pointing_down(tcp):  # held from the side: slide the jaws off it, then rise
            tcp = backed_off(tcp, SIDE_BACK_OFF)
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
