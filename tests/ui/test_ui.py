"""The browser studio without a browser: a real viser server (port 0), a real session.

viser runs a handle's callbacks when its value is set from Python (with
``client=None``); ``app.settle()`` then waits until those inputs reached the
session and publishes the result to the handles, so every assertion here is
about what a browser would be sent.
"""

from __future__ import annotations

import argparse
import json
import socket

import numpy as np
import pytest
import viser
from cells import new_session
from ui_app import SENTENCE, advance, point_at, teach_by_pointing

from studio.cli import serve as ui_cli
from studio.formats.taskfile import task_from_json
from studio.pose import DOWN_WXYZ, Pose
from studio.ui.panels import panel_model
from studio.ui.pointing_beam import FADE_S, HOLD_S, PointingBeam, beam_opacity, ray_hit
from studio.ui.view import camera_start


# ----- pure parts ---------------------------------------------------------------
def test_ray_hits_the_red_cube_top_and_the_table_elsewhere(scene):
    poses = {t.id: t.pose for t in scene.twins}
    cube = np.asarray(scene.twin("red_cube").position)
    hit = ray_hit(cube + (0, 0, 1.0), np.array([0, 0, -1.0]), scene, poses)
    assert hit is not None and abs(hit[2] - scene.twin("red_cube").top_z) < 1e-9
    empty = np.array([0.9, -0.2, 1.0])
    hit = ray_hit(empty, np.array([0, 0, -1.0]), scene, poses)
    assert hit is not None and abs(hit[2]) < 1e-9
    assert ray_hit(empty, np.array([0, 0, 1.0]), scene, poses) is None


def test_beam_fades_then_disappears(scene):
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        beam = PointingBeam(server, scene)
        beam.show(np.array([0.55, -0.18, 0.05]), now=0.0)
        assert beam.visible and beam.opacity == 1.0
        beam.tick(now=HOLD_S + FADE_S / 2)
        assert 0.3 < beam.opacity < 0.7
        beam.tick(now=HOLD_S + FADE_S + 0.1)
        assert not beam.visible
        assert beam_opacity(0.0) == 1.0 and beam_opacity(HOLD_S + FADE_S) == 0.0
    finally:
        server.stop()


def test_camera_starts_on_the_persons_side(scene):
    eye, look = camera_start(scene)
    assert eye[0] > scene.person_position[0] - 0.5 and eye[2] > 0.5
    assert abs(look[0] - 0.55) < 1e-9


def test_explicit_taken_port_is_an_error_else_the_next_free_one():
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        taken = sock.getsockname()[1]
        with pytest.raises(ui_cli.PortError, match=str(taken)):
            ui_cli.choose_port("127.0.0.1", taken)
        parser = argparse.ArgumentParser()
        ui_cli.add_arguments(parser)
        args = parser.parse_args(["--port", str(taken)])
        assert args.host == "127.0.0.1"
        assert ui_cli.run(args) == 2
    assert ui_cli.choose_port("127.0.0.1", None) >= ui_cli.DEFAULT_PORT


# ----- the studio driven through its handles ----------------------------------------
def test_teach_by_pointing_confirm_and_run_puts_the_cube_in_the_box(studio):
    app = studio
    app.panels.command.value = SENTENCE
    app.panels.send.value = True
    hit = point_at(app, "red_cube")
    assert hit is not None and app.beam.visible
    app.settle()
    assert app.panels.command.value == ""  # cleared for the next command
    s = app.session
    assert s.dialogue_state == "Confirm"
    assert app.panels.confirm_folder.visible
    assert app.view.highlighted == s.highlighted
    assert "Robot" in app.panels.log.content and "pick this" in app.panels.log.content
    for _ in range(4):
        if s.dialogue_state != "Confirm":
            break
        advance(app, 1.0)
        app.panels.yes.value = True
        app.settle()
    assert s.dialogue_state == "Execute"
    assert not app.panels.confirm_folder.visible
    assert "red_cube" in app.panels.task.content and "pointing" in app.panels.task.content
    assert {"destination"} <= set(app.view.ghost_labels)
    app.panels.run.value = True
    app.settle()
    assert app.panels.progress.visible
    for _ in range(40):
        advance(app, 1.0)
        if s.execution_outcome is not None:
            break
    assert s.execution_outcome["status"] == "success"
    assert s.cell.world.resting_in("red_cube") == "box"
    assert not app.panels.progress.visible


def test_enter_in_the_command_box_sends_too(studio):
    app = studio
    app.panels.command.value = "pick the blue cube"
    app.panels.command_form.submit()
    app.settle()
    assert any(t.who == "user" and "blue cube" in t.text for t in app.session.transcript)
    assert app.session.dialogue_state == "Confirm" and app.session.highlighted == "blue_cube"


