"""The joint-action mode in a real browser: drag the hand gizmo, the model's co-actor follows.

Debian's Chromium (software WebGL) is driven by Playwright against the standalone
server of ``python -m studio.joint.view`` (its ``serve``), run in this process so the
test reads the model's state directly. The gizmo's arrows are found on screen by
projecting their world positions with the camera the browser reports to the server.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
import viser.transforms as tf

from studio.joint.view import JointActionMode, serve
from studio.joint.view_scene import GIZMO_SCALE, HAND_HEIGHT

pytestmark = pytest.mark.browser

CHROMIUM = Path("/usr/bin/chromium")
ARTIFACTS = Path(__file__).resolve().parents[2] / "artifacts"
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]
VIEWPORT = {"width": 1280, "height": 800}
#: How far each drag moves the hand along its arrow (m).
DRAG = 0.3


@pytest.fixture(scope="module")
def joint_server():
    server, mode = serve(port=0)
    yield server, mode
    mode.close()
    server.stop()


@pytest.fixture(scope="module")
def page(joint_server, tmp_path_factory):
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} is missing: apt-get install -y chromium (browser tests need it)")
    from playwright.sync_api import sync_playwright

    server, _ = joint_server
    with sync_playwright() as p:
        ctx = p.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium")),
            executable_path=str(CHROMIUM),
            headless=False,
            args=FLAGS,
            viewport=VIEWPORT,
        )
        pg = ctx.new_page()
        pg.goto(f"http://127.0.0.1:{server.get_port()}")
        pg.wait_for_selector("canvas", timeout=60_000)
        pg.get_by_text("Reset the task").wait_for(timeout=60_000)
        _close_software_webgl_notice(pg)
        time.sleep(4.0)  # software rendering: the first full frame takes seconds
        yield pg
        ctx.close()


def _close_software_webgl_notice(pg) -> None:
    """viser warns about software WebGL in a notification; it may cover the scene."""
    notice = pg.get_by_text("Software WebGL rendering detected")
    try:
        notice.wait_for(timeout=15_000)
    except Exception:  # not shown (hardware WebGL): nothing to close
        return
    pg.locator(".mantine-Notification-root button").first.click()


def _camera(server):
    deadline = time.monotonic() + 30.0
    while time.monotonic() < deadline:
        clients = list(server.get_clients().values())
        if clients:
            return clients[0].camera
        time.sleep(0.1)
    pytest.fail("the browser never connected to the viser server")


def _to_pixels(server, pg, world: np.ndarray) -> tuple[float, float]:
    """Page pixel of a world point (viser's camera: OpenCV, +z forward, +y down, vertical fov)."""
    cam = _camera(server)
    box = pg.locator("canvas").first.bounding_box()
    rot = tf.SO3(np.asarray(cam.wxyz, float))
    x, y, z = rot.inverse().apply(np.asarray(world, float) - np.asarray(cam.position, float))
    assert z > 0, "the point is behind the camera"
    focal = box["height"] / 2 / np.tan(cam.fov / 2)
    return box["x"] + box["width"] / 2 + focal * x / z, box["y"] + box["height"] / 2 + focal * y / z


def _drag_arrow(server, pg, mode: JointActionMode, axis: int, distance: float) -> None:
    """Grab the gizmo's model-x (0) or model-y (1) arrow near its tip and pull it."""
    hand = np.array(mode.hand_handle.position[:2], float)
    along = np.eye(2)[axis]
    grab = hand + along * 0.8 * GIZMO_SCALE
    start = _to_pixels(server, pg, mode.frame.to_world(grab, HAND_HEIGHT))
    end = _to_pixels(server, pg, mode.frame.to_world(grab + along * distance, HAND_HEIGHT))
    pg.mouse.move(*start)
    pg.mouse.down()
    pg.mouse.move(*end, steps=15)
    pg.mouse.up()


def _wait_for_coactor(mode: JointActionMode, before: tuple[float, float], timeout: float = 10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        now = mode.state().coactor
        if np.hypot(now[0] - before[0], now[1] - before[1]) > 0.02:
            time.sleep(0.5)  # let the last throttled gizmo update land
            return mode.state().coactor
        time.sleep(0.1)
    return mode.state().coactor


@pytest.mark.parametrize("axis", [0, 1], ids=["towards-robot", "across-table"])
def test_dragging_the_hand_gizmo_moves_the_models_coactor(joint_server, page, axis):
    server, mode = joint_server
    before = mode.state().coactor
    distance = DRAG if axis == 0 else -0.2  # across: from the centre line towards one side
    _drag_arrow(server, page, mode, axis, distance)
    after = _wait_for_coactor(mode, before)
    moved = np.subtract(after, before)
    expected = np.eye(2)[axis] * distance
    assert np.linalg.norm(moved) > 0.02, f"the co-actor did not move: {before} -> {after}"
    # the hand follows the mouse along the grabbed arrow and not sideways
    assert moved[axis] == pytest.approx(expected[axis], abs=0.04)
    assert abs(moved[1 - axis]) < 0.01
    # the model saw the hand where the browser put the gizmo
    assert after == pytest.approx(tuple(mode.hand_handle.position[:2]), abs=1e-5)
    ARTIFACTS.mkdir(exist_ok=True)
    page.screenshot(path=str(ARTIFACTS / f"joint_browser_{axis}.png"))


def test_the_robot_keeps_working_while_watched(joint_server, page):
    """The server keeps stepping in real time with a browser attached; the arm follows."""
    _, mode = joint_server
    t0 = mode.state().time
    time.sleep(2.0)
    assert mode.state().time - t0 == pytest.approx(2.0, abs=0.5)
    assert np.linalg.norm(mode.tcp_position() - mode.tcp_goal()) < 1e-3
    ARTIFACTS.mkdir(exist_ok=True)
    shot = ARTIFACTS / "joint_browser.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 10_000
