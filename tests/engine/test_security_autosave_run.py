"""A running program survives a kill -9 at any step (issue 22, defect 1).

``ProgramTeaching.start`` moved the steps into ``run`` and the autosave kept only
``program.steps``: killed during step 1 of 3, the studio came back with every
later step gone. The autosave now holds the whole program in every state; a
restart resumes at the step that was running, says so, and runs nothing.

The in-process test saves at each step as the studio's ticker would; the
browser test kills a real ``studio serve`` (kinematic arm) with SIGKILL while
each step of a 3-step program runs, started from the Run button in Chromium.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from cells import new_session, settle

from studio.engine.session import Session
from studio.formats.autosave import read_autosave

SENTENCE = "put the red cube in the box and the blue cube in the tray and the ball in the box"
STEPS = 3


def teach_three(s: Session) -> None:
    s.say(SENTENCE)
    for _ in range(12):
        if s.dialogue_state != "Confirm":
            break
        settle(s)
        s.confirm(True)
    program = s.docs.export_program_json()
    assert program is not None and len(program["steps"]) == STEPS, s.transcript[-3:]


def run_until_step(s: Session, step: int) -> None:
    s.run_task()
    for _ in range(30 * 240):
        if s.program.running == step - 1 and s.executor.execution is not None:
            return
        s.advance(1 / 30)
    raise AssertionError(f"step {step} never ran")


@pytest.mark.parametrize("step", [1, 2, 3])
def test_the_autosave_of_a_running_program_resumes_at_the_running_step(scene, tmp_path, step):
    s = new_session(scene)
    try:
        teach_three(s)
        run_until_step(s, step)
        s.save_autosave(tmp_path / "a.json")  # what the ticker writes, the moment of the kill
    finally:
        s.cell.close()
    doc = json.loads((tmp_path / "a.json").read_text())
    assert doc["interrupted"] == {"step": step, "steps": STEPS}
    assert len(doc["completed_tasks"]) == step - 1
    assert len(doc.get("program_steps", [])) == STEPS - step
    again = new_session(scene)
    try:
        again.resume(read_autosave(tmp_path / "a.json", scene))
        said = [t.text for t in again.transcript if t.who == "robot"]
        assert any(f"step {step} of {STEPS} was running" in t for t in said), said
        left = again.docs.export_program_json()
        steps = left["steps"] if left else [again.docs.export_task_json()]
        assert len(steps) == STEPS - step + 1
        for _ in range(90):
            again.advance(1 / 30)
        assert again.executor.execution is None and again.program.running is None  # nothing ran
        assert again.dialogue_state == "Execute"
    finally:
        again.cell.close()


class Served:
    """``studio serve`` on an autosave (kinematic arm), waited for until it prints its URL."""

    def __init__(self, autosave: Path, cache: Path) -> None:
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "studio.cli", "serve", "--port", "0", "--robot", "kinematic",
             "--autosave", str(autosave), "--no-record"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
            env={**os.environ, "TEACHIN_CACHE": str(cache)},
        )  # fmt: skip
        self.lines: list[str] = []
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = self.proc.stdout.readline() if self.proc.stdout else ""
            if not line:
                break
            self.lines.append(line.rstrip())
            if line.startswith("autosaving"):
                return
        self.kill()
        raise AssertionError(f"studio serve did not start: {self.lines}")

    @property
    def url(self) -> str:
        line = next(x for x in self.lines if "http://" in x)
        return "http://" + line.split("http://", 1)[1].split()[0].rstrip(")")

    def kill(self) -> None:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGKILL)
            self.proc.wait(10)


def saved(path: Path) -> dict:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


@pytest.mark.browser
@pytest.mark.timeout(900)
def test_kill_9_during_each_step_of_a_real_studio_serve_loses_no_step(scene, tmp_path):
    from conftest_browser import chromium, dismiss_software_webgl_notice, wait_until

    s = new_session(scene)
    try:
        teach_three(s)
        taught = tmp_path / "taught.json"
        s.save_autosave(taught)
    finally:
        s.cell.close()
    with chromium() as ctx:
        page = ctx.pages[0] if ctx.pages else ctx.new_page()
        for step in (1, 2, 3):
            autosave = tmp_path / f"a{step}.json"
            autosave.write_text(taught.read_text())
            first = Served(autosave, tmp_path / "cache")
            try:
                page.goto(first.url)
                run = page.get_by_role("button", name="Run task")
                run.wait_for(timeout=90_000)
                dismiss_software_webgl_notice(page, 3)
                run.click()
                wait_until(
                    lambda a=autosave, k=step: saved(a).get("interrupted", {}).get("step") == k,
                    240, f"step {step} running",
                )  # fmt: skip
            finally:
                first.kill()  # SIGKILL: no handler, no last write
            at_kill = saved(autosave)
            assert at_kill["interrupted"] == {"step": step, "steps": STEPS}
            again = Served(autosave, tmp_path / "cache")
            try:
                page.goto(again.url)
                page.get_by_text(f"step {step} of {STEPS} was running").first.wait_for(
                    timeout=90_000
                )
                time.sleep(3.0)  # nothing may start by itself
                now = saved(autosave)  # untouched, or rewritten by a studio not running
                assert now == at_kill or "interrupted" not in now, now
                assert len(now.get("program_steps", [])) == STEPS - step
                assert len(now["completed_tasks"]) == step - 1
                assert now["memory"]["object"] == at_kill["memory"]["object"]
            finally:
                again.kill()
