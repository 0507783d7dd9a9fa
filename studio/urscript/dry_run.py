"""A parsed URScript program executed on a robot cell: the evidence that it does what was taught.

Two passes, so that nothing moves when something is wrong: :func:`check` walks the
whole program first (every function known to the subset, every ``movej`` target six
joints within the UR-10's limits, every ``movel`` target reachable, the TCP the cell's,
speeds within the limits) and names the line of the first problem; :func:`dry_run`
then executes it statement by statement through the seam's :class:`~studio.robot.Command`
s, and judges the end as an execution does (:func:`studio.execution.skill.judge`), against the
task the header comment names (``# object: OBJ -> DEST, …``).

What the dry run assumes of the cell: every digital output drives the gripper (high =
closed, at :data:`DO_GRIP_FORCE`), as the exporter wires it; ``rq_move_and_wait`` closes
for a position of 128 or more and opens below; a digital input reads :attr:`DryRun.inputs`
(default: high, the simulated person takes the object at once).
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from studio.execution.skill import Outcome, judge, outcome_in
from studio.robot import Cell, Command, CommandResult, Joints, run_to_completion
from studio.scene import Scene
from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.limits import (
    FIRST_RUN_SPEED,
    MAX_PAYLOAD,
    MOVEJ_ACCELERATION,
    MOVEJ_SPEED,
    MOVEL_ACCELERATION,
    MOVEL_SPEED,
)
from studio.ur10.model import TCP_OFFSET
from studio.urscript.emit import robotiq_newtons
from studio.urscript.parse import (
    Assign,
    Bool,
    Call,
    Expr,
    ListOf,
    Num,
    Op,
    Script,
    Statement,
    Str,
    Var,
    While,
)
from studio.urscript.segments import ProgramError, check_joint_limits

#: A digital-output gripper cannot be told a force: the dry run closes it with this.
DO_GRIP_FORCE = 40.0
#: Robot time after the program's last statement for the object to come to rest.
SETTLE = 0.5
MAX_LOOP_SECONDS = 600.0
STEP = 1 / 30


class DryRunError(ValueError):
    """A program the dry run refuses before anything moves; the message names the line."""

    def __init__(self, line: int, message: str) -> None:
        super().__init__(f"line {line}: {message}")
        self.line = line


@dataclass(frozen=True)
class Intent:
    """What the header says the program does: the scene it was computed in and the task."""

    scene_name: str
    scene_hash: str
    object: str
    destination: str


@dataclass(frozen=True)
class Signature:
    """A function of the subset: how many positional arguments, which keywords."""

    min_args: int
    max_args: int
    keywords: tuple[str, ...] = ()


FUNCTIONS: dict[str, Signature] = {
    "movej": Signature(1, 1, ("a", "v", "r")),
    "movel": Signature(1, 1, ("a", "v", "r")),
    "set_tcp": Signature(1, 1),
    "set_payload": Signature(1, 2),
    "set_tool_digital_out": Signature(2, 2),
    "set_digital_out": Signature(2, 2),
    "get_standard_digital_in": Signature(1, 1),
    "rq_activate_and_wait": Signature(0, 0),
    "rq_set_force": Signature(1, 1),
    "rq_move_and_wait": Signature(1, 1),
    "sleep": Signature(1, 1),
}


# ----- the header ------------------------------------------------------------------------

_SCENE = re.compile(r"(\S+) \((sha256:[0-9a-f]+)\)")
_OBJECT = re.compile(r"(\S+) -> (\S+)")


def intent_of(script: Script) -> Intent:
    """The scene and task named in the exporter's header comments."""
    scene = _header_match(script, "scene", _SCENE, "# scene: NAME (sha256:…)")
    obj = _header_match(script, "object", _OBJECT, "# object: OBJECT -> DESTINATION, …")
    return Intent(scene.group(1), scene.group(2), obj.group(1), obj.group(2).rstrip(","))


def _header_match(script: Script, key: str, pattern: re.Pattern[str], shape: str) -> re.Match[str]:
    value, line = script.header.get(key, ("", 1))
    m = pattern.match(value)
    if m is None:
        raise DryRunError(
            line, f"no '{shape}' header comment: the dry run judges the program by it"
        )
    return m


# ----- the static pass -------------------------------------------------------------------


