"""Reset scene puts the twins back as the scene file has them and keeps the task; start over
forgets the task and leaves the twins where they are."""

from __future__ import annotations

import json

import numpy as np
import pytest

from studio.cli.run import parse_script, play
from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.scene import load_scene
from studio.sim.robot import sim_cell

TEACH = [
    {"say": "pick the red cube and put it in the box"},
    {"confirm": True},
    {"confirm": True},
    {"say": "go"},
]


def done_session(make_cell) -> Session:
    scene = load_scene("workbench")
    session = Session(scene, make_cell(scene), ghost_cell=kinematic_cell)
    play(session, parse_script("\n".join(map(json.dumps, TEACH))))
    assert session.dialogue_state == "Done"
    return session


def cube_at(session: Session) -> np.ndarray:
    return np.array(session.twin_poses()["red_cube"].position)


@pytest.mark.parametrize("make_cell", [kinematic_cell, sim_cell], ids=["kinematic", "sim"])
def test_reset_scene_puts_the_cube_back_and_keeps_the_task(make_cell):
    session = done_session(make_cell)
    start = np.array(session.scene.twin("red_cube").pose.position)
    assert np.linalg.norm(cube_at(session)[:2] - start[:2]) > 0.3  # it is in the box
    session.apply(parse_script('{"press": "reset_scene"}')[0])
    session.advance(0.5)
    assert np.allclose(cube_at(session), start, atol=0.01)
    assert session.state.memory and session.transcript[-1].text.startswith(
        "The workbench scene is back as its file has it."
    )


def test_start_over_forgets_the_task_and_leaves_the_cube():
    session = done_session(kinematic_cell)
    moved = cube_at(session)
    session.apply(parse_script('{"press": "reset"}')[0])
    session.advance(0.5)
    assert np.allclose(cube_at(session), moved, atol=1e-6)
    assert not session.state.memory
