"""Every studio session a recording (``teachin-recording/1``) that ``studio run`` replays exactly."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from cells import new_session
from recorded import SCRIPTS, RecordedStudio, comparable

from studio.cli.run import play
from studio.formats.recording import (
    FORMAT,
    Recorder,
    RecordingError,
    header,
    read_recording,
    scene_reference,
)
from studio.formats.script import ScriptError, parse_script
from studio.scene import load_scene

RECORDINGS = sorted((Path(__file__).parents[1] / "data" / "recordings").glob("*.jsonl"))
SCHEMA = Path(__file__).parents[2] / "static" / "recording.schema.json"


@pytest.fixture(scope="module")
def urdf():
    from studio.ur10.model import load_yourdfpy

    return load_yourdfpy()


def replay(path: Path) -> dict:
    """The recording played by ``studio run``'s own player on a fresh session of its scene."""
    rec = read_recording(path)
    scene = load_scene(scene_reference(rec.info))
    session = new_session(scene)
    try:
        play(session, parse_script(path.read_text()))
        return session.docs.result_json()
    finally:
        session.cell.close()


def assert_same_outcome(recorded: dict, replayed: dict) -> None:
    assert replayed["state"] == recorded["state"]
    assert comparable(replayed["params"]) == comparable(recorded["params"])
    assert comparable(replayed["task"]) == comparable(recorded["task"])
    assert replayed["confirmations"] == recorded["confirmations"]
    r, p = recorded["execution"], replayed["execution"]
    assert (r is None) == (p is None)
    if r is not None:
        assert (p["status"], p.get("placed_in")) == (r["status"], r.get("placed_in"))


def test_a_session_in_the_studio_is_recorded_and_replays_to_the_same_task(scene, urdf, tmp_path):
    r = RecordedStudio(scene, tmp_path, urdf, "P01", "pointing")
    SCRIPTS["guided_pregrasp"](r)
    r.point("red_cube")  # after the run: a ray that hit the cube, recorded with its hit
    r.app.panels.participant.value = "P01b"  # typed into the Study folder
    r.app.panels.save_labels.value = True
    r.app.settle()
    downloaded = r.app.files.download_recording(
        None
    )  # the Download recording button: the file so far
    assert downloaded is not None and downloaded == r.path.read_bytes()
    assert b'"label":{"participant":"P01b"}' in downloaded and b'"outcome"' not in downloaded
    path = r.close()
    rec = read_recording(path)
    assert rec.info["format"] == FORMAT and rec.info["participant"] == "P01"
    assert rec.info["scene"]["content_hash"] == scene.content_hash
    kinds = [ev.kind for ev in rec.events]
    assert {"say", "confirm", "guide", "teach_pose", "press", "point"} <= set(kinds)
    assert [ev.hit for ev in rec.events if ev.kind == "point"] == ["red_cube"]
    times = [ev.t for ev in rec.events]
    assert all(t is not None for t in times) and times == sorted(times)
    assert rec.complete and rec.outcome["execution"]["status"] == "success"
    assert_same_outcome(rec.outcome, replay(path))


def test_a_pybullet_session_with_an_uneven_clock_replays_to_the_same_outcome(scene, urdf, tmp_path):
    """The studio's clock ticks unevenly (wall-paced); ``studio run`` steps evenly: same result."""
    r = RecordedStudio(scene, tmp_path, urdf, "P03", "sim", backend="sim", jitter=True)
    SCRIPTS["point_and_say"](r)
    path = r.close()
    rec = read_recording(path)
    assert rec.info["robot"] == "sim" and rec.outcome["execution"]["status"] == "success"
    out = tmp_path / "result.json"
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "run", str(path), "--result", str(out)],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr
    replayed = json.loads(out.read_text())
    assert_same_outcome(rec.outcome, replayed)
    recorded_at = rec.outcome["execution"]["final_position"]
    replayed_at = replayed["execution"]["final_position"]
    assert max(abs(a - b) for a, b in zip(recorded_at, replayed_at, strict=True)) < 0.005


def test_an_imported_task_is_recorded_and_replayed(scene, urdf, tmp_path):
    """Import task uploads are inputs too: a bad one changes nothing, a good one is the task."""
    first = RecordedStudio(scene, tmp_path / "a", urdf, "P04", "import")
    SCRIPTS["typed_only"](first)
    exported = first.app.files.export_bytes("task")
    first.close()
    assert exported is not None
    r = RecordedStudio(scene, tmp_path / "b", urdf, "P04", "import")
    r.wait(1.0)
    r.app.files.import_file(None, b'{"format": "teachin-task/1", "nonsense": true}')
    r.app.settle()
    assert "Import failed" in r.app.panels.files_status.content
    r.app.files.import_file(None, exported)
    r.app.settle()
    r.run()
    path = r.close()
    rec = read_recording(path)
    assert [e.kind for e in rec.events] == ["import", "import", "press"]
    assert rec.outcome["execution"]["status"] == "success"
    assert_same_outcome(rec.outcome, replay(path))


