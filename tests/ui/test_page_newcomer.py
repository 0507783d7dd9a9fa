"""The page's rough edges a newcomer met (issue 24), in Debian's Chromium through Playwright.

Outcomes are asserted from the server's state and from what the page shows; screenshots
go to ``artifacts/``.
"""

from __future__ import annotations

import itertools
import re
import time

import numpy as np
import pytest
from conftest_browser import (
    canvas_box,
    chromium,
    command_box,
    open_studio,
    project,
    running_studio,
    screenshot,
    wait_until,
)
from playwright.sync_api import expect

pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]

#: a viser label in screen mode: a 12 CSS px em times its font_screen_scale (0.7), about
#: 0.62 em a character, 1.6 em tall with its background (viser's LabelRenderer)
EM = 12 * 0.7


def shot(page, name: str) -> None:
    """A screenshot into ``artifacts/`` (kept for a person to look at; nothing asserts it)."""
    screenshot(page, name)


def label_box(client, canvas, text: str, xyz) -> tuple[float, float, float, float]:
    """The screen box (x0, y0, x1, y1) of a label anchored top-left at world ``xyz``."""
    x, y = project(client, canvas, xyz)
    return x, y, x + 0.62 * EM * len(text) + 6, y + 1.6 * EM


def overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def test_teach_run_then_reset_the_scene():
    """S_m only after Confirm, one status wording, labels apart after Done, Reset scene."""
    with running_studio() as studio, chromium() as ctx:
        page, client = open_studio(ctx, studio)
        s = studio.session
        command_box(page).fill("pick the red cube and put it in the box")
        page.get_by_role("button", name="Send").click()
        wait_until(lambda: s.dialogue_state == "Confirm", 20, "the first Confirm")
        page.get_by_role("button", name="Yes").click()
        wait_until(lambda: s.confirmations == 1, 20, "the first Yes")
        memory = page.get_by_text(re.compile(r"S_m \(memory\):"))
        expect(memory).to_contain_text("S_m (memory): object · to confirm: destination")
        expect(page.get_by_text("to confirm", exact=True)).to_be_visible()  # D's row
        shot(page, "newcomer-sm-before-confirm")
        wait_until(lambda: s.dialogue_state == "Confirm", 20, "the second Confirm")
        page.get_by_role("button", name="Yes").click()
        wait_until(lambda: s.dialogue_state == "Execute", 20, "Execute")
        expect(memory).to_contain_text("S_m (memory): object, destination")
        page.get_by_role("button", name="Run task").click()
        wait_until(lambda: s.dialogue_state == "Done", 120, "the run to finish")
        status = page.get_by_text(re.compile(r"^Done · "))
        expect(status).to_contain_text("Done · the red cube is in the box.")
        assert "Done · Done" not in page.content()
        labels = wait_until(
            lambda: len(studio.app.view.label_positions) == 4 and studio.app.view.label_positions,
            20,
            "four labels",
        )
        time.sleep(2.0)  # the software-rendered frame catches up
        canvas = canvas_box(page)
        boxes = {t: label_box(client, canvas, t, xyz) for t, xyz in labels.items()}
        for (a, ba), (b, bb) in itertools.combinations(boxes.items(), 2):
            assert not overlap(ba, bb), (a, ba, b, bb)
        shot(page, "newcomer-labels-after-done")
        start = np.array(s.scene.twin("red_cube").pose.position)
        assert s.cell.world.resting_in("red_cube") == "box"
        page.get_by_text("Files", exact=True).click()
        page.get_by_role("button", name="Reset scene").click()
        wait_until(
            lambda: np.allclose(s.twin_poses()["red_cube"].position, start, atol=0.01),
            30,
            "the red cube back where the scene file has it",
        )
        assert s.state.memory  # the task is kept
        expect(
            page.get_by_text(re.compile("scene is back as its file has it")).first
        ).to_be_visible()
        time.sleep(2.0)
        shot(page, "newcomer-reset-scene")


def test_the_newest_prompt_scrolls_into_view_and_the_webgl_notice_goes():
    with running_studio() as studio, chromium() as ctx:
        page, _client = open_studio(ctx, studio, dismiss=False)
        s = studio.session
        notice = page.locator("[class*='Notification-root']", has_text="Software WebGL")
        notice.first.wait_for(state="hidden", timeout=30_000)  # closed by the page, once
        page.get_by_text("Files", exact=True).click()
        page.get_by_text("Study", exact=True).click()
        start_over = page.get_by_role("button", name="Start over")
        start_over.scroll_into_view_if_needed()
        page.mouse.move(150, 400)
        page.mouse.wheel(0, 3000)  # the panel scrolled to its bottom, as after pressing it
        start_over.click()
        wait_until(lambda: "start over" in s.prompt.lower(), 20, "the start over")
        time.sleep(1.0)
        expect(command_box(page)).not_to_be_in_viewport()
        studio.app.submit("say", "pick the cube")  # e.g. from a second browser
        wait_until(lambda: s.dialogue_state == "Confirm", 20, "a Confirm")
        expect(page.get_by_role("button", name="Yes")).to_be_in_viewport(timeout=10_000)
        shot(page, "newcomer-scrolled-to-prompt")
