"""Browser-test support: a running studio, Debian's Chromium through Playwright, page helpers.

Imported by ``tests/ui/test_browser.py`` and ``bench/ui_stream.py`` (not a pytest
conftest, so the fast suite never pays for it). Chromium is the system one at
``/usr/bin/chromium``; Playwright never downloads a browser. A missing Chromium
is a failure with a clear message, not a skip: CI installs it.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import viser
from cells import new_session
from waiting import wait_until  # noqa: F401  (the browser tests import it from here)

ROOT = Path(__file__).resolve().parent.parent
ARTIFACTS = ROOT / "artifacts"
CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_FLAGS = [
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]  # fmt: skip
VIEWPORT = {"width": 1280, "height": 800}
COMMAND_XPATH = "//label[normalize-space(.)='Command']/ancestor::div[.//input][1]//input"


def require_chromium() -> Path:
    if not CHROMIUM.exists():
        raise RuntimeError(
            f"{CHROMIUM} not found: install Debian's Chromium (apt-get install -y chromium); "
            "the browser tests never download one"
        )
    return CHROMIUM


@dataclass
class RunningStudio:
    """A studio on a real session, served on a free local port, with its threads running."""

    app: Any
    server: viser.ViserServer
    joint: Any = None
    switch: Any = None

    @property
    def session(self) -> Any:
        return self.app.session

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.server.get_port()}"


@contextmanager
def running_studio(
    scene: Any | None = None, autosave: Path | None = None, recorder: Any | None = None
) -> Iterator[RunningStudio]:
    from studio.scene import load_scene
    from studio.ui.modes import build_studio

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = new_session(scene or load_scene())
    app, joint, switch = build_studio(session, server, autosave=autosave, recorder=recorder)
    app.start()
    try:
        yield RunningStudio(app, server, joint, switch)
    finally:
        joint.close()
        app.close()
        server.stop()
        session.cell.close()


@contextmanager
def chromium(extra_args: tuple[str, ...] = ()) -> Iterator[Any]:
    """A fresh headless Chromium (its own profile dir), as a Playwright persistent context;
    ``extra_args`` are more command-line flags (a fake microphone, say)."""
    with chromiums(1, extra_args) as contexts:
        yield contexts[0]


def fake_microphone(wav: Path) -> tuple[str, ...]:
    """Chromium's flags for a microphone that plays ``wav`` (in a loop) and is always allowed."""
    return (
        "--use-fake-device-for-media-stream",
        "--use-fake-ui-for-media-stream",
        f"--use-file-for-fake-audio-capture={wav}",
    )


@contextmanager
def chromiums(count: int, extra_args: tuple[str, ...] = ()) -> Iterator[list[Any]]:
    """``count`` separate Chromium processes (one Playwright: its sync API cannot be nested)."""
    from playwright.sync_api import sync_playwright

    exe = require_chromium()
    profiles = [tempfile.mkdtemp(prefix="teachin-chromium-") for _ in range(count)]
    with sync_playwright() as pw:
        contexts = [
            pw.chromium.launch_persistent_context(
                profile,
                executable_path=str(exe),
                headless=False,
                args=[*CHROMIUM_FLAGS, *extra_args],
                viewport=VIEWPORT,
                accept_downloads=True,
            )
            for profile in profiles
        ]
        try:
            yield contexts
        finally:
            for context in contexts:
                context.close()
            for profile in profiles:
                shutil.rmtree(profile, ignore_errors=True)


def open_studio(
    context: Any, studio: RunningStudio, known: int = 0, dismiss: bool = True
) -> tuple[Any, viser.ClientHandle]:
    """Open the page; return it and the server's handle of its client once its camera arrived.
    ``dismiss=False`` leaves viser's software-WebGL notice to the page's own script."""
    page = (
        context.pages[0]
        if context.pages and context.pages[0].url == "about:blank"
        else context.new_page()
    )
    page.goto(studio.url)
    client = wait_until(lambda: _newest_client(studio.server, known), 60, "the page to connect")
    wait_until(lambda: _has_camera(client), 60, "the page's camera")
    page.locator("canvas").first.wait_for(timeout=60_000)
    page.get_by_role("button", name="Send").wait_for(timeout=60_000)
    if dismiss:
        dismiss_software_webgl_notice(page)
    return page, client


