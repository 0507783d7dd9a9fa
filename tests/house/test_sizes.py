"""The house rule on size, as a ratchet: modules up to 500 lines, classes up to 300.

What is over today is named below with its ceiling, its size when this test was
written: it may shrink (lower the ceiling then, or drop the line once under the rule)
but never grow, and nothing new may go over. The lexicon is data (word lists), exempt.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MODULE_LINES, CLASS_LINES = 500, 300
EXEMPT = frozenset({"studio/dialogue/lexicon.py"})
#: what is over the rule today, and the most it may be (issue 19 shrinks these)
CEILINGS = {
    "studio/dialogue/noun_phrases.py": 767,
    "studio/dialogue/language.py": 730,
    "studio/dialogue/noun_phrases.py:NounPhraseReader": 420,
    "studio/engine/session.py:Session": 355,
    "studio/dialogue/language.py:LanguageModel": 386,
    "studio/dialogue/grounding.py:Grounder": 338,
    "studio/ui/app.py:StudioApp": 308,
    "studio/rtde/robot.py:RtdeRobot": 319,
    "studio/sim/robot.py:SimRobot": 301,
    "studio/remote/server.py:RobotServer": 301,
}


def sizes(root: Path) -> dict[str, int]:
    """Lines of every module of ``root``/studio and of every class in it, by name."""
    out: dict[str, int] = {}
    for path in sorted((root / "studio").rglob("*.py")):
        name = path.relative_to(root).as_posix()
        text = path.read_text(encoding="utf-8")
        out[name] = len(text.splitlines())
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ClassDef):
                out[f"{name}:{node.name}"] = node.end_lineno - node.lineno + 1  # type: ignore[operator]
    return out


def over_the_rule(measured: dict[str, int]) -> list[str]:
    """What is over the rule and over its ceiling (or has none), as lines to read."""
    problems = []
    for name, lines in measured.items():
        module = name.split(":")[0]
        limit = CLASS_LINES if ":" in name else MODULE_LINES
        if module in EXEMPT or lines <= limit:
            continue
        ceiling = CEILINGS.get(name)
        if ceiling is None:
            problems.append(f"{name}: {lines} lines, over the rule's {limit}")
        elif lines > ceiling:
            problems.append(f"{name}: {lines} lines, grown past its ceiling of {ceiling}")
    return problems


def test_no_module_or_class_grows_past_the_rule() -> None:
    assert not over_the_rule(sizes(ROOT))


def test_every_ceiling_names_something_still_over_the_rule() -> None:
    measured = sizes(ROOT)
    stale = [
        name
        for name, ceiling in CEILINGS.items()
        if measured.get(name, 0) <= (CLASS_LINES if ":" in name else MODULE_LINES)
    ]
    assert not stale, f"under the rule now (drop their lines): {stale}"


@pytest.mark.parametrize(
    ("name", "lines", "says"),
    [
        ("studio/ui/new.py", 501, "over the rule's 500"),
        ("studio/ui/new.py:Big", 301, "over the rule's 300"),
        ("studio/dialogue/language.py", 731, "grown past its ceiling of 730"),
    ],
)
def test_the_ratchet_fails_on_growth(name: str, lines: int, says: str) -> None:
    (problem,) = over_the_rule({name: lines})
    assert says in problem
    assert not over_the_rule({"studio/dialogue/lexicon.py": 2000})  # data, exempt
