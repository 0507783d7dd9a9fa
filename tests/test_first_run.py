"""A first run says what it is doing: the one-off numba compile is announced, once.

With a fresh ``NUMBA_CACHE_DIR`` (as after a fresh install) the first ``studio pick``
prints one line on stderr, "preparing the collision model, once: about 30 s", growing
with its progress; the next run, with the cache now warm, prints nothing of it. This
is a subprocess test by nature (numba's cache is per process and per folder).
"""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import pytest

from studio.motion.kernels import NOTICE, STEPS, cold_kernels, prepare
from studio.paths import ROOT


def pick(cache) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", "pick", "red_cube", "--to", "box"],
        capture_output=True,
        text=True,
        env=env,
        timeout=280,
    )


def test_a_warm_cache_says_nothing():
    prepare(io.StringIO())  # whatever the cache was, it is warm now
    out = io.StringIO()
    assert prepare(out) is False
    assert out.getvalue() == "" and cold_kernels() == []


@pytest.mark.slow
def test_the_first_pick_announces_the_compile_once(tmp_path):
    first = pick(tmp_path / "numba")
    assert first.returncode == 0, first.stderr
    lines = [ln for ln in first.stderr.splitlines() if NOTICE in ln]
    assert len(lines) == 1, first.stderr
    assert all(f"{what} {n}/{len(STEPS)}" in lines[0] for n, (what, _) in enumerate(STEPS, 1))
    assert "ready in" in lines[0]
    assert json.loads(first.stdout)["status"] == "success"
    second = pick(tmp_path / "numba")
    assert second.returncode == 0 and NOTICE not in second.stderr, second.stderr
