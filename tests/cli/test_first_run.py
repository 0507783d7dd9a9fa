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


@pytest.mark.slow
def test_serve_prints_its_url_while_the_kernels_compile(tmp_path):
    """``studio serve`` warms the kernels in a thread: the URL comes first, the notice ends later."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "TEACHIN_CACHE": str(tmp_path)}
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(ROOT), env.get("PYTHONPATH")) if p)
    proc = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "serve", "--port", "0", "--no-record"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    try:
        line = ""
        while "Teach-in Studio" not in line:
            line = proc.stdout.readline()
            assert line, proc.stderr.read()
        assert cold_kernels_in(env)  # the URL is out, and the cache is still being filled
        err = ""
        while "ready in" not in err:
            chunk = proc.stderr.read(1)
            assert chunk, err
            err += chunk
        assert NOTICE in err
    finally:
        proc.terminate()
        proc.wait(30)


def cold_kernels_in(env: dict[str, str]) -> bool:
    """Whether a process with this environment finds some kernel's cache cold."""
    code = "from studio.motion.kernels import cold_kernels; print(bool(cold_kernels()))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    return out.stdout.strip() == "True"
