"""End to end in a real browser: Debian's Chromium, headless, through Playwright.

Each test types, clicks and drags in the page as a person would and asserts the
outcome from the server's state (the session and its simulated robot), which is
the truth; screenshots go to ``artifacts/``. Software rendering is slow here
(FIELD_NOTES), so waits are generous and on server state, never on sleeps alone.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
from conftest_browser import (
    answer_yes_until_execute,
    canvas_box,
    chromium,
    chromiums,
    click_twin,
    command_box,
    download,
    open_studio,
    project,
    running_studio,
    screenshot,
    send,
    wait_until,
)

from studio.formats.taskfile import task_from_json

pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]

SENTENCE = "robot, could you pick this and place it inside the box"


def test_teach_by_pointing_and_run_puts_the_red_cube_in_the_box():
    with running_studio() as studio, chromium() as ctx:
        page, client = open_studio(ctx, studio)
        s = studio.session
        command_box(page).fill(SENTENCE)
        page.get_by_role("button", name="Send").click()
        wait_until(
            lambda: any(t.who == "user" and "pick this" in t.text for t in s.transcript),
            20,
            "the sentence",
        )
        click_twin(page, client, s, "red_cube")
        wait_until(lambda: s.dialogue_state == "Confirm", 20, "a Confirm prompt")
        page.get_by_role("button", name="Yes").wait_for(timeout=20_000)
        assert s.highlighted == "red_cube"
        screenshot(page, "browser-confirm")
        assert answer_yes_until_execute(page, s) >= 1
        wait_until(lambda: s.dialogue_state == "Execute", 20, "Execute")
        page.get_by_role("button", name="Run task").click()
        wait_until(lambda: s.execution is not None or s.execution_outcome, 20, "the run to start")
        time.sleep(3.0)
        screenshot(page, "browser-running")
        outcome = wait_until(lambda: s.execution_outcome, 90, "the execution to finish")
        assert outcome["status"] == "success", outcome
        assert s.cell.world.resting_in("red_cube") == "box"
        time.sleep(1.0)
        screenshot(page, "browser-done")


def test_dragging_the_gizmo_moves_the_arm():
    with running_studio() as studio, chromium() as ctx:
        page, client = open_studio(ctx, studio)
        s = studio.session
        time.sleep(4.0)  # the first frames of a software-rendered scene
        start = np.asarray(s.robot_state().tcp.position)
        handle = studio.app.gizmo.handle
        rot = studio.app.gizmo.pose().rotation()
        # the gizmo's local y arrow (world -y when the gripper points down): grab it near its tip
        arrow = start + rot[:, 1] * handle.scale * 0.7
        box = canvas_box(page)
        x0, y0 = project(client, box, arrow)
        x1, y1 = project(client, box, arrow + rot[:, 1] * 0.15)
        page.mouse.move(x0, y0)
        page.mouse.down()
        page.mouse.move(x1, y1, steps=15)
        page.mouse.up()
        moved = wait_until(
            lambda: (
                np.linalg.norm(np.asarray(s.robot_state().tcp.position) - start) > 0.03
                and s.robot_state().tcp
            ),
            20,
            "the arm to follow the gizmo",
        )
        tcp = np.asarray(moved.position)
        assert abs(tcp[2] - start[2]) < 0.02  # moved along the arrow, not up or down
        screenshot(page, "browser-gizmo")


def test_export_downloads_a_valid_taught_task(tmp_path):
    with running_studio() as studio, chromium() as ctx:
        page, _client = open_studio(ctx, studio)
        s = studio.session
        send(page, s, "pick the red cube and place it in the box")
        answer_yes_until_execute(page, s)
        wait_until(lambda: s.docs.export_task_json() is not None, 20, "a taught task")
        path = tmp_path / "task.json"
        download(page, "Files", "Export task", path, 30)
        data = json.loads(path.read_text())
        task = task_from_json(data, s.scene)
        assert task.to_json()["format"] == "teachin-task/1"
        assert data == s.docs.export_task_json()


def test_two_browsers_see_the_same_confirm_prompt():
    with running_studio() as studio, chromiums(2) as (ctx_a, ctx_b):
        page_a, _ = open_studio(ctx_a, studio)
        page_b, _ = open_studio(ctx_b, studio, known=1)
        s = studio.session
        command_box(page_a).fill("pick the cube")
        page_a.get_by_role("button", name="Send").click()
        wait_until(lambda: s.dialogue_state == "Confirm", 20, "Confirm")
        prompt = s.prompt
        for page in (page_a, page_b):
            page.get_by_role("button", name="Yes").wait_for(timeout=20_000)
            page.get_by_text(prompt).first.wait_for(timeout=20_000)
        screenshot(page_b, "browser-second-client-confirm")
        page_b.get_by_role("button", name="Yes").click()  # the other browser answers
        wait_until(
            lambda: s.confirmations >= 1 and s.dialogue_state != "Confirm", 20, "the answer from B"
        )
        for page in (page_a, page_b):
            page.get_by_role("button", name="Yes").wait_for(state="hidden", timeout=20_000)


def test_switching_to_joint_action_and_back_in_the_page():
    """The Mode switch: joint action runs, teach-in pauses with its task kept, and back."""
    with running_studio() as studio, chromium() as ctx:
        page, client = open_studio(ctx, studio)
        s = studio.session
        send(page, s, "pick the red cube")
        page.get_by_role("button", name="Joint action").click()
        wait_until(lambda: studio.joint.active, 20, "the joint-action mode")
        assert studio.app.paused
        t0 = studio.joint.state().time
        wait_until(lambda: studio.joint.state().time > t0 + 1.0, 20, "the joint model to run")
        page.get_by_role("button", name="Send").wait_for(state="hidden", timeout=20_000)
        screenshot(page, "browser-joint-mode")
        page.get_by_role("button", name="Teach-in").click()
        wait_until(lambda: not studio.app.paused, 20, "teach-in again")
        assert not studio.joint.active
        assert s.dialogue_state == "Confirm" and s.highlighted == "red_cube"  # nothing lost
        page.get_by_role("button", name="Yes").wait_for(timeout=20_000)
