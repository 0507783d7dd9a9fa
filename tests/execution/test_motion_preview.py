"""Preview: the task planned and played on an ideal arm before the real one moves; Run
follows it, or plans again and says so when the cell changed (#12)."""

from __future__ import annotations

import numpy as np
import pytest

from studio.execution.placement import PickPlace
from studio.execution.preview import CHANGED, execution_of, preview_task
from studio.execution.skill import run_blocking
from studio.kinematic import kinematic_cell
from studio.paths import SCENES_DIR
from studio.pose import Pose
from studio.scene import load_scene

SHELVES = SCENES_DIR / "shelves.json"


@pytest.fixture
def sim():
    from studio.sim.robot import SimRobot

    robot = SimRobot(load_scene(SHELVES))
    yield robot
    robot.close()


def test_a_preview_moves_nothing_and_shows_the_planned_way(sim):
    scene, cell = sim.scene, sim.cell
    q, cube = cell.arm.state().joints, cell.world.pose_of("cube").position
    pv = preview_task(cell, scene, PickPlace.with_defaults(scene, "cube", "bin"), kinematic_cell)
    assert pv.outcome.status == "success", pv.outcome.message
    assert pv.planned and all(p.planned for p in pv.planned)
    assert len(pv.tcp) > 100 and len(pv.tcp) == len(pv.joints)
    # the line ends where the cube is let go over the bin, not through the wall
    assert np.linalg.norm(np.subtract(pv.tcp[-1][:2], cell.world.pose_of("bin").position[:2])) < 0.1
    assert (
        cell.arm.state().joints == pytest.approx(q) and cell.world.pose_of("cube").position == cube
    )


def test_run_follows_what_was_previewed(sim):
    scene, cell = sim.scene, sim.cell
    pv = preview_task(cell, scene, PickPlace.with_defaults(scene, "bottle", "bin"), kinematic_cell)
    ex = execution_of(cell, scene, pv)
    out = run_blocking(cell, ex)
    assert out.status == "success", out.message
    assert not ex.follow and len(ex.planned) == len(pv.planned)
    for real, shown in zip(ex.planned, pv.planned, strict=True):
        assert real.seconds == 0.0  # not planned again
        assert np.allclose(real.path[1:], shown.path[1:])
    assert ex.note == pv.note


def test_run_plans_again_and_says_so_when_something_moved(sim):
    scene, cell = sim.scene, sim.cell
    pv = preview_task(cell, scene, PickPlace.with_defaults(scene, "cube", "bin"), kinematic_cell)
    p = cell.world.pose_of("cube").position
    sim.world.place_twin("cube", Pose((p[0] - 0.03, p[1] + 0.02, p[2])))
    ex = execution_of(cell, scene, pv)
    assert not ex.follow and ex.note.startswith(CHANGED)
    out = run_blocking(cell, ex)
    assert out.status == "success", out.message
    assert ex.planned and all(p.seconds > 0 for p in ex.planned)


def _taught_session(text: str):
    from cells import new_session

    s = new_session(load_scene(SHELVES))
    s.say(text)
    for _ in range(4):
        t = 0.0
        while s.busy and t < 30:
            s.advance(1 / 30)
            t += 1 / 30
        if s.dialogue_state != "Confirm":
            break
        s.confirm(True)
    assert s.dialogue_state == "Execute", [x.text for x in s.transcript]
    return s


def test_show_me_in_the_dialogue_previews_and_go_follows_it():
    """ "show me" answers with the plan and moves nothing; "go" then runs that very path."""
    s = _taught_session("put the cube in the bin")
    q = s.robot_state().joints
    s.say("show me")
    pv = s.plan_preview
    assert pv is not None and pv.planned, [x.text for x in s.transcript]
    assert "Run task follows this path" in s.transcript[-1].text
    assert s.robot_state().joints == pytest.approx(q)
    s.say("go")
    ex = s.executor.execution
    assert ex is not None and len(ex.follow) == len(pv.planned)
    t = 0.0
    while s.busy and t < 120:
        s.advance(1 / 30)
        t += 1 / 30
    assert s.execution_outcome["status"] == "success", s.execution_outcome
    assert all(p.seconds == 0.0 for p in ex.planned) and not ex.follow
    assert s.plan_preview is None  # used up: the next run is planned afresh


def test_a_plan_that_cannot_be_found_names_the_obstacle_and_keeps_the_task(write_scene):
    """A wall all round the cube: the preview says what is in the way; the task stays taught."""
    import json

    doc = json.loads(SHELVES.read_text())
    doc["twins"].append({"id": "cage", "name": "cage", "shape": "box", "size": [0.2, 0.2, 0.02],
                         "position": [0.62, -0.16, 0.09], "static": True, "graspable": False})  # fmt: skip
    from cells import new_session

    s = new_session(load_scene(write_scene(doc)))
    s.say("put the cube in the bin")
    for _ in range(4):
        while s.busy:
            s.advance(1 / 30)
        if s.dialogue_state != "Confirm":
            break
        s.confirm(True)
    taught = dict(s.state.memory)
    s.say("show me")
    assert s.plan_preview is None
    assert "cage" in s.transcript[-1].text, s.transcript[-1].text
    assert dict(s.state.memory) == taught


@pytest.mark.browser
@pytest.mark.timeout(300)
def test_show_me_in_the_browser_draws_the_path_before_anything_moves_and_run_follows_it():
    """In the page: teach, type "show me": the TCP line and the ghost arm appear while the
    arm stays still; press Run task: the arm follows the previewed path into the bin."""
    import time

    from conftest_browser import chromium, command_box, open_studio, running_studio, wait_until

    with running_studio(load_scene(SHELVES)) as studio, chromium() as ctx:
        page, _ = open_studio(ctx, studio)
        s = studio.session
        command_box(page).fill("put the cube in the bin")
        page.get_by_role("button", name="Send").click()
        wait_until(lambda: s.dialogue_state == "Confirm", 30, "a Confirm prompt")
        for _ in range(4):
            if s.dialogue_state != "Confirm":
                break
            n = s.confirmations + 1
            page.get_by_role("button", name="Yes").click()
            wait_until(lambda n=n: s.confirmations >= n, 20, "the Yes to arrive")
            time.sleep(0.5)
        wait_until(lambda: s.dialogue_state == "Execute", 30, "Execute")
        wait_until(lambda: not s.busy, 30, "the hover motion to end")
        q = s.robot_state().joints
        command_box(page).fill("show me")
        page.get_by_role("button", name="Send").click()
        wait_until(lambda: studio.app.preview_view.line is not None, 30, "the TCP line")
        pv = s.plan_preview
        assert pv is not None and pv.planned
        page.get_by_text("Run task follows this path").first.wait_for(timeout=20_000)
        time.sleep(1.0)  # the ghost steps; the real arm must not
        assert s.robot_state().joints == pytest.approx(q, abs=1e-6)
        page.get_by_role("button", name="Run task").click()
        ex = wait_until(lambda: s.executor.execution, 20, "the run to start")
        assert len(ex.follow) + len(ex.planned) == len(pv.planned)
        outcome = wait_until(lambda: s.execution_outcome, 120, "the run to finish")
        assert outcome["status"] == "success", outcome
        assert len(ex.planned) == len(pv.planned) and all(p.seconds == 0.0 for p in ex.planned)
        wait_until(lambda: studio.app.preview_view.line is None, 10, "the line to go")
