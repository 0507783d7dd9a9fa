"""The values of the URScript subset's expressions, with typed operators and a budget.

Every operator takes only what URScript gives it a meaning for here (numbers for
arithmetic and ordering, booleans for ``not``/``and``/``or``), so nothing a crafted
program writes reaches a Python operator it could abuse: ``"a" * 3`` or a list added
to itself is an error, not a string or a list that grows; ``1/0`` and a result that
is not a finite number are errors too. Values are only ever as big as the literals
in the program text (which is bounded, :data:`studio.urscript.parse.MAX_SCRIPT_BYTES`).

:class:`Budget` counts interpreter steps (an expression node, a statement): a loop
whose body takes no robot time (``while True: x = 1 end``) ends in one line instead of
running forever. Every error is a :class:`DryRunError` naming line and column.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol

from studio.urscript.parse import Bool, Call, Expr, ListOf, Num, Op, Str, Var

#: Interpreter steps one program may take (the exporter's own, a hand-over waiting 600 s
#: at a 0.1 s poll included, take under 20,000).
MAX_STEPS = 200_000


class DryRunError(ValueError):
    """A program the dry run refuses; the message is one line naming line (and column)."""

    def __init__(self, line: int, message: str, column: int = 0) -> None:
        where = f"line {line}, column {column}" if column else f"line {line}"
        super().__init__(f"{where}: {message}")
        self.line = line
        self.column = column


class Pose(list[Any]):
    """A URScript pose value, told apart from a plain list."""


@dataclass
class Budget:
    """Interpreter steps left; :meth:`spend` raises once they run out."""

    left: int = MAX_STEPS

    def spend(self, line: int, column: int = 0) -> None:
        self.left -= 1
        if self.left < 0:
            raise DryRunError(
                line,
                f"the program took more than {MAX_STEPS} interpreter steps "
                "(a loop that never ends?)",
                column,
            )


class Caller(Protocol):
    """What runs a call found inside an expression (the dry run)."""

    def call(self, c: Call, env: dict[str, Any]) -> Any: ...


def kind(value: Any) -> str:
    """The subset's name for a value's type, for messages."""
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, float):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, Pose):
        return "a pose"
    if isinstance(value, list):
        return "a list"
    return "nothing (a call that returns no value)"


def _number(value: Any, what: str, op: Op) -> float:
    if isinstance(value, bool) or not isinstance(value, float):
        raise DryRunError(op.line, f"{what} needs numbers, got {kind(value)}", op.column)
    return value


def _truth(value: Any, what: str, line: int, column: int) -> bool:
    if not isinstance(value, bool):
        raise DryRunError(line, f"{what} needs a boolean, got {kind(value)}", column)
    return value


def _finite(value: float, op: Op) -> float:
    if not math.isfinite(value):
        raise DryRunError(op.line, f"'{op.op}' gives {value}, not a finite number", op.column)
    return value


def _divide(a: float, b: float, op: Op) -> float:
    if b == 0:
        raise DryRunError(op.line, "division by zero", op.column)
    return a / b


_ARITHMETIC: dict[str, Callable[[float, float, Op], float]] = {
    "+": lambda a, b, op: a + b,
    "-": lambda a, b, op: a - b,
    "*": lambda a, b, op: a * b,
    "/": _divide,
}
_ORDER: dict[str, Callable[[float, float], bool]] = {
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}


def _binary(op: Op, left: Any, right: Any) -> Any:
    if op.op in ("==", "!="):
        if kind(left) != kind(right):
            raise DryRunError(
                op.line, f"'{op.op}' compares {kind(left)} with {kind(right)}", op.column
            )
        return (left == right) == (op.op == "==")
    a, b = _number(left, f"'{op.op}'", op), _number(right, f"'{op.op}'", op)
    if op.op in _ORDER:
        return _ORDER[op.op](a, b)
    return _finite(_ARITHMETIC[op.op](a, b, op), op)


def evaluate(expr: Expr, env: dict[str, Any], run: Caller | None, budget: Budget, line: int) -> Any:
    """An expression's value; calls inside it go to ``run`` (None: constants only).

    Recursion is bounded by the parser (:data:`studio.urscript.parse.MAX_DEPTH`)."""
    budget.spend(line)
    match expr:
        case Num(value):
            if not math.isfinite(value):
                raise DryRunError(line, f"{value} is not a finite number")
            return value
        case Bool(value) | Str(value):
            return value
        case Var(name, var_line, column):
            if name not in env:
                raise DryRunError(var_line, f"'{name}' is not assigned before it is used", column)
            return env[name]
        case ListOf(items, pose):
            values = [evaluate(i, env, run, budget, line) for i in items]
            return Pose(values) if pose else values
        case Op("neg", (operand,)):
            return -_number(evaluate(operand, env, run, budget, line), "'-'", expr)
        case Op("not", (operand,)):
            value = evaluate(operand, env, run, budget, line)
            return not _truth(value, "'not'", expr.line, expr.column)
        case Op("and" | "or" as word, operands):
            return _logic(word, operands, env, run, budget, line, expr)
        case Op(_, (left, right)):
            a = evaluate(left, env, run, budget, line)
            return _binary(expr, a, evaluate(right, env, run, budget, line))
        case Call():
            if run is None:
                raise DryRunError(
                    expr.line, f"{expr.name}(…) where the subset needs a literal", expr.column
                )
            return run.call(expr, env)
    raise DryRunError(line, f"cannot evaluate {type(expr).__name__}")


def _logic(
    word: str,
    operands: tuple[Expr, ...],
    env: dict[str, Any],
    run: Caller | None,
    budget: Budget,
    line: int,
    op: Op,
) -> bool:
    """``and``/``or``, short-circuiting as URScript does, booleans only."""
    for o in operands:
        value = _truth(evaluate(o, env, run, budget, line), f"'{word}'", op.line, op.column)
        if value == (word == "or"):
            return value
    return word == "and"
