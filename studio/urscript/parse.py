"""The URScript subset that ``studio export --urscript`` writes, read back into a typed tree.

A real grammar (``grammar.lark``, LALR with lark) so that a hand-edited program is either
understood exactly or refused with the line and column of the first thing that is not in
the subset. The header comments the exporter writes (``# scene: …``, ``# object: …``)
are collected as well: they say which scene the program was computed in and what the
task was, so a dry run can judge it. This checks the subset we emit, not URScript at large.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import lark
from lark import Token, Transformer, v_args

GRAMMAR = Path(__file__).with_name("grammar.lark")
#: The largest program read (bytes of UTF-8): the exporter's are a few kilobytes; lark
#: needs about 30 s for a megabyte on a loaded 2-core machine.
MAX_SCRIPT_BYTES = 1_000_000
#: The deepest expression: nesting, chains of unary operators and the terms of one sum
#: each count one level (the exporter's own are 3 deep). Evaluating and checking recurse.
MAX_DEPTH = 100


class ScriptSyntaxError(ValueError):
    """A program outside the subset; the message starts with ``line N, column C:``."""

    def __init__(self, line: int, column: int, message: str) -> None:
        super().__init__(f"line {line}, column {column}: {message}")
        self.line = line
        self.column = column


# ----- the tree -----------------------------------------------------------------------


@dataclass(frozen=True)
class Num:
    value: float


@dataclass(frozen=True)
class Bool:
    value: bool


@dataclass(frozen=True)
class Str:
    value: str


@dataclass(frozen=True)
class Var:
    name: str
    line: int
    column: int


@dataclass(frozen=True)
class ListOf:
    """``[a, b, …]``; ``pose`` for URScript's ``p[x, y, z, rx, ry, rz]``."""

    items: tuple[Expr, ...]
    pose: bool = False


@dataclass(frozen=True)
class Op:
    """An operator: ``neg``, ``not``, ``and``, ``or``, ``+``, ``-``, ``*``, ``/`` or a comparison."""

    op: str
    operands: tuple[Expr, ...]
    line: int = 0
    column: int = 0


@dataclass(frozen=True)
class Call:
    name: str
    args: tuple[Expr, ...]
    keywords: tuple[tuple[str, Expr], ...]
    line: int
    column: int


Expr = Num | Bool | Str | Var | ListOf | Op | Call


@dataclass(frozen=True)
class Assign:
    name: str
    value: Expr
    line: int


@dataclass(frozen=True)
class While:
    condition: Expr
    body: tuple[Statement, ...]
    line: int


Statement = Call | Assign | While


@dataclass(frozen=True)
class Script:
    """A parsed program: its function's body, and the header comments as key -> (value, line)."""

    name: str
    body: tuple[Statement, ...]
    header: dict[str, tuple[str, int]]


# ----- parsing --------------------------------------------------------------------------


@cache
def _parser() -> lark.Lark:
    return lark.Lark(GRAMMAR.read_text(encoding="utf-8"), parser="lalr", propagate_positions=True)


HEADER_LINE = re.compile(r"#\s*([a-z]+):\s*(.*?)\s*$")


def parse_script(text: str) -> Script:
    """The program's tree; :class:`ScriptSyntaxError` naming line and column otherwise
    (also for a program over :data:`MAX_SCRIPT_BYTES` or an expression over :data:`MAX_DEPTH`)."""
    size = len(text.encode("utf-8", "surrogatepass"))
    if size > MAX_SCRIPT_BYTES:
        raise ScriptSyntaxError(
            1, 1, f"the program is {size} bytes, more than the {MAX_SCRIPT_BYTES} read"
        )
    try:
        tree = _parser().parse(text)
    except lark.UnexpectedEOF as exc:
        last = text.rstrip().count("\n") + 1
        raise ScriptSyntaxError(
            last, 1, f"the program ends early; expected {_expected(exc.expected)}"
        ) from None
    except lark.UnexpectedToken as exc:
        got = "the end of a line" if exc.token.type == "_NL" else repr(str(exc.token))
        if exc.token.type == "$END":
            last = text.rstrip().count("\n") + 1
            raise ScriptSyntaxError(
                last,
                1,
                f"the program ends early (a missing 'end'?); expected {_expected(exc.expected)}",
            ) from None
        raise ScriptSyntaxError(
            exc.line, exc.column, f"unexpected {got}; expected {_expected(exc.expected)}"
        ) from None
    except lark.UnexpectedCharacters as exc:
        raise ScriptSyntaxError(
            exc.line, exc.column, f"unexpected character {exc.char!r}"
        ) from None
    _check_depth(tree)
    name, body, main = _ToTree().transform(tree)
    if main.name != name:
        raise ScriptSyntaxError(
            main.line, main.column, f"the program defines '{name}' but calls '{main.name}'"
        )
    if main.args or main.keywords:
        raise ScriptSyntaxError(main.line, main.column, f"'{name}' takes no arguments")
    return Script(name, body, _header(text))