def test_a_resumed_session_replays_from_the_teaching_it_resumed(scene, urdf, tmp_path):
    """serve --autosave FILE resumes a half-taught task; the header keeps it for the replay."""
    first = RecordedStudio(scene, tmp_path / "a", urdf, "P05", "resumed")
    first.say("pick the red cube and put it in the box")
    first.yes_until_execute()
    first.session.save_autosave(tmp_path / "autosave.json")
    first.close()
    r = RecordedStudio(
        scene, tmp_path / "b", urdf, "P05", "resumed", resume=tmp_path / "autosave.json"
    )
    r.wait(1.0)
    r.run()
    path = r.close()
    rec = read_recording(path)
    assert rec.info["resumed"]["memory"]["object"] == "red_cube"
    out = tmp_path / "result.json"
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "run", str(path), "--result", str(out)],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr
    assert_same_outcome(rec.outcome, json.loads(out.read_text()))
    assert rec.outcome["execution"]["status"] == "success"


def test_studio_run_reads_a_recording_as_it_is(scene, urdf, tmp_path):
    """The CLI finds the scene and the back end in the header: no flags needed."""
    r = RecordedStudio(scene, tmp_path, urdf, "P02", "typed")
    SCRIPTS["rejection_first"](r)
    path = r.close()
    out = tmp_path / "result.json"
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "run", str(path), "--result", str(out)],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr
    assert_same_outcome(read_recording(path).outcome, json.loads(out.read_text()))


@pytest.mark.parametrize("path", RECORDINGS, ids=lambda p: p.stem)
def test_recorded_sessions_replay_to_their_recorded_outcome(path):
    """tests/data/recordings: sessions recorded in the studio (and one in Chromium), kept as
    regression tests: each must still end in the task and outcome it ended in then."""
    rec = read_recording(path)
    assert rec.complete, "a regression recording needs its outcome line"
    assert_same_outcome(rec.outcome, replay(path))


def test_there_are_regression_recordings():
    assert len(RECORDINGS) >= 5


def test_recordings_match_the_schema():
    import jsonschema

    schema = json.loads(SCHEMA.read_text())
    for path in RECORDINGS[:3]:
        for n, line in enumerate(path.read_text().splitlines(), start=1):
            errors = list(jsonschema.Draft202012Validator(schema).iter_errors(json.loads(line)))
            assert not errors, f"{path.name}:{n}: {errors[0].message}"


def test_note_lines_are_skipped_and_malformed_ones_named():
    text = "\n".join(
        [
            json.dumps(header("workbench", "sha256:x", None, "0.1.0", "kinematic")),
            '{"say": "pick the red cube", "t": 1.0}',
            '{"robot": "Do you mean the red cube?", "t": 1.0}',
            '{"point": {"origin": [2, 0, 1], "direction": [-1, 0, -1]}, "hit": "red_cube", "t": 2}',
            '{"press": "run", "t": 3}',
            '{"outcome": {"state": "Done"}, "t": 9}',
        ]
    )
    events = parse_script(text)
    assert [(e.kind, e.t) for e in events] == [("say", 1.0), ("point", 2.0), ("press", 3.0)]
    assert events[1].hit == "red_cube"
    for bad, problem in [
        ('{"robot": "hi", "say": "x"}', "carries nothing else"),
        ('{"press": "jump"}', "'press' must be one of"),
        ('{"say": "a", "hit": "red_cube"}', "'hit' belongs on a 'point'"),
        ('{"label": {"age": "3"}}', "'label'"),
    ]:
        with pytest.raises(ScriptError, match=problem):
            parse_script('{"say": "hello"}\n' + bad)


def test_a_torn_last_line_is_dropped_and_a_non_recording_is_refused(tmp_path):
    rec = Recorder(tmp_path, header("workbench", "sha256:x", None, "0.1.0", "kinematic"))
    rec.write({"say": "pick the red cube", "t": 1.0})
    rec.close()
    with rec.path.open("a") as f:
        f.write('{"say": "pick the bl')  # the kill came mid-line
    assert [e.value for e in read_recording(rec.path).events] == ["pick the red cube"]
    plain = tmp_path / "plain.jsonl"
    plain.write_text('{"say": "hi"}\n')
    with pytest.raises(RecordingError, match="not a teachin-recording/1 header"):
        read_recording(plain)


def test_a_new_recorder_never_overwrites_and_a_killed_one_keeps_its_lines(tmp_path):
    """Two servers started in the same second on the same folder; then one killed (SIGKILL)."""
    first = header("workbench", "sha256:x", None, "0.1.0", "kinematic", started=None)
    a, b = Recorder(tmp_path, first), Recorder(tmp_path, first)
    a.close()
    b.close()
    assert a.path != b.path and a.path.exists() and b.path.exists()
    code = textwrap.dedent(
        f"""
        import os, signal, time
        from pathlib import Path
        from studio.formats.recording import Recorder, header
        r = Recorder(Path({str(tmp_path)!r}) / "killed", header("workbench", "h", None, "0", "sim"))
        for i in range(200):
            r.write({{"say": f"line {{i}}", "t": float(i)}})
        time.sleep(0.2)
        os.kill(os.getpid(), signal.SIGKILL)
        """
    )
    proc = subprocess.run([sys.executable, "-c", code], timeout=60)
    assert proc.returncode == -9
    (path,) = (tmp_path / "killed").glob("*.jsonl")
    rec = read_recording(path)
    assert len(rec.events) == 200 and not rec.complete
