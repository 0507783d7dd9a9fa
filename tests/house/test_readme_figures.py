"""Every figure and sample output in the README is checked against the code.

The counts, tier times and sample outputs live in one block that
``tools/readme_figures.py`` generates; here the block must be exactly what the script
renders from a fresh collection and fresh runs of the commands (only ``wall_seconds``, a
time on this machine, and the typed-in tier times are taken from the block itself).
"""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

from studio.paths import ROOT

README = (ROOT / "README.md").read_text(encoding="utf-8")
_spec = importlib.util.spec_from_file_location(
    "readme_figures", ROOT / "tools" / "readme_figures.py"
)
figures = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(figures)
BLOCK = figures.block_of(README)


@pytest.fixture(scope="module")
def pick() -> dict:
    return figures.studio_output(figures.PICK)


def test_the_block_is_what_the_script_renders(pick):
    shown = figures.sample_json(BLOCK, figures._shown(figures.PICK))
    pick = {**pick, "wall_seconds": shown["wall_seconds"]}
    fresh = figures.render(
        figures.collect_counts(),
        pick,
        figures.studio_output(figures.PARSE),
        figures.typed_times(BLOCK),
    )
    assert BLOCK == fresh, "README figures are stale: run `python tools/readme_figures.py`"


def test_the_sample_pick_is_what_pick_prints(pick):
    shown = figures.sample_json(BLOCK, figures._shown(figures.PICK))
    assert shown.pop("wall_seconds") > 0
    assert shown == {k: v for k, v in pick.items() if k != "wall_seconds"}


def test_the_tier_times_are_typed_with_date_and_machine():
    rows = figures.typed_times(BLOCK)
    assert {r.split("|")[1].strip() for r in rows} >= {"whole suite", "fast"}
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        assert len(cells) == 5 and all(cells), row
        assert re.search(r"\d{4}-\d{2}-\d{2}", cells[3]), row


def test_the_readme_has_no_figure_outside_the_block():
    rest = README.replace(BLOCK, "")
    assert not re.search(r"about \d+ tests|\d+ tests\b", rest)
    assert '"wall_seconds"' not in rest


def test_the_shipped_scenes_are_the_ones_listed():
    (listed,) = re.findall(
        r"`--scene` takes a file or a shipped\s+scene's name \(([^)]*)\)", README
    )
    names = re.findall(r"`([^`]+)`", listed)
    assert names == sorted(p.stem for p in Path(ROOT / "scenes").glob("*.json"))


def test_a_development_set_up_runs_nothing():
    commands = re.findall(r"```sh\n(.*?)\n```", README, flags=re.S)
    assert (
        "python3 -m venv .venv && . .venv/bin/activate && python -m pip install -e '.[test]'"
        in commands
    )