def _check_depth(tree: lark.Tree[Token]) -> None:
    """:class:`ScriptSyntaxError` at the first expression deeper than :data:`MAX_DEPTH`,
    measured without recursion (lark's tree is flat for a sum; its value nests)."""
    stack: list[tuple[lark.Tree[Token], int]] = [(tree, 0)]
    while stack:
        node, depth = stack.pop()
        chained = len(node.children) // 2 if node.data in ("sum", "product") else 0
        here = depth + 1 + chained
        if here > MAX_DEPTH:
            line = getattr(node.meta, "line", 1)
            column = getattr(node.meta, "column", 1)
            raise ScriptSyntaxError(
                line, column, f"an expression nested more than {MAX_DEPTH} deep"
            )
        stack.extend((c, here) for c in node.children if isinstance(c, lark.Tree))


def _header(text: str) -> dict[str, tuple[str, int]]:
    """``# key: value`` comment lines before the ``def``: what the exporter wrote there."""
    out: dict[str, tuple[str, int]] = {}
    for n, line in enumerate(text.splitlines(), start=1):
        if line.startswith("def "):
            break
        m = HEADER_LINE.match(line)
        if m:
            out.setdefault(m.group(1), (m.group(2), n))
    return out


_TOKEN_WORDS = {
    "_NL": "a new line",
    "NAME": "a name",
    "NUMBER": "a number",
    "LPAR": "'('",
    "RPAR": "')'",
    "LSQB": "'['",
    "RSQB": "']'",
    "COMMA": "','",
    "COLON": "':'",
    "EQUAL": "'='",
    "END": "'end'",
    "DEF": "'def'",
    "WHILE": "'while'",
    "_POSE_OPEN": "'p['",
    "MINUS": "'-'",
    "ADD_OP": "'+' or '-'",
    "MUL_OP": "'*' or '/'",
    "COMPARE": "a comparison",
    "STRING": "a string",
    "TRUE": "True",
    "FALSE": "False",
    "NOT": "not",
    "AND": "and",
    "OR": "or",
}


def _expected(names: Any) -> str:
    words = sorted({_TOKEN_WORDS.get(n, n.lower()) for n in names})
    return " or ".join(words[:6]) + (" …" if len(words) > 6 else "")


@v_args(inline=True)
class _ToTree(Transformer[Token, Any]):
    """lark's parse tree into the frozen dataclasses above (line numbers kept)."""

    def start(self, program: Any) -> Any:
        return program

    def program(self, name: Token, body: tuple[Statement, ...], main: Call) -> Any:
        return str(name), body, main

    def block(self, *statements: Statement) -> tuple[Statement, ...]:
        return tuple(statements)

    def assign(self, name: Token, value: Expr) -> Assign:
        return Assign(str(name), value, name.line or 0)

    @v_args(inline=True, meta=True)
    def while_loop(self, meta: Any, condition: Expr, body: tuple[Statement, ...]) -> While:
        return While(condition, body, meta.line)

    def call(self, name: Token, *args: Any) -> Call:
        positional = tuple(a for a in args if a is not None and not isinstance(a, tuple))
        keywords = tuple(a for a in args if isinstance(a, tuple))
        return Call(str(name), positional, keywords, name.line or 0, name.column or 0)

    def keyword(self, name: Token, value: Expr) -> tuple[str, Expr]:
        return (str(name), value)

    def number(self, tok: Token) -> Num:
        return Num(float(tok))

    def true(self) -> Bool:
        return Bool(True)

    def false(self) -> Bool:
        return Bool(False)

    def string(self, tok: Token) -> Str:
        return Str(str(tok)[1:-1])

    def var(self, tok: Token) -> Var:
        return Var(str(tok), tok.line or 0, tok.column or 0)

    def pose(self, *items: Expr | None) -> ListOf:
        return ListOf(tuple(i for i in items if i is not None), pose=True)

    def list(self, *items: Expr | None) -> ListOf:
        return ListOf(tuple(i for i in items if i is not None))

    @v_args(inline=True, meta=True)
    def neg(self, meta: Any, operand: Expr) -> Op:
        return Op("neg", (operand,), *_at(meta))

    @v_args(inline=True, meta=True)
    def not_(self, meta: Any, operand: Expr) -> Op:
        return Op("not", (operand,), *_at(meta))

    @v_args(inline=True, meta=True)
    def and_test(self, meta: Any, *operands: Expr) -> Op:
        return Op("and", operands, *_at(meta))

    @v_args(inline=True, meta=True)
    def or_test(self, meta: Any, *operands: Expr) -> Op:
        return Op("or", operands, *_at(meta))

    def comparison(self, left: Expr, op: Token, right: Expr) -> Op:
        return Op(str(op), (left, right), op.line or 0, op.column or 0)

    def sum(self, *parts: Any) -> Expr:
        return _left_assoc(parts)

    def product(self, *parts: Any) -> Expr:
        return _left_assoc(parts)


def _left_assoc(parts: tuple[Any, ...]) -> Expr:
    """``a + b - c`` as ((a + b) - c): operands and operator tokens alternate (each
    operator keeps its token's line and column)."""
    out: Expr = parts[0]
    for i in range(1, len(parts), 2):
        tok = parts[i]
        out = Op(str(tok), (out, parts[i + 1]), tok.line or 0, tok.column or 0)
    return out


def _at(meta: Any) -> tuple[int, int]:
    """A rule's line and column (0, 0 for an empty one)."""
    return getattr(meta, "line", 0), getattr(meta, "column", 0)
