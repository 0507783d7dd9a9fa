"""A parsed URScript program executed on a robot cell: the evidence that it does what was taught.

Two passes, so that nothing moves when something is wrong: :func:`studio.urscript.check.check`
walks the whole program first and names the line and column of the first problem;
:class:`DryRun` then executes it statement by statement through the seam's
:class:`~studio.robot.Command` s, within an interpreter-step budget
(:class:`~studio.urscript.evaluate.Budget`) and a robot-time bound per loop.

The end is judged by what the simulation did, not by what the header claims: the
program must have picked up the object the ``# object:`` header names (the gripper held
it) and let go of it, and then the object's own resting place decides
(:func:`studio.execution.skill.judge`); a hand-over must have let go within
:data:`HANDOVER_TOLERANCE` of the scene's hand-over point. The header only says which
object and destination to judge, so an edited header cannot make an empty or a wrong
program pass.

What the dry run assumes of the cell: every digital output drives the gripper (high =
closed, at :data:`DO_GRIP_FORCE`), as the exporter wires it; ``rq_move_and_wait`` closes
for a position of 128 or more and opens below; a digital input reads :attr:`DryRun.inputs`
(default: high, the simulated person takes the object at once).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from studio.execution.skill import Outcome, judge, outcome_in
from studio.robot import Cell, Command, CommandResult, Joints, run_to_completion
from studio.scene import PERSON, Scene
from studio.ur10.limits import FIRST_RUN_SPEED, MOVEJ_SPEED, MOVEL_SPEED
from studio.urscript.check import FUNCTIONS, Intent, check, check_sleep, intent_of
from studio.urscript.emit import robotiq_newtons
from studio.urscript.evaluate import Budget, DryRunError, evaluate, kind
from studio.urscript.parse import Call, Script, Statement, While
from studio.world.places import handover_point

__all__ = ["DryRun", "DryRunError", "Intent", "check", "intent_of"]

#: A digital-output gripper cannot be told a force: the dry run closes it with this.
DO_GRIP_FORCE = 40.0
#: Robot time after the program's last statement for the object to come to rest.
SETTLE = 0.5
MAX_LOOP_SECONDS = 600.0
STEP = 1 / 30
#: A hand-over counts when the jaws opened this close to the scene's hand-over point (m).
HANDOVER_TOLERANCE = 0.05


# ----- running ---------------------------------------------------------------------------


class _Finished(Exception):
    """The program cannot go on (a motion failed, the grasp missed): the outcome says why."""

    def __init__(self, outcome: Outcome) -> None:
        self.outcome = outcome


@dataclass
class DryRun:
    """One program on one cell; :meth:`run` returns the outcome, :attr:`arrived` the joints
    the arm reached after each motion (for comparing with the studio's own execution)."""

    script: Script
    cell: Cell
    scene: Scene
    inputs: bool = True
    arrived: list[Joints] = field(default_factory=list)
    budget: Budget = field(default_factory=Budget)
    _force: float = field(default_factory=lambda: robotiq_newtons(0))
    _held: str | None = None
    _grasped: bool = False
    _let_go_at: Any = None

    def __post_init__(self) -> None:
        self.intent = intent_of(self.script)
        kin = self.cell.arm.kinematics
        check(self.script, kin)
        for twin in (self.intent.object, self.intent.destination):
            if twin != PERSON and not self.scene.has(twin):
                line = self.script.header["object"][1]
                raise DryRunError(line, f"scene '{self.scene.name}' has no twin '{twin}'")

    def run(self) -> Outcome:
        t0, wall0 = self.cell.arm.state().time, time.perf_counter()
        try:
            self._block(self.script.body, {})
            self.cell.advance(SETTLE)
            outcome = self._judge()
        except _Finished as stop:
            outcome = stop.outcome
        outcome.sim_seconds = self.cell.arm.state().time - t0
        outcome.wall_seconds = time.perf_counter() - wall0
        return outcome

    def _judge(self) -> Outcome:
        """The end, by what the simulation did (see the module doc)."""
        obj, dest = self.intent.object, self.intent.destination
        if not self._grasped:
            return self._outcome("missed", f"the program never picked up the {obj}")
        if self._held is not None:
            return self._outcome("error", f"the program ends still holding the {obj}")
        if dest != PERSON:
            return judge(self.cell.world, self.scene, obj, dest)
        assert self._let_go_at is not None
        off = math.dist(self._let_go_at, handover_point(self.scene))
        if off > HANDOVER_TOLERANCE:
            return self._outcome(
                "dropped", f"let go of the {obj} {off * 100:.0f} cm from the hand-over point"
            )
        return judge(self.cell.world, self.scene, obj, dest)

    def _outcome(self, status: str, message: str) -> Outcome:
        i = self.intent
        return outcome_in(self.cell.world, self.scene, i.object, i.destination, status, message)

    def _block(self, body: tuple[Statement, ...], env: dict[str, Any]) -> None:
        for s in body:
            match s:
                case Call():
                    self.budget.spend(s.line, s.column)
                    self.call(s, env)
                case While(condition, loop, line):
                    self._loop(condition, loop, line, env)
                case _:
                    self.budget.spend(s.line)
                    env[s.name] = evaluate(s.value, env, self, self.budget, s.line)

    def _loop(
        self, condition: Any, loop: tuple[Statement, ...], line: int, env: dict[str, Any]
    ) -> None:
        started = self.cell.arm.state().time
        while self._condition(condition, line, env):
            if self.cell.arm.state().time - started > MAX_LOOP_SECONDS:
                raise DryRunError(line, f"the loop ran {MAX_LOOP_SECONDS:g} s of robot time")
            self._block(loop, env)

    def _condition(self, condition: Any, line: int, env: dict[str, Any]) -> bool:
        value = evaluate(condition, env, self, self.budget, line)
        if not isinstance(value, bool):
            raise DryRunError(line, f"a while condition must be a boolean, got {kind(value)}")
        return value

    def call(self, c: Call, env: dict[str, Any]) -> Any:
        args = [evaluate(a, env, self, self.budget, c.line) for a in c.args]
        kw = {k: evaluate(v, env, self, self.budget, c.line) for k, v in c.keywords}
        return _HANDLERS[c.name](self, c, args, kw)

    # one method per function of the subset (FUNCTIONS); checked by :func:`check` already
    def _movej(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        speed = kw.get("v", MOVEJ_SPEED * FIRST_RUN_SPEED) / (MOVEJ_SPEED * FIRST_RUN_SPEED)
        self._move(
            c, Command("move_joints", joints=tuple(args[0]), speed=speed, watch_held=self._held)
        )

    def _movel(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        pose = self.cell.arm.kinematics.from_base_values(tuple(args[0]))
        speed = kw.get("v", MOVEL_SPEED * FIRST_RUN_SPEED) / (MOVEL_SPEED * FIRST_RUN_SPEED)
        self._move(c, Command("move", pose=pose, linear=True, speed=speed, watch_held=self._held))

    def _move(self, c: Call, command: Command) -> None:
        res = run_to_completion(self.cell, command, STEP)
        if res.status != "ok":
            status = res.status if res.status in ("unreachable", "dropped") else "error"
            self._finish(status, f"line {c.line}: {c.name}: {res.message}")
        self.arrived.append(self.cell.arm.state().joints)

    def _grip(self, c: Call, close: bool, force: float) -> None:
        if not close:
            if self._held is not None:
                self._let_go_at = self.cell.arm.state().tcp.position
            run_to_completion(self.cell, Command("open"), STEP)
            self._held = None
            return
        res: CommandResult = run_to_completion(self.cell, Command("close", force=force), STEP)
        if res.held != self.intent.object:
            run_to_completion(self.cell, Command("open"), STEP)
            self._finish(
                "missed",
                f"line {c.line}: the gripper closed but is not holding the {self.intent.object}",
            )
        self._held = res.held
        self._grasped = True

    def _finish(self, status: str, message: str) -> None:
        raise _Finished(self._outcome(status, message))

    def _set_tcp(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        """The cell's TCP is fixed; :func:`check` made sure the program's is the same."""

    def _set_payload(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        """The simulated arm needs no payload; :func:`check` kept it within the rating."""

    def _set_tool_digital_out(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        self._grip(c, bool(args[1]), DO_GRIP_FORCE)

    def _set_digital_out(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        self._grip(c, bool(args[1]), DO_GRIP_FORCE)

    def _get_standard_digital_in(self, c: Call, args: list[Any], kw: dict[str, Any]) -> bool:
        return self.inputs

    def _rq_activate_and_wait(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        """The simulated gripper needs no activation."""

    def _rq_set_force(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        self._force = robotiq_newtons(args[0])

    def _rq_move_and_wait(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        self._grip(c, args[0] >= 128, self._force)

    def _sleep(self, c: Call, args: list[Any], kw: dict[str, Any]) -> None:
        self.cell.advance(check_sleep(args[0], c))


_HANDLERS: dict[str, Callable[[DryRun, Call, list[Any], dict[str, Any]], Any]] = {
    "movej": DryRun._movej,
    "movel": DryRun._movel,
    "set_tcp": DryRun._set_tcp,
    "set_payload": DryRun._set_payload,
    "set_tool_digital_out": DryRun._set_tool_digital_out,
    "set_digital_out": DryRun._set_digital_out,
    "get_standard_digital_in": DryRun._get_standard_digital_in,
    "rq_activate_and_wait": DryRun._rq_activate_and_wait,
    "rq_set_force": DryRun._rq_set_force,
    "rq_move_and_wait": DryRun._rq_move_and_wait,
    "sleep": DryRun._sleep,
}
assert set(_HANDLERS) == set(FUNCTIONS)