def check(script: Script, kin: UR10Kinematics) -> None:
    """Every statement of the program checked before anything moves (see the module doc)."""
    for call in _calls(script.body):
        sig = FUNCTIONS.get(call.name)
        if sig is None:
            known = ", ".join(sorted(FUNCTIONS))
            raise DryRunError(
                call.line, f"unknown function '{call.name}' (the exported subset has {known})"
            )
        if not sig.min_args <= len(call.args) <= sig.max_args:
            want = (
                str(sig.min_args)
                if sig.min_args == sig.max_args
                else f"{sig.min_args}-{sig.max_args}"
            )
            raise DryRunError(
                call.line, f"{call.name} takes {want} argument(s), got {len(call.args)}"
            )
        for name, _ in call.keywords:
            if name not in sig.keywords:
                raise DryRunError(call.line, f"{call.name} has no argument '{name}'")
        _CHECKS.get(call.name, _no_check)(call, kin)


def _calls(body: tuple[Statement, ...]) -> list[Call]:
    """Every call in the program, nested ones (in conditions, arguments) included, in order."""
    out: list[Call] = []

    def visit(node: Any) -> None:
        if isinstance(node, Call):
            out.append(node)
            for a in (*node.args, *(v for _, v in node.keywords)):
                visit(a)
        elif isinstance(node, While):
            visit(node.condition)
            for s in node.body:
                visit(s)
        elif isinstance(node, Op):
            for o in node.operands:
                visit(o)
        elif isinstance(node, ListOf):
            for i in node.items:
                visit(i)
        elif isinstance(node, Assign):
            visit(node.value)

    for s in body:
        visit(s)
    return out


def constant(expr: Expr, line: int) -> Any:
    """The value of an expression of literals; :class:`DryRunError` if it needs a variable."""
    return evaluate(expr, {}, None, line)


def _numbers(call: Call, n: int, what: str, pose: bool) -> tuple[float, ...]:
    value = constant(call.args[0], call.line)
    if not (isinstance(value, list) and isinstance(value, _Pose) == pose and len(value) == n):
        shape = "p[x, y, z, rx, ry, rz]" if pose else f"a list of {n} numbers"
        raise DryRunError(call.line, f"{call.name} needs {what} as {shape}")
    if not all(isinstance(v, float) and math.isfinite(v) for v in value):
        raise DryRunError(call.line, f"{call.name}: every value of {what} must be a number")
    return tuple(value)


def _speed(call: Call, limit_v: float, limit_a: float, unit: str) -> None:
    for name, expr in call.keywords:
        v = constant(expr, call.line)
        if name == "r" and v != 0:
            raise DryRunError(call.line, f"{call.name}: r={v:g}: the subset never blends (r = 0)")
        limit = limit_v if name == "v" else limit_a
        if name in ("v", "a") and not (isinstance(v, float) and 0 < v <= limit):
            raise DryRunError(
                call.line,
                f"{call.name}: {name}={v} is outside (0, {limit:g}] {unit}{'' if name == 'v' else '/s'}",
            )


def _check_movej(call: Call, kin: UR10Kinematics) -> None:
    q = _numbers(call, 6, "the six joint angles", pose=False)
    try:
        check_joint_limits(q, "movej")
    except ProgramError as exc:
        raise DryRunError(call.line, str(exc)) from None
    _speed(call, MOVEJ_SPEED, MOVEJ_ACCELERATION, "rad/s")


def _check_movel(call: Call, kin: UR10Kinematics) -> None:
    values = _numbers(call, 6, "the TCP pose", pose=True)
    ik = kin.ik(kin.from_base_values(values))
    if not ik.ok:
        xyz = ", ".join(f"{v:.3f}" for v in values[:3])
        raise DryRunError(call.line, f"movel target p[{xyz}, …] cannot be reached: {ik.reason}")
    _speed(call, MOVEL_SPEED, MOVEL_ACCELERATION, "m/s")


def _check_tcp(call: Call, kin: UR10Kinematics) -> None:
    values = _numbers(call, 6, "the TCP offset", pose=True)
    if max(abs(a - b) for a, b in zip(values, (0, 0, TCP_OFFSET, 0, 0, 0), strict=True)) > 1e-9:
        raise DryRunError(
            call.line,
            f"set_tcp: the cell's TCP is p[0, 0, {TCP_OFFSET:g}, 0, 0, 0] (12 cm from the flange)",
        )


def _check_payload(call: Call, kin: UR10Kinematics) -> None:
    mass = constant(call.args[0], call.line)
    if not (isinstance(mass, float) and 0 <= mass <= MAX_PAYLOAD):
        raise DryRunError(
            call.line, f"set_payload: {mass} kg is outside the UR-10's 0-{MAX_PAYLOAD:g} kg"
        )


def _check_range(lo: int, hi: int) -> Callable[[Call, UR10Kinematics], None]:
    def check_arg(call: Call, kin: UR10Kinematics) -> None:
        v = constant(call.args[0], call.line)
        if not (isinstance(v, float) and v.is_integer() and lo <= v <= hi):
            raise DryRunError(call.line, f"{call.name}: {v} is not an integer in {lo}-{hi}")

    return check_arg


