"""Hypothesis over the URScript subset's parser, static check and evaluator (marker ``fuzz``).

The property: any text is either a program (and then its check either passes or is a
one-line :class:`DryRunError`) or a one-line :class:`ScriptSyntaxError`; any expression
of the subset evaluates to a value or a one-line :class:`DryRunError`, within the
interpreter-step budget. Never a traceback: no RecursionError however deep the nesting,
no ZeroDivisionError, TypeError or OverflowError, no loop without end, no value growing
beyond the program's own literals. Inputs: the golden program mutated, raw text, and
expressions and loop bodies drawn from the subset's grammar (hostile numbers, deep
unary chains and long sums included). Derandomised, so the tier never flakes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from studio.kinematic import kinematic_cell
from studio.scene import load_scene
from studio.ur10.kinematics import UR10Kinematics
from studio.urscript.check import check
from studio.urscript.dry_run import DryRun, DryRunError
from studio.urscript.evaluate import MAX_STEPS, Budget, evaluate
from studio.urscript.parse import MAX_DEPTH, ScriptSyntaxError, parse_script

pytestmark = pytest.mark.fuzz

GOLDEN = (Path(__file__).parents[1] / "data" / "paper_task.script").read_text()
HEAD = GOLDEN[: GOLDEN.index("def studio_task():")]
FUZZ = settings(
    max_examples=150,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,
)
KIN = UR10Kinematics(load_scene().robot_base)


def one_line(exc: Exception) -> None:
    assert "\n" not in str(exc) and str(exc).startswith("line "), str(exc)


def parse_and_check(text: str) -> Any:
    """The program's tree when it parses and passes the check, else None (one-line error)."""
    try:
        script = parse_script(text)
        check(script, KIN)
        return script
    except (ScriptSyntaxError, DryRunError) as exc:
        one_line(exc)
        return None


# ----- text -------------------------------------------------------------------------------

NUMBERS = st.sampled_from(
    ["0", "1", "-1", "0.5", "1e308", "1e999", "9" * 400, ".5", "1e-320", "2.5e3"]
)
NAMES = st.sampled_from(["x", "y", "waited", "True", "False", "not", "end", "p"])
ATOMS = st.one_of(NUMBERS, NAMES, st.sampled_from(['"a"', '""', "[]", "[1, 2]", "p[1, 2]"]))
OPERATORS = st.sampled_from([" + ", " - ", " * ", " / ", " < ", " == ", " != ", " and ", " or "])


@st.composite
def expressions(draw: st.DrawFn, depth: int = 0) -> str:
    """Text of an expression of the subset (or nearly: the grammar is the judge)."""
    if depth > 4 or draw(st.booleans()):
        return draw(ATOMS)
    form = draw(st.integers(0, 5))
    inner = draw(expressions(depth + 1))
    if form == 0:
        return f"({inner})"
    if form == 1:
        return f"-{inner}"
    if form == 2:
        return f"not {inner}"
    if form == 3:
        return f"[{inner}, {draw(expressions(depth + 1))}]"
    if form == 4:
        return f"get_standard_digital_in({inner})"
    return f"{inner}{draw(OPERATORS)}{draw(expressions(depth + 1))}"


@st.composite
def deep(draw: st.DrawFn) -> str:
    """Nesting far beyond any program: unary chains, parentheses, sums, logic."""
    n = draw(st.integers(MAX_DEPTH - 5, 3000))
    return draw(
        st.sampled_from(
            [
                "- " * n + "1",
                "not " * n + "True",
                "(" * n + "1" + ")" * n,
                "+".join(["1"] * n),
                " and ".join(["True"] * n),
                "[" * n + "]" * n,
            ]
        )
    )


def program(lines: list[str]) -> str:
    body = "\n".join("  " + ln for ln in lines)
    return f"{HEAD}def studio_task():\n{body}\nend\n\nstudio_task()\n"


@FUZZ
@given(st.text(max_size=400))
def test_any_text_is_a_program_or_one_line_error(text):
    parse_and_check(text)


@FUZZ
@given(st.data())
def test_the_golden_program_mutated_is_a_program_or_one_line_error(data):
    text = GOLDEN
    for _ in range(data.draw(st.integers(1, 4))):
        at = data.draw(st.integers(0, len(text)))
        cut = data.draw(st.integers(0, 12))
        new = data.draw(st.one_of(st.text(max_size=8), expressions()))
        text = text[:at] + new + text[at + cut :]
    parse_and_check(text)


@FUZZ
@given(st.lists(expressions(), min_size=1, max_size=4), st.one_of(deep(), expressions()))
def test_expressions_are_values_or_one_line_errors(exprs, last):
    lines = [f"x{i} = {e}" for i, e in enumerate([*exprs, last])]
    script = parse_and_check(program(lines))
    if script is None:
        return
    env: dict[str, Any] = {}
    budget = Budget()
    for s in script.body:
        try:
            env[s.name] = evaluate(s.value, env, None, budget, s.line)
        except DryRunError as exc:
            one_line(exc)
            return
    assert budget.left >= 0


# ----- running loops --------------------------------------------------------------------

LOOP_BODIES = st.lists(
    st.sampled_from(
        [
            "x = x + 1",
            "x = x * 2",
            "x = x / 3",
            "sleep(0)",
            "set_payload(1.0)",
            "y = [x, x]",
            "b = not b",
            "x = 1e300 * x",
        ]
    ),
    min_size=1,
    max_size=4,
)


@settings(FUZZ, max_examples=25)
@given(LOOP_BODIES, st.sampled_from(["True", "b or True", "x > -1", "x < 1e9", "b"]))
def test_a_loop_ends_within_the_budget_or_in_one_line(body, condition):
    """Run on the ideal arm: no loop runs forever, none grows a value, none ends in a traceback."""
    lines = [
        "x = 1",
        "b = True",
        "y = [0, 0]",
        f"while {condition}:",
        *[f"  {ln}" for ln in body],
        "end",
    ]
    scene = load_scene()
    cell = kinematic_cell(scene)
    try:
        try:
            dry = DryRun(parse_script(program(lines)), cell, scene)
            dry.budget = Budget(MAX_STEPS // 20)  # a smaller budget: the same code path, faster
            dry.run()
        except (ScriptSyntaxError, DryRunError) as exc:
            one_line(exc)
    finally:
        cell.close()
