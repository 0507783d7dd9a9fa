"""The README stands alone: CI runs its very set-up and test command, and it links nothing outside the clone."""

from __future__ import annotations

import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
README = (REPO / "README.md").read_text(encoding="utf-8")


def test_ci_runs_the_readme_command() -> None:
    commands = re.findall(r"```sh\n(.*?)\n```", README, flags=re.S)
    (suite,) = [c for c in commands if c.endswith("python -m pytest -n 2")]
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8").strip().splitlines()
    assert ci[-1] == suite


def test_readme_uses_a_venv_and_no_bare_pip() -> None:
    for command in re.findall(r"```sh\n(.*?)\n```", README, flags=re.S):
        assert not re.search(r"(^|&& )pip ", command), command
        if "pip install" in command:
            assert "python3 -m venv .venv && . .venv/bin/activate" in command, command


def test_nothing_points_outside_the_clone() -> None:
    for path in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        assert "../shared" not in path.read_text(encoding="utf-8"), path
