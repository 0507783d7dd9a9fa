"""Recording in a real browser: a Playwright session replays exactly; a killed server keeps it.

Also the page fixes found at 1280×800: the active Mode button is marked, and
``Run task`` / ``Stop`` are on screen without scrolling.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from conftest_browser import (
    ARTIFACTS,
    VIEWPORT,
    canvas_box,
    chromium,
    command_box,
    download,
    open_studio,
    project,
    running_studio,
    screenshot,
    wait_until,
)

from studio import __version__
from studio.formats.recording import Recorder, header, read_recording
from studio.formats.script import parse_script
from studio.scene import load_scene

pytestmark = [pytest.mark.browser, pytest.mark.timeout(300)]

SENTENCE = "robot, could you pick this and place it inside the box"
DATA = Path(__file__).parents[1] / "data" / "recordings"


def click_twin(page, client, session, twin_id: str) -> None:
    twin = session.scene.twin(twin_id)
    x, y = project(client, canvas_box(page), (*twin.position[:2], twin.top_z))
    page.mouse.click(x, y)


def comparable(task):
    if isinstance(task, dict):
        return {k: comparable(v) for k, v in task.items() if k != "time"}
    if isinstance(task, list):
        return [comparable(v) for v in task]
    return round(task, 4) if isinstance(task, float) else task


def test_a_session_taught_in_chromium_replays_to_the_same_task_and_outcome(tmp_path):
    scene = load_scene()
    first = header(
        scene.name, scene.content_hash, str(scene.path), __version__, "kinematic", "B01", "browser"
    )
    recorder = Recorder(tmp_path, first)
    with running_studio(recorder=recorder) as studio, chromium() as ctx:
        page, client = open_studio(ctx, studio)
        s = studio.session
        command_box(page).fill(SENTENCE)
        page.get_by_role("button", name="Send").click()
        wait_until(lambda: any("pick this" in t.text for t in s.transcript), 20, "the sentence")
        click_twin(page, client, s, "red_cube")
        wait_until(lambda: s.dialogue_state == "Confirm", 20, "a Confirm prompt")
        while s.dialogue_state == "Confirm":
            n = s.confirmations
            page.get_by_role("button", name="Yes").click()
            wait_until(lambda n=n: s.confirmations > n, 20, "the Yes to arrive")
            time.sleep(0.5)
        wait_until(lambda: s.dialogue_state == "Execute", 20, "Execute")
        page.get_by_role("button", name="Run task").click()
        outcome = wait_until(lambda: s.execution_outcome, 90, "the execution to finish")
        assert outcome["status"] == "success"
        got = tmp_path / "downloaded.jsonl"
        downloaded = download(page, "Study", "Download recording", got, 30)
        so_far = read_recording(got)  # the session so far, as a person hands it over
        assert downloaded.suggested_filename == recorder.path.name
        assert [e.kind for e in so_far.events][:2] == ["say", "point"] and not so_far.complete
        time.sleep(0.5)
    ARTIFACTS.mkdir(exist_ok=True)  # kept: tests/data/recordings/ holds one such recording
    shutil.copy(recorder.path, ARTIFACTS / "browser-session.jsonl")
    rec = read_recording(recorder.path)
    assert rec.complete and rec.outcome["execution"]["status"] == "success"
    kinds = [e.kind for e in rec.events]
    assert kinds[0] == "say" and "point" in kinds and "confirm" in kinds and kinds[-1] == "press"
    point = next(e for e in rec.events if e.kind == "point")
    assert set(point.value) == {"origin", "direction"} and point.hit == "red_cube"
    # replayed by the command a person would use: scene and back end from the header
    out = tmp_path / "replayed.json"
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "run", str(recorder.path), "--result", str(out)],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr
    replayed = json.loads(out.read_text())
    assert replayed["state"] == rec.outcome["state"] == "Done"
    assert comparable(replayed["task"]) == comparable(rec.outcome["task"])
    assert replayed["execution"]["status"] == rec.outcome["execution"]["status"]
    assert replayed["execution"]["placed_in"] == rec.outcome["execution"]["placed_in"] == "box"


def test_the_active_mode_is_marked_and_run_is_visible_at_1280x800():
    with running_studio() as studio, chromium() as ctx:
        page, _ = open_studio(ctx, studio)
        assert page.viewport_size == VIEWPORT
        for name in ("Run task", "Stop"):
            box = page.get_by_role("button", name=name).bounding_box()
            assert box is not None and box["y"] >= 0, name
            assert box["y"] + box["height"] <= VIEWPORT["height"], (
                f"{name} is below the fold: {box}"
            )

        def colours() -> tuple[str, str]:
            return tuple(
                page.get_by_role("button", name=n, exact=True).evaluate(
                    "b => getComputedStyle(b).backgroundColor"
                )
                for n in ("Teach-in", "Joint action")
            )

        teach, joint = colours()
        assert teach != joint  # the two Mode buttons no longer look the same
        page.get_by_role("button", name="Joint action", exact=True).click()
        wait_until(lambda: studio.joint.active, 20, "the joint-action mode")
        wait_until(lambda: colours() == (joint, teach), 20, "the marks to swap")
        title = page.get_by_text(re.compile("Joint action · behavioral dynamics"))
        title.wait_for(timeout=20_000)
        assert not page.get_by_text(re.compile("Teach-in Studio ·")).is_visible()
        screenshot(page, "browser-joint-mode-marked")


def _serve(folder: Path, env: dict[str, str]) -> tuple[subprocess.Popen, str]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "serve", "--robot", "kinematic", "--port", "0",
         "--record", str(folder), "--participant", "K01", "--condition", "kill"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    url = None
    for _ in range(5):
        line = proc.stdout.readline()
        if (found := re.search(r"http://\S+", line)) is not None:
            url = found.group(0)
        if line.startswith("recording this session to"):
            break
    assert url is not None, proc.stderr.read()
    return proc, url


def test_a_killed_server_keeps_the_events_and_a_restart_appends_a_recording(tmp_path):
    env = {**os.environ, "TEACHIN_CACHE": str(tmp_path / "cache")}
    folder = tmp_path / "recordings"
    proc, url = _serve(folder, env)
    try:
        with chromium() as ctx:
            page = ctx.new_page()
            page.goto(url)
            page.get_by_role("button", name="Send").wait_for(timeout=60_000)
            command_box(page).fill("pick the red cube")
            page.get_by_role("button", name="Send").click()
            (path,) = wait_until(lambda: list(folder.glob("*.jsonl")), 20, "the recording")
            wait_until(lambda: "Do you mean" in path.read_text(), 30, "the reply in the recording")
            proc.send_signal(signal.SIGKILL)  # no clean shutdown: only what was flushed survives
            proc.wait(timeout=20)
    finally:
        if proc.poll() is None:
            proc.kill()
    killed = read_recording(path)
    assert not killed.complete and killed.info["participant"] == "K01"
    assert [(e.kind, e.value) for e in killed.events] == [("say", "pick the red cube")]
    assert parse_script(path.read_text())  # it replays as it is
    before = path.read_bytes()
    proc, url = _serve(folder, env)  # the same folder again
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 0
    files = sorted(folder.glob("*.jsonl"))
    assert len(files) == 2 and path in files and path.read_bytes() == before
    (new,) = [f for f in files if f != path]
    assert read_recording(new).complete  # a clean stop writes the outcome line