def test_no_rejects_and_the_prompt_lists_candidates(studio):
    app = studio
    app.panels.command.value = "pick the cube"
    app.panels.send.value = True
    app.settle()
    s = app.session
    assert s.dialogue_state == "Confirm" and len(s.choices) >= 2
    assert "Candidates" in app.panels.confirm_text.content
    first = s.highlighted
    advance(app, 0.5)
    app.panels.no.value = True
    app.settle()
    assert s.highlighted != first


def test_export_import_and_autosave(studio, scene, tmp_path):

    app = studio
    assert app.files.download(None, "task") is None  # nothing taught yet
    teach_by_pointing(app)
    data = app.files.download(None, "task")
    task = task_from_json(json.loads(data), scene)
    assert task.to_json() == json.loads(data)
    chart = json.loads(app.files.export_bytes("statechart"))
    assert "states" in json.dumps(chart)
    before = app.session.docs.params_json()
    app.files.import_file(None, b'{"format": "teachin-task/1", "nonsense": true}')
    app.settle()
    assert "Import failed" in app.panels.files_status.content
    assert app.session.docs.params_json() == before
    app.files.import_file(None, data)
    app.settle()
    assert "imported" in app.panels.files_status.content
    assert app.session.docs.params_json()["object"] == "red_cube"
    saved = tmp_path / "autosave.json"
    assert saved.exists()
    resumed = new_session(scene)
    try:
        resumed.load_autosave(saved)
        assert resumed.docs.params_json()["object"] == before["object"]
        assert resumed.docs.params_json()["destination"] == before["destination"]
    finally:
        resumed.cell.close()


def test_guided_arm_follows_the_gizmo_and_stays_when_unreachable(studio):
    app = studio
    s = app.session
    start = s.robot_state().tcp
    target = Pose((0.6, 0.1, 0.3), DOWN_WXYZ)
    app.guide(target, "update")
    app.guide(target, "end")
    app.settle()
    dp, _ = s.robot_state().tcp.distance(target)
    assert dp < 2e-3 and dp < start.distance(target)[0]
    assert app.gizmo.follow(s.robot_state().tcp) in (True, False)
    far = Pose((3.0, 0.0, 0.3), DOWN_WXYZ)
    app.gizmo.dragging = True
    app.guide(far, "update")
    app.settle()
    assert "can't reach" in s.transcript[-1].text
    assert s.robot_state().tcp.distance(target)[0] < 2e-3  # stayed at the last reachable pose
    app.gizmo.dragging = False
    app.publish()
    assert app.gizmo.pose().distance(s.robot_state().tcp)[0] < 2e-3  # snapped back to the real TCP


def test_teach_current_pose_button_and_ghosts(studio):
    app = studio
    teach_by_pointing(app)
    app.guide(Pose((0.55, -0.18, 0.2), DOWN_WXYZ), "end")
    app.panels.teach_pose.value = "pregrasp"
    app.settle()
    s = app.session
    assert s.docs.provenance_json()["pregrasp"]["modality"] == "guiding"
    assert "pregrasp" in app.view.ghost_labels
    assert "guiding" in panel_model(s).task


def test_reset_button_forgets_the_task(studio):
    app = studio
    teach_by_pointing(app)
    app.panels.reset.value = True
    app.settle()
    assert app.session.docs.params_json()["object"] is None
    assert app.session.dialogue_state == "Request"


def test_fast_robot_poser_matches_viser_urdf(urdf):
    """Our per-joint update must put every link where ViserUrdf.update_cfg would."""
    from viser.extras import ViserUrdf

    from studio.ui.robot_pose import RobotPoser

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        reference = ViserUrdf(server, urdf, root_node_name="/ref")
        ours = ViserUrdf(server, urdf, root_node_name="/ours")
        poser = RobotPoser(ours)
        rng = np.random.default_rng(5)
        poser.show(np.zeros(7))
        for _ in range(5):
            cfg = np.concatenate([rng.uniform(-2, 2, 6), [rng.uniform(0, 0.05)]])
            reference.update_cfg(cfg)
            poser.show(cfg)
            for a, b in zip(reference._joint_frames, ours._joint_frames, strict=True):  # noqa: SLF001
                assert np.allclose(a.position, b.position, atol=1e-6)
                assert abs(abs(float(np.dot(a.wxyz, b.wxyz))) - 1.0) < 1e-6
    finally:
        server.stop()


def test_task_panel_shows_defaults_as_default(studio):
    s = studio.session
    s.say("pick the red cube")
    s.confirm(True)
    table = panel_model(s).task
    row = next(line for line in table.splitlines() if "| pregrasp |" in line)
    assert "default" in row and "—" not in row.split("|")[3]
    obj = next(line for line in table.splitlines() if "| object |" in line)
    assert "red_cube" in obj and "typed" in obj
