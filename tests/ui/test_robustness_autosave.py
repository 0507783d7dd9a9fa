"""Issue 14, items 1-4 and 9: nothing taught is lost by a restart, a SIGKILL, a second
studio on the same scene, a wrong ``--autosave`` file, or an autosave folder that vanishes.

Real ``studio serve`` processes (kinematic arm: no pybullet start-up) against a private
cache folder (``TEACHIN_CACHE``)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import viser
from cells import new_session

from studio.cli.serve import default_autosave
from studio.engine.session import Session
from studio.ui.app import StudioApp

URL_LINE = "Teach-in Studio ("


def teach(s: Session) -> None:
    s.say("pick the red cube and put it in the box")
    s.advance(1.5)
    while s.dialogue_state == "Confirm":
        t = 0.0
        while s.busy and t < 30:
            s.advance(1 / 30)
            t += 1 / 30
        s.confirm(True)
    assert s.docs.params_json()["object"] == "red_cube"


@pytest.fixture()
def taught_autosave(scene, tmp_path):
    """A cache folder whose default autosave of the work bench holds a taught task."""
    cache = tmp_path / "cache"
    cache.mkdir()
    s = new_session(scene)
    try:
        teach(s)
        path = cache / "autosave-workbench.json"
        s.save_autosave(path)
    finally:
        s.cell.close()
    return cache, path


class Served:
    """A ``studio serve`` process, started and waited for until it prints its URL."""

    def __init__(self, cache: Path, *args: str) -> None:
        env = {**os.environ, "TEACHIN_CACHE": str(cache)}
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "studio.cli",
                "serve",
                "--port",
                "0",
                "--robot",
                "kinematic",
                *args,
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
            env=env,
        )
        self.lines: list[str] = []
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline()
            if not line:
                break
            self.lines.append(line.rstrip())
            if line.startswith("autosaving"):
                return
        self.stop()
        raise AssertionError(f"studio serve did not start: {self.lines} {self.proc.stderr.read()}")

    @property
    def autosave(self) -> Path:
        line = next(x for x in self.lines if x.startswith("autosaving the taught task to "))
        return Path(line.split(" to ", 1)[1].split(" (resume", 1)[0])

    def stop(self, sig: int = signal.SIGINT) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(5)


def test_a_plain_restart_keeps_and_resumes_the_taught_task(taught_autosave):
    cache, path = taught_autosave
    before = path.read_text()
    first = Served(cache)
    try:
        assert any(line.startswith("resumed the taught task from") for line in first.lines)
        assert first.autosave == path
        time.sleep(7)  # the old ticker overwrote it with an empty session within 6 s
        assert path.read_text() == before
    finally:
        first.stop()
    assert path.read_text() == before
    assert json.loads(path.read_text())["memory"]["object"] == "red_cube"


def test_sigkill_then_restart_keeps_the_task_and_the_lock_goes_with_the_process(
    taught_autosave,
):
    cache, path = taught_autosave
    before = path.read_text()
    first = Served(cache)
    first.stop(signal.SIGKILL)
    again = Served(cache)  # the kernel dropped the dead studio's lock: slot 1 again
    try:
        assert again.autosave == path
        assert any(line.startswith("resumed") for line in again.lines)
        assert path.read_text() == before
    finally:
        again.stop()


def test_two_studios_on_one_scene_never_share_an_autosave(taught_autosave):
    cache, path = taught_autosave
    before = path.read_text()
    first = Served(cache)
    try:
        second = Served(cache)
        try:
            assert second.autosave != first.autosave
            assert second.autosave.name == "autosave-workbench-2.json"
            assert not any(line.startswith("resumed") for line in second.lines)
            env = {**os.environ, "TEACHIN_CACHE": str(cache)}
            proc = subprocess.run(
                [
                    sys.executable,
                    "-m",
                    "studio.cli",
                    "serve",
                    "--port",
                    "0",
                    "--robot",
                    "kinematic",
                    "--autosave",
                    str(path),
                ],
                capture_output=True,
                text=True,
                timeout=90,
                env=env,
            )
            assert proc.returncode == 2 and "another studio is autosaving to it" in proc.stderr
        finally:
            second.stop()
    finally:
        first.stop()
    assert path.read_text() == before


def _serve_once(cache: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "TEACHIN_CACHE": str(cache)}
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", "serve", "--port", "0", "--robot", "kinematic", *args],
        capture_output=True,
        text=True,
        timeout=90,
        env=env,
    )


def test_autosave_refuses_a_task_file_a_corrupt_file_and_a_folder_and_changes_nothing(
    tmp_path,
):
    task = tmp_path / "task.json"
    task.write_text(json.dumps({"format": "teachin-task/1", "parameters": {}}))
    corrupt = tmp_path / "corrupt.json"
    corrupt.write_text('{"memory": {')
    folder = tmp_path / "folder"
    folder.mkdir()
    for target, why in (
        (task, "not a teachin-autosave/1 file"),
        (corrupt, "not valid JSON"),
        (folder, "is a folder"),
    ):
        before = sorted(p.name for p in tmp_path.rglob("*"))
        text = target.read_text() if target.is_file() else None
        proc = _serve_once(tmp_path / "cache", "--autosave", str(target))
        assert proc.returncode == 2 and why in proc.stderr and "Traceback" not in proc.stderr
        assert "resumed" not in proc.stdout
        if text is not None:
            assert target.read_text() == text
        assert sorted(p.name for p in tmp_path.rglob("*") if "cache" not in p.parts) == [
            n for n in before if n != "cache"
        ]


def test_a_corrupt_default_autosave_is_kept_and_the_next_slot_is_used(tmp_path):
    cache = tmp_path / "cache"
    cache.mkdir()
    (cache / "autosave-workbench.json").write_text("garbage")
    served = Served(cache)
    try:
        assert served.autosave.name == "autosave-workbench-2.json"
    finally:
        served.stop()
    assert (cache / "autosave-workbench.json").read_text() == "garbage"
    assert "leaving it as it is" in served.proc.stderr.read()


def test_a_scene_name_cannot_put_the_autosave_outside_the_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("TEACHIN_CACHE", str(tmp_path / "cache"))
    for name in ("x/../../../escaped", "../../etc/passwd", "..", "/abs/olute", "a\\..\\b"):
        path = default_autosave(name)
        assert path.parent == tmp_path / "cache", (name, path)
        assert path.resolve().is_relative_to((tmp_path / "cache").resolve())


def test_a_failed_autosave_write_is_said_once_and_the_studio_keeps_serving(scene, tmp_path, capsys):
    folder = tmp_path / "gone"
    folder.mkdir()
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = new_session(scene)
    app = StudioApp(session, server, autosave=folder / "a.json")
    reports: list[str] = []
    assert app.autosave is not None
    app.autosave.report = reports.append
    try:
        app.publish()
        assert not (folder / "a.json").exists()  # opening the studio writes nothing
        folder.rmdir()
        with session.lock:
            teach(session)
        for _ in range(30):  # the streamer's ticks: each one would have raised before
            session.advance(1 / 30)
            app.publish()
            time.sleep(0.02)
        assert len(reports) == 1 and "cannot autosave" in reports[0]
        assert app.snapshot() is not None  # the streamer still reads the session
        folder.mkdir()
        time.sleep(app.autosave.RETRY_S + 0.1)
        app.publish()
        assert json.loads((folder / "a.json").read_text())["memory"]["object"] == "red_cube"
        assert "works again" in reports[-1]
    finally:
        app.close()
        server.stop()
        session.cell.close()


@pytest.mark.browser
def test_a_vanished_autosave_folder_does_not_freeze_a_real_studio_in_a_real_browser(tmp_path):
    """``studio serve`` in its own process; Chromium types; the autosave's folder is gone."""
    import shutil

    from conftest_browser import chromium, command_box, dismiss_software_webgl_notice

    folder = tmp_path / "saves"
    folder.mkdir()
    served = Served(tmp_path / "cache", "--autosave", str(folder / "a.json"))
    try:
        url = next(x for x in served.lines if "Teach-in Studio (" in x).split(" at ", 1)[1]
        shutil.rmtree(folder)
        with chromium() as context:
            page = context.new_page()
            page.goto(url)
            page.get_by_role("button", name="Send").wait_for(timeout=60_000)
            dismiss_software_webgl_notice(page)
            command_box(page).fill("pick the red cube and put it in the box")
            page.get_by_role("button", name="Send").click()
            # the panels still update: the robot's question reaches the page
            page.get_by_text("Do you mean the red cube?").first.wait_for(timeout=30_000)
            page.get_by_role("button", name="Yes").first.click()  # O taught: a write is due
            page.get_by_text("cannot autosave", exact=False).first.wait_for(
                state="attached", timeout=30_000
            )
            command_box(page).fill("status")
            page.get_by_role("button", name="Send").click()
            page.get_by_text("I know destination").first.wait_for(timeout=30_000)  # still live
            folder.mkdir()
            deadline = time.monotonic() + 30
            while not (folder / "a.json").exists() and time.monotonic() < deadline:
                time.sleep(0.2)
            saved = json.loads((folder / "a.json").read_text())
            assert saved["memory"]["object"] == "red_cube"
    finally:
        served.stop()
    err = served.proc.stderr.read()
    assert err.count("cannot autosave") == 1 and "Traceback" not in err, err[-3000:]
