"""The whole of a parsed program checked before anything moves: the dry run's first pass.

Everything that can be known without running is checked here, so a bad statement at
the end of a program is refused before the first ``movej`` (not after the pick-and-place
has already moved): every function known to the subset with the right arguments; every
``movej`` target six joints within the UR-10's limits, every ``movel`` target reachable,
the TCP the cell's, speeds and accelerations within the limits, ``r`` = 0; ``sleep`` and
the I/O numbers in range; every variable assigned before it is used; every operator
given the types it takes (numbers for arithmetic, booleans for logic), the types of
variables inferred from all their assignments; every constant sub-expression evaluated
(``1/0`` is refused here). Errors are :class:`~studio.urscript.evaluate.DryRunError`,
one line naming line and column.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.limits import (
    MAX_PAYLOAD,
    MOVEJ_ACCELERATION,
    MOVEJ_SPEED,
    MOVEL_ACCELERATION,
    MOVEL_SPEED,
)
from studio.ur10.model import TCP_OFFSET
from studio.urscript.evaluate import Budget, DryRunError, Pose, evaluate, kind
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

#: The longest ``sleep`` the subset allows (seconds).
MAX_SLEEP = 60.0


@dataclass(frozen=True)
class Intent:
    """What the header says the program does: the scene it was computed in and the task."""

    scene_name: str
    scene_hash: str
    object: str
    destination: str


@dataclass(frozen=True)
class Signature:
    """A function of the subset: how many positional arguments, which keywords, what it returns."""

    min_args: int
    max_args: int
    keywords: tuple[str, ...] = ()
    returns: str = "none"


FUNCTIONS: dict[str, Signature] = {
    "movej": Signature(1, 1, ("a", "v", "r")),
    "movel": Signature(1, 1, ("a", "v", "r")),
    "set_tcp": Signature(1, 1),
    "set_payload": Signature(1, 2),
    "set_tool_digital_out": Signature(2, 2),
    "set_digital_out": Signature(2, 2),
    "get_standard_digital_in": Signature(1, 1, returns="bool"),
    "rq_activate_and_wait": Signature(0, 0),
    "rq_set_force": Signature(1, 1),
    "rq_move_and_wait": Signature(1, 1),
    "sleep": Signature(1, 1),
}


# ----- the header ------------------------------------------------------------------------

_SCENE = re.compile(r"(.+?) \((sha256:[0-9a-f]{64})\)")
_OBJECT = re.compile(r"([A-Za-z0-9_\-]+) -> ([A-Za-z0-9_\-]+),.*")


def intent_of(script: Script) -> Intent:
    """The scene and task named in the exporter's header comments (a scene's name may
    hold spaces; twin ids never do)."""
    scene = _header_match(script, "scene", _SCENE, "# scene: NAME (sha256:…)")
    obj = _header_match(script, "object", _OBJECT, "# object: OBJECT -> DESTINATION, …")
    return Intent(scene.group(1), scene.group(2), obj.group(1), obj.group(2))


def _header_match(script: Script, key: str, pattern: re.Pattern[str], shape: str) -> re.Match[str]:
    value, line = script.header.get(key, ("", 1))
    m = pattern.fullmatch(value)
    if m is None:
        raise DryRunError(
            line, f"no '{shape}' header comment: the dry run judges the program by it"
        )
    return m


# ----- the static pass -------------------------------------------------------------------


def check(script: Script, kin: UR10Kinematics) -> None:
    """Every statement of the program checked before anything moves (see the module doc)."""
    for call in _calls(script.body):
        _check_signature(call)
        _CHECKS.get(call.name, _no_check)(call, kin)
    _check_assigned(script.body, set())
    types = infer_types(script.body)
    for expr, line in _expressions(script.body):
        expr_types(expr, types, line, strict=True)
        _fold_constants(expr, line)
    for loop in (n for n in _walk(script.body) if isinstance(n, While)):
        got = expr_types(loop.condition, types, loop.line) - _BOOL
        if got:
            what = _NAMES[sorted(got)[0]]
            raise DryRunError(loop.line, f"a while condition must be a boolean, got {what}")


def _check_signature(call: Call) -> None:
    sig = FUNCTIONS.get(call.name)
    if sig is None:
        known = ", ".join(sorted(FUNCTIONS))
        raise DryRunError(
            call.line,
            f"unknown function '{call.name}' (the exported subset has {known})",
            call.column,
        )
    if not sig.min_args <= len(call.args) <= sig.max_args:
        want = (
            str(sig.min_args) if sig.min_args == sig.max_args else f"{sig.min_args}-{sig.max_args}"
        )
        raise DryRunError(
            call.line, f"{call.name} takes {want} argument(s), got {len(call.args)}", call.column
        )
    for name, _ in call.keywords:
        if name not in sig.keywords:
            raise DryRunError(call.line, f"{call.name} has no argument '{name}'", call.column)


def _children(node: Any) -> tuple[Any, ...]:
    """The sub-nodes of a statement or expression, in program order."""
    if isinstance(node, Call):
        return (*node.args, *(v for _, v in node.keywords))
    if isinstance(node, While):
        return (node.condition, *node.body)
    if isinstance(node, Op):
        return node.operands
    if isinstance(node, ListOf):
        return node.items
    if isinstance(node, Assign):
        return (node.value,)
    return ()


def _walk(body: tuple[Any, ...]) -> Iterator[Any]:
    """Every node of the program in order, without recursion (depth-first, pre-order)."""
    stack: list[Any] = list(reversed(body))
    while stack:
        node = stack.pop()
        yield node
        stack.extend(reversed(_children(node)))


def _calls(body: tuple[Statement, ...]) -> list[Call]:
    """Every call in the program, nested ones (in conditions, arguments) included, in order."""
    return [n for n in _walk(body) if isinstance(n, Call)]


def _expressions(body: tuple[Statement, ...]) -> Iterator[tuple[Expr, int]]:
    """Every statement-level expression with its statement's line."""
    for node in _walk(body):
        if isinstance(node, Assign):
            yield node.value, node.line
        elif isinstance(node, While):
            yield node.condition, node.line
        elif isinstance(node, Call):
            for a in _children(node):
                yield a, node.line


