"""Every NLU set in tests/data/nlu must keep at least 95 % exact-frame accuracy.

The sets are the regression net of the language understanding: ``dev`` (used to find bugs),
``heldout`` (written before the parser, never tuned on) and ``blind`` (written by a second
person over an extra, unseen office scene before reading the parser). A grammar change that
helps one phrasing and breaks others fails here, per file, with the utterances that broke.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

from studio.cli.parse import parse_batch

ROOT = Path(__file__).resolve().parents[2]
SETS = sorted((ROOT / "tests" / "data" / "nlu").glob("*.jsonl"))
MIN_EXACT = 0.95
#: A ratchet below the 95 % floor: the wrong frames each set may have now. A narrow regression
#: (every typo, or every "gently") costs less than 5 % and would pass the floor alone.
MAX_WRONG = {
    "dev": 0,
    "heldout": 0,
    "blind": 0,
    "blind_alike": 0,
    "dev_alike": 0,
    "blind_alike2": 0,
}


def _bench() -> ModuleType:
    """bench/nlu_accuracy.py, whose loader and exact-frame rule the sets are scored with."""
    spec = importlib.util.spec_from_file_location(
        "nlu_accuracy", ROOT / "bench" / "nlu_accuracy.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("nlu_accuracy", module)
    spec.loader.exec_module(module)
    return module


BENCH = _bench()


def test_every_set_is_found() -> None:
    assert {p.stem for p in SETS} >= {"dev", "heldout", "blind"}


def _wrong(path: Path) -> tuple[int, list[str]]:
    """How many lines the set has, and the ones whose frame is not exactly the expected one."""
    rows = BENCH.load_file(path)
    assert rows and all(r["expect"] is not None for r in rows), f"{path.name}: no expected frames"
    frames = list(parse_batch((r["text"], str(ROOT / r["scene"])) for r in rows))
    return len(rows), [
        f"  {r['text']!r} -> {f['intent']} {f['params']} {f['deixis']}"
        for r, f in zip(rows, frames, strict=True)
        if not BENCH.exact(r["expect"], f)
    ]


@pytest.mark.parametrize("path", SETS, ids=lambda p: p.stem)
def test_exact_frame_accuracy(path: Path) -> None:
    n, wrong = _wrong(path)
    accuracy = 1 - len(wrong) / n
    listed = "\n".join(wrong[:20])
    assert accuracy >= MIN_EXACT, (
        f"{path.name}: exact-frame {accuracy:.1%} < {MIN_EXACT:.1%}\n{listed}"
    )


@pytest.mark.parametrize("path", [p for p in SETS if p.stem in MAX_WRONG], ids=lambda p: p.stem)
def test_no_new_errors(path: Path) -> None:
    _, wrong = _wrong(path)
    listed = "\n".join(wrong[:20])
    assert len(wrong) <= MAX_WRONG[path.stem], f"{path.name}: {len(wrong)} wrong frames\n{listed}"


def test_the_scorer_can_fail() -> None:
    """A frame with one wrong slot is not exact (so the accuracy above measures something)."""
    expect = {
        "intent": "teach",
        "params": {"object": "mug", "destination": None, "release": None, "force": None},
        "deixis": {"object": False, "destination": False},
    }
    got = {
        "intent": "teach",
        "params": {"object": "mug", "destination": None, "release": None, "force": 8.0},
        "deixis": {"object": False, "destination": False},
    }
    assert BENCH.exact(expect, {**got, "params": {**got["params"], "force": None}})
    assert not BENCH.exact(expect, got)
