"""The layers hold: the engine, the UI and the non-physics back ends load no pybullet."""

from __future__ import annotations

import subprocess
import sys

import pytest


@pytest.mark.parametrize(
    "modules",
    [
        "studio.engine.session, studio.ui.app, studio.ui.modes",
        "studio.joint.view, studio.joint.view_cell, studio.joint.view_scene",
        "studio.kinematic, studio.tracked_world, studio.remote.client, studio.remote.server",
        "studio.cli.cells, studio.cli.parse",
    ],
)
def test_no_pybullet_behind_these_imports(modules: str) -> None:
    code = f"import sys, {modules}; assert 'pybullet' not in sys.modules, 'pybullet loaded'"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr


def test_a_session_on_the_kinematic_arm_never_loads_pybullet() -> None:
    code = (
        "import sys\n"
        "from studio.scene import load_scene\n"
        "from studio.kinematic import kinematic_cell\n"
        "from studio.engine.session import Session\n"
        "scene = load_scene()\n"
        "s = Session(scene, kinematic_cell(scene), ghost_cell=kinematic_cell)\n"
        "def settle():\n"
        "    for _ in range(90): s.advance(1 / 30)\n"
        "s.say('pick the red cube and put it in the box'); settle()\n"
        "s.confirm(True); settle(); s.confirm(True); settle(); s.say('go')\n"
        "for _ in range(2000):\n"
        "    s.advance(1 / 30)\n"
        "    if s.dialogue_state == 'Done': break\n"
        "assert s.execution_outcome['status'] == 'success', s.execution_outcome\n"
        "assert 'pybullet' not in sys.modules\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