def _check_assigned(body: tuple[Statement, ...], assigned: set[str]) -> None:
    """Every variable assigned on every path before it is read (a loop may run no times)."""
    for s in body:
        if isinstance(s, While):
            _check_vars(s.condition, assigned)
            _check_assigned(s.body, set(assigned))
            continue
        _check_vars(s.value if isinstance(s, Assign) else s, assigned)
        if isinstance(s, Assign):
            assigned.add(s.name)


def _check_vars(expr: Any, assigned: set[str]) -> None:
    for node in _walk((expr,)):
        if isinstance(node, Var) and node.name not in assigned:
            raise DryRunError(
                node.line, f"'{node.name}' is not assigned before it is used", node.column
            )


# ----- types ------------------------------------------------------------------------------

Types = frozenset[str]
_NUMBER, _BOOL = frozenset({"number"}), frozenset({"bool"})
_NAMES = {"number": "a number", "bool": "a boolean", "string": "a string", "list": "a list"}
_NAMES |= {"pose": "a pose", "none": "nothing (a call that returns no value)"}


def infer_types(body: tuple[Statement, ...]) -> dict[str, Types]:
    """Each variable's possible types: the union over all its assignments, to a fixed point."""
    types: dict[str, Types] = {}
    assigns = [n for n in _walk(body) if isinstance(n, Assign)]
    for _ in range(len(assigns) + 1):
        before = dict(types)
        for a in assigns:
            types[a.name] = types.get(a.name, frozenset()) | expr_types(a.value, types, a.line)
        if types == before:
            break
    return types


def expr_types(expr: Expr, env: dict[str, Types], line: int, strict: bool = False) -> Types:
    """What ``expr`` may evaluate to; with ``strict``, a :class:`DryRunError` for an operator
    given a type it does not take."""
    match expr:
        case Num():
            return _NUMBER
        case Bool():
            return _BOOL
        case Str():
            return frozenset({"string"})
        case Var(name):
            return env.get(name, frozenset())
        case ListOf(items, pose):
            for i in items:
                expr_types(i, env, line, strict)
            return frozenset({"pose" if pose else "list"})
        case Call(name):
            for a in _children(expr):
                expr_types(a, env, line, strict)
            sig = FUNCTIONS.get(name)
            return frozenset({sig.returns if sig else "none"})
        case Op():
            return _op_types(expr, env, line, strict)
    return frozenset()


def _op_types(op: Op, env: dict[str, Types], line: int, strict: bool) -> Types:
    operands = [expr_types(o, env, line, strict) for o in op.operands]
    if op.op in ("==", "!="):
        return _BOOL
    takes = _BOOL if op.op in ("not", "and", "or") else _NUMBER
    for t in operands:
        if strict and not t <= takes:
            other = sorted(t - takes)[0]
            word = "-" if op.op == "neg" else op.op
            need = "a boolean" if takes == _BOOL else "numbers"
            raise DryRunError(
                op.line or line, f"'{word}' needs {need}, got {_NAMES[other]}", op.column
            )
    return _NUMBER if op.op in ("+", "-", "*", "/", "neg") else _BOOL


def _constant_expr(expr: Expr) -> bool:
    return not any(isinstance(n, Var | Call) for n in _walk((expr,)))


def _fold_constants(expr: Expr, line: int) -> None:
    """Evaluate every largest constant sub-expression: its errors (``1/0``) come now."""
    stack: list[Any] = [expr]
    while stack:
        node = stack.pop()
        if _constant_expr(node):
            evaluate(node, {}, None, Budget(), line)
        else:
            stack.extend(_children(node))


# ----- each function's own arguments -----------------------------------------------------


def constant(expr: Expr, call: Call) -> Any:
    """The value of an expression of literals; :class:`DryRunError` if it needs a variable."""
    if not _constant_expr(expr):
        raise DryRunError(
            call.line, f"{call.name} needs literal values here, not variables or calls", call.column
        )
    return evaluate(expr, {}, None, Budget(), call.line)


