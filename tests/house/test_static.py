"""The house rules, checked with every run: format, layers, types.

Each is the project's own tool run as a person would run it; a failure prints
what the tool said.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _run(*cmd: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)


@pytest.mark.parametrize(
    "cmd",
    [
        ("ruff", "check", "."),
        ("ruff", "format", "--check", "."),
        ("lint-imports",),
        (sys.executable, "-m", "mypy"),
    ],
    ids=["ruff-check", "ruff-format", "import-linter", "mypy"],
)
def test_the_tool_is_clean(cmd: tuple[str, ...]) -> None:
    if shutil.which(cmd[0]) is None and cmd[0] != sys.executable:
        pytest.fail(
            f"{cmd[0]} is not installed: it is in the [test] extras (pip install -e '.[test]')"
        )
    proc = _run(*cmd)
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]


def test_the_fast_tier_keeps_its_tests() -> None:
    """``python -m pytest -m fast`` (the README's fast tier) collects at least the minimum."""
    from conftest import FAST_TIER_MINIMUM

    proc = _run(
        sys.executable, "-m", "pytest", "-m", "fast", "--collect-only", "-q", "-p", "no:randomly"
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    last = proc.stdout.strip().splitlines()[-1]  # "491/1331 tests collected (840 deselected) in 3s"
    collected = int(last.split("/")[0]) if "/" in last.split()[0] else int(last.split()[0])
    assert collected >= FAST_TIER_MINIMUM, last
