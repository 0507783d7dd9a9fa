"""The CLI's output: no library banners, and every error in one style.

Each command runs as ``python -m studio.cli`` in a subprocess, so what is checked
is exactly what a person sees on the terminal (pybullet and viser print from C
and from their own consoles, which capsys would not catch).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from command import subprocess_studio

from studio.motion.kernels import NOTICE

REPO = Path(__file__).resolve().parents[2]


def studio(*argv: str, cwd: Path | None = None, timeout: float = 120):
    """As a person runs it: its own process, so what C libraries print is seen too."""
    return subprocess_studio(*argv, cwd=cwd, timeout=timeout)


def _without_first_run_notice(stderr: str) -> str:
    """stderr less the one progress line a cold numba cache prints (issue 24: the first run
    says what it is doing; tests/cli/test_first_run.py checks that line)."""
    return "".join(line for line in stderr.splitlines(True) if not line.startswith(NOTICE))


def test_pick_help_is_only_argparse_help() -> None:
    proc = studio("pick", "--help")
    assert proc.returncode == 0
    assert proc.stdout.startswith("usage: studio pick ")
    assert proc.stderr == ""
    assert "build time" not in proc.stdout


def test_pick_prints_one_json_line_and_nothing_on_stderr() -> None:
    """pybullet is imported here, and its build-time line must not show on either stream."""
    proc = studio("pick", "red_cube", "--to", "box")
    assert proc.returncode == 0, proc.stderr
    assert _without_first_run_notice(proc.stderr) == ""
    lines = proc.stdout.splitlines()
    assert len(lines) == 1 and json.loads(lines[0])["status"] == "success"


def test_a_shipped_scene_by_its_bare_name(tmp_path: Path) -> None:
    proc = studio("parse", "put the apple in the basket", "--scene", "kitchen", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    frame = json.loads(proc.stdout)
    assert frame["params"]["object"] == "apple" and frame["params"]["destination"] == "basket"


def _bad_inputs(tmp: Path) -> list[tuple[str, list[str]]]:
    bad_json = tmp / "bad.jsonl"
    bad_json.write_text('{"say": \n', encoding="utf-8")
    return [
        ("serve", ["--scene", "no_such_scene"]),
        ("pick", ["red_cube", "--to", "banana"]),
        ("run", [str(bad_json)]),
        ("parse", ["--batch", str(bad_json)]),
        ("replay", [str(tmp / "no_such_task.json")]),
        ("export", [str(tmp / "no_such_task.json"), "--urscript", str(tmp / "t.script")]),
        ("statechart", []),
        ("joint", ["--json", str(tmp / "no" / "such" / "folder.json")]),
        ("robot", ["--broker", "http://127.0.0.1:1", "--cell", "c1"]),
        ("report", [str(tmp / "no_such_folder")]),
    ]


COMMANDS = [
    "serve",
    "pick",
    "run",
    "parse",
    "replay",
    "export",
    "statechart",
    "joint",
    "robot",
    "report",
]


@pytest.mark.parametrize("command", COMMANDS)
def test_bad_input_is_one_error_line_and_exit_2(command: str, tmp_path: Path) -> None:
    argv = dict(_bad_inputs(tmp_path))[command]
    proc = studio(command, *argv, cwd=tmp_path)
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2, proc.stderr
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f"studio {command}: error: "), proc.stderr


def test_every_subcommand_has_a_bad_input_case(tmp_path: Path) -> None:
    from studio.cli import SUBCOMMANDS

    assert sorted(c for c, _ in _bad_inputs(tmp_path)) == sorted(SUBCOMMANDS) == sorted(COMMANDS)


def test_a_missing_scene_lists_the_shipped_ones(tmp_path: Path) -> None:
    proc = studio("pick", "red_cube", "--to", "box", "--scene", "nowhere", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.startswith("studio pick: error: nowhere: no such scene file")
    for name in ("kitchen", "office", "workbench", "workshop"):
        assert name in proc.stderr


def test_argparse_usage_errors_name_the_subcommand() -> None:
    proc = studio("pick", "red_cube")
    assert proc.returncode == 2
    assert proc.stderr.splitlines()[-1].startswith("studio pick: error: ")


def test_serve_on_the_kinematic_arm_starts_without_pybullet(tmp_path) -> None:
    """``studio serve --robot kinematic``: the studio for weak machines loads no physics."""
    import select

    env = {**os.environ, "TEACHIN_CACHE": str(tmp_path)}
    code = (
        "import sys, runpy, threading\n"
        "from studio.cli import main\n"
        "def watch():\n"
        "    import time\n"
        "    while True:\n"
        "        time.sleep(1)\n"
        "        print('PYBULLET', 'pybullet' in sys.modules, flush=True)\n"
        "threading.Thread(target=watch, daemon=True).start()\n"
        "sys.exit(main(['serve', '--robot', 'kinematic', '--port', '0']))\n"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    try:
        lines: list[str] = []
        served = False
        while not (served and lines[-1].startswith("PYBULLET")):
            ready, _, _ = select.select([proc.stdout], [], [], 90)
            assert ready, f"serve printed {lines} and then nothing in 90 s"
            line = proc.stdout.readline()  # type: ignore[union-attr]
            assert line, f"serve ended: {proc.stderr.read()[-2000:]}"  # type: ignore[union-attr]
            lines.append(line.strip())
            served = served or lines[-1].startswith(
                "Teach-in Studio (workbench) at http://127.0.0.1:"
            )
        assert lines[-1] == "PYBULLET False", lines  # the studio is up and serving: no pybullet
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_serve_refuses_an_unknown_robot_back_end() -> None:
    proc = studio("serve", "--robot", "hovercraft")
    assert proc.returncode == 2
    assert "invalid choice: 'hovercraft'" in proc.stderr