def _numbers(call: Call, n: int, what: str, pose: bool, index: int = 0) -> tuple[float, ...]:
    value = constant(call.args[index], call)
    if not (isinstance(value, list) and isinstance(value, Pose) == pose and len(value) == n):
        shape = "p[x, y, z, rx, ry, rz]" if pose else f"a list of {n} numbers"
        raise DryRunError(call.line, f"{call.name} needs {what} as {shape}", call.column)
    if not all(isinstance(v, float) and not isinstance(v, bool) for v in value):
        raise DryRunError(
            call.line, f"{call.name}: every value of {what} must be a number", call.column
        )
    return tuple(value)


def _speed(call: Call, limit_v: float, limit_a: float, unit: str) -> None:
    for name, expr in call.keywords:
        v = constant(expr, call)
        if isinstance(v, bool) or not isinstance(v, float):
            raise DryRunError(
                call.line, f"{call.name}: {name} must be a number, got {kind(v)}", call.column
            )
        if name == "r" and v != 0:
            raise DryRunError(
                call.line, f"{call.name}: r={v:g}: the subset never blends (r = 0)", call.column
            )
        limit = limit_v if name == "v" else limit_a
        if name in ("v", "a") and not 0 < v <= limit:
            per = "" if name == "v" else "/s"
            raise DryRunError(
                call.line,
                f"{call.name}: {name}={v:g} is outside (0, {limit:g}] {unit}{per}",
                call.column,
            )


def _check_movej(call: Call, kin: UR10Kinematics) -> None:
    q = _numbers(call, 6, "the six joint angles", pose=False)
    try:
        check_joint_limits(q, "movej")
    except ProgramError as exc:
        raise DryRunError(call.line, str(exc), call.column) from None
    _speed(call, MOVEJ_SPEED, MOVEJ_ACCELERATION, "rad/s")


def _check_movel(call: Call, kin: UR10Kinematics) -> None:
    values = _numbers(call, 6, "the TCP pose", pose=True)
    ik = kin.ik(kin.from_base_values(values))
    if not ik.ok:
        xyz = ", ".join(f"{v:.3f}" for v in values[:3])
        raise DryRunError(
            call.line, f"movel target p[{xyz}, …] cannot be reached: {ik.reason}", call.column
        )
    _speed(call, MOVEL_SPEED, MOVEL_ACCELERATION, "m/s")


def _check_tcp(call: Call, kin: UR10Kinematics) -> None:
    values = _numbers(call, 6, "the TCP offset", pose=True)
    if max(abs(a - b) for a, b in zip(values, (0, 0, TCP_OFFSET, 0, 0, 0), strict=True)) > 1e-9:
        raise DryRunError(
            call.line,
            f"set_tcp: the cell's TCP is p[0, 0, {TCP_OFFSET:g}, 0, 0, 0] (12 cm from the flange)",
            call.column,
        )


def _check_payload(call: Call, kin: UR10Kinematics) -> None:
    mass = constant(call.args[0], call)
    if isinstance(mass, bool) or not (isinstance(mass, float) and 0 <= mass <= MAX_PAYLOAD):
        raise DryRunError(
            call.line,
            f"set_payload: {_show(mass)} kg is outside the UR-10's 0-{MAX_PAYLOAD:g} kg",
            call.column,
        )
    if len(call.args) == 2:
        _numbers(call, 3, "the centre of gravity", pose=False, index=1)


def _check_range(lo: int, hi: int) -> Callable[[Call, UR10Kinematics], None]:
    def check_arg(call: Call, kin: UR10Kinematics) -> None:
        v = constant(call.args[0], call)
        if isinstance(v, bool) or not (isinstance(v, float) and v.is_integer() and lo <= v <= hi):
            raise DryRunError(
                call.line, f"{call.name}: {_show(v)} is not an integer in {lo}-{hi}", call.column
            )
        if len(call.args) == 2 and not isinstance(constant(call.args[1], call), bool):
            raise DryRunError(
                call.line, f"{call.name}: the level must be True or False", call.column
            )

    return check_arg


def _check_sleep(call: Call, kin: UR10Kinematics) -> None:
    """A literal duration is checked now; one computed from variables must be a number
    (the types say so) and is range-checked when it runs."""
    if not _constant_expr(call.args[0]):
        return
    v = constant(call.args[0], call)
    check_sleep(v, call)


def check_sleep(v: Any, call: Call) -> float:
    """``sleep``'s argument: a number of seconds in 0-:data:`MAX_SLEEP`."""
    if isinstance(v, bool) or not isinstance(v, float) or not 0 <= v <= MAX_SLEEP:
        raise DryRunError(
            call.line, f"sleep({_show(v)}): a number of seconds in 0-{MAX_SLEEP:g}", call.column
        )
    return v


def _show(v: Any) -> str:
    """A value in a message: numbers as numbers, anything else as its kind."""
    if isinstance(v, float) and not isinstance(v, bool) and math.isfinite(v):
        return f"{v:g}"
    return kind(v)


def _no_check(call: Call, kin: UR10Kinematics) -> None:
    """Nothing beyond its signature (no arguments, or checked by the types)."""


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
    "sleep": _check_sleep,
}