def _newest_client(server: viser.ViserServer, known: int) -> viser.ClientHandle | None:
    clients = server.get_clients()
    return clients[max(clients)] if len(clients) > known else None


def _has_camera(client: viser.ClientHandle) -> bool:
    try:
        return client.camera.fov > 0
    except Exception:  # noqa: BLE001 - no camera message yet
        return False


def dismiss_software_webgl_notice(page: Any, timeout_s: float = 8.0) -> bool:
    """viser warns about software rendering; close it so it cannot cover the scene."""
    notice = page.locator(".mantine-Notification-root", has_text="Software WebGL")
    try:
        notice.first.wait_for(timeout=timeout_s * 1000)
    except Exception:  # noqa: BLE001 - no notice shown in this browser
        return False
    # the notice may re-render (another notice arrives, an upload's) and detach its button
    # mid-click: retry briefly until it is gone rather than wait out Playwright's 30 s
    deadline = time.monotonic() + timeout_s
    while notice.count() and time.monotonic() < deadline:
        try:
            notice.first.locator("button").first.click(timeout=2000)
        except Exception:  # noqa: BLE001 - detached or gone; look again
            time.sleep(0.2)
    return notice.count() == 0


def command_box(page: Any) -> Any:
    return page.locator(f"xpath={COMMAND_XPATH}")


def canvas_box(page: Any) -> dict[str, float]:
    """The bounding box of the 3D canvas (the largest canvas on the page)."""
    boxes = [b for b in (c.bounding_box() for c in page.locator("canvas").all()) if b]
    return max(boxes, key=lambda b: b["width"] * b["height"])


def project(client: viser.ClientHandle, box: dict[str, float], point: Any) -> tuple[float, float]:
    """World point -> page pixels with the camera the server sees (OpenCV: +z forward, +y down)."""
    cam = client.camera
    rot = viser.transforms.SO3(np.asarray(cam.wxyz, float))
    p = rot.inverse().apply(np.asarray(point, float) - np.asarray(cam.position, float))
    if p[2] <= 0:
        raise AssertionError(f"{point} is behind the camera")
    f = (box["height"] / 2.0) / np.tan(cam.fov / 2.0)
    return box["x"] + box["width"] / 2.0 + f * p[0] / p[2], box["y"] + box["height"] / 2.0 + f * p[
        1
    ] / p[2]


def screenshot(page: Any, name: str) -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    path = ARTIFACTS / f"{name}.png"
    page.screenshot(path=str(path))
    return path


def send(page: Any, session: Any, text: str, state: str = "Confirm") -> None:
    """Type into Command, press Send, wait for the dialogue to reach ``state``."""
    command_box(page).fill(text)
    page.get_by_role("button", name="Send").click()
    wait_until(lambda: session.dialogue_state == state, 20, f"the dialogue in {state}")


def answer_yes_until_execute(page: Any, session: Any) -> int:
    """Press Yes on each Confirm prompt; returns how many were answered."""
    start = session.confirmations
    while session.dialogue_state == "Confirm" and session.confirmations - start < 4:
        wanted = session.confirmations + 1
        page.get_by_role("button", name="Yes").click()
        wait_until(lambda n=wanted: session.confirmations >= n, 20, "the Yes to arrive")
        time.sleep(0.3)
    return session.confirmations - start


def click_twin(page: Any, client: viser.ClientHandle, session: Any, twin_id: str) -> None:
    """Click the twin's top centre in the canvas, projected with the browser's own camera."""
    twin = session.scene.twin(twin_id)
    x, y = project(client, canvas_box(page), (*twin.position[:2], twin.top_z))
    page.mouse.click(x, y)


def download(page: Any, tab: str, button: str, to: Path, timeout_s: float = 60.0) -> Any:
    """Open the panel ``tab``, press ``button`` and save what the browser downloads to ``to``;
    Playwright's download (its ``suggested_filename``, say)."""
    page.get_by_text(tab, exact=True).click()
    with page.expect_download(timeout=timeout_s * 1000) as started:
        page.get_by_role("button", name=button).click()
    started.value.save_as(to)
    return started.value
