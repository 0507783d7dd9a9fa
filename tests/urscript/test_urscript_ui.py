"""The browser's Export URScript button: a real viser server (port 0), a real session."""

from __future__ import annotations

import pytest
from ui_app import teach_by_pointing

from studio.kinematic import kinematic_cell
from studio.urscript.dry_run import DryRun
from studio.urscript.parse import parse_script
from studio.urscript.segments import ProgramError


def test_the_button_is_disabled_until_a_task_is_taught_and_then_downloads_a_program(studio, scene):
    app = studio
    app.publish()
    assert app.panels.export_urscript.disabled
    assert app.files.download(None, "urscript") is None  # nothing taught yet
    teach_by_pointing(app)
    app.publish()
    assert not app.panels.export_urscript.disabled
    data = app.files.download(None, "urscript")
    assert (
        data is not None and "Exported *workbench-task.script*" in app.panels.files_status.content
    )
    text = data.decode()
    assert "# object: red_cube -> box" in text and "rq_move_and_wait(255)" in text
    cell = kinematic_cell(scene)
    assert DryRun(parse_script(text), cell, scene).run().status == "success"


def test_a_program_a_real_arm_must_not_run_is_refused_in_the_files_panel(studio, monkeypatch):
    app = studio
    teach_by_pointing(app)
    import studio.urscript.export as export

    def refuse(task, scene, ideal_cell):
        raise ProgramError("G: straight down to the grasp: cannot reach (0.550, -0.180, 0.025)")

    monkeypatch.setattr(export, "task_program", refuse)  # the panel's part: saying why
    assert app.files.download(None, "urscript") is None
    status = app.panels.files_status.content
    assert "URScript not exported" in status and "cannot reach" in status


@pytest.mark.browser
@pytest.mark.timeout(300)
def test_the_button_downloads_the_program_in_a_real_browser(tmp_path):
    from conftest_browser import (
        answer_yes_until_execute,
        chromium,
        download,
        open_studio,
        running_studio,
        send,
        wait_until,
    )

    with running_studio() as server, chromium() as ctx:
        page, _client = open_studio(ctx, server)
        s = server.session
        send(page, s, "pick the red cube and place it in the box")
        answer_yes_until_execute(page, s)
        wait_until(lambda: s.docs.export_task_json() is not None, 20, "a taught task")
        path = tmp_path / "task.script"
        download(page, "Files", "Export URScript", path)
        script = parse_script(path.read_text())
        assert script.header["object"][0].startswith("red_cube -> box")
        cell = kinematic_cell(s.scene)
        assert DryRun(script, cell, s.scene).run().status == "success"