def _no_check(call: Call, kin: UR10Kinematics) -> None:
    """Checked when it runs (its arguments may name the program's own variables)."""


_CHECKS: dict[str, Callable[[Call, UR10Kinematics], None]] = {
    "movej": _check_movej,
    "movel": _check_movel,
    "set_tcp": _check_tcp,
    "set_payload": _check_payload,
    "rq_set_force": _check_range(0, 255),
    "rq_move_and_wait": _check_range(0, 255),
    "set_tool_digital_out": _check_range(0, 1),
    "set_digital_out": _check_range(0, 7),
    "get_standard_digital_in": _check_range(0, 7),
}


# ----- evaluating ------------------------------------------------------------------------


class _Pose(list[Any]):
    """A URScript pose value, told apart from a plain list."""


_BINARY: dict[str, Callable[[Any, Any], Any]] = {
    "+": lambda a, b: a + b,
    "-": lambda a, b: a - b,
    "*": lambda a, b: a * b,
    "/": lambda a, b: a / b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
    "==": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
}


def evaluate(expr: Expr, env: dict[str, Any], run: DryRun | None, line: int) -> Any:
    """An expression's value; calls inside it go to ``run`` (None: constants only)."""
    match expr:
        case Num(value) | Bool(value) | Str(value):
            return value
        case Var(name, var_line, _):
            if name not in env:
                raise DryRunError(var_line, f"'{name}' is not assigned before it is used")
            return env[name]
        case ListOf(items, pose):
            values = [evaluate(i, env, run, line) for i in items]
            return _Pose(values) if pose else values
        case Op("neg", (operand,)):
            return -evaluate(operand, env, run, line)
        case Op("not", (operand,)):
            return not evaluate(operand, env, run, line)
        case Op("and", operands):
            return all(evaluate(o, env, run, line) for o in operands)
        case Op("or", operands):
            return any(evaluate(o, env, run, line) for o in operands)
        case Op(op, (left, right)):
            return _BINARY[op](evaluate(left, env, run, line), evaluate(right, env, run, line))
        case Call():
            if run is None:
                raise DryRunError(expr.line, f"{expr.name}(…) where the subset needs a literal")
            return run.call(expr, env)
    raise DryRunError(line, f"cannot evaluate {expr!r}")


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
    _force: float = field(default_factory=lambda: robotiq_newtons(0))
    _held: str | None = None

    def __post_init__(self) -> None:
        self.intent = intent_of(self.script)
        kin = self.cell.arm.kinematics
        check(self.script, kin)
        for twin in (self.intent.object, self.intent.destination):
            if twin != "person" and not self.scene.has(twin):
                line = self.script.header["object"][1]
                raise DryRunError(line, f"scene '{self.scene.name}' has no twin '{twin}'")

    def run(self) -> Outcome:
        t0, wall0 = self.cell.arm.state().time, time.perf_counter()
        try:
            self._block(self.script.body, {})
            self.cell.advance(SETTLE)
            outcome = judge(
                self.cell.world, self.scene, self.intent.object, self.intent.destination
            )
        except _Finished as stop:
            outcome = stop.outcome
        outcome.sim_seconds = self.cell.arm.state().time - t0
        outcome.wall_seconds = time.perf_counter() - wall0
        return outcome

    def _block(self, body: tuple[Statement, ...], env: dict[str, Any]) -> None:
        for s in body:
            match s:
                case Call():
                    self.call(s, env)
                case While(condition, loop, line):
                    started = self.cell.arm.state().time
                    while evaluate(condition, env, self, line):
                        if self.cell.arm.state().time - started > MAX_LOOP_SECONDS:
                            raise DryRunError(
                                line, f"the loop ran {MAX_LOOP_SECONDS:g} s of robot time"
                            )
                        self._block(loop, env)
                case _:
                    env[s.name] = evaluate(s.value, env, self, s.line)

    def call(self, c: Call, env: dict[str, Any]) -> Any:
        args = [evaluate(a, env, self, c.line) for a in c.args]
        kw = {k: evaluate(v, env, self, c.line) for k, v in c.keywords}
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

    def _finish(self, status: str, message: str) -> None:
        i = self.intent
        raise _Finished(
            outcome_in(self.cell.world, self.scene, i.object, i.destination, status, message)
        )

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
        seconds = float(args[0])
        if not 0 <= seconds <= 60:
            raise DryRunError(c.line, f"sleep({seconds:g}): 0-60 s")
        self.cell.advance(seconds)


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
