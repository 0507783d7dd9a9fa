"""Paths named inside files open only shipped scenes or the file the person gave (issue 22, 6).

A recording's header said ``scene.name: "../../../../etc/passwd"`` and ``studio
run`` loaded that path; ``"scene": "x"`` was an AttributeError. Every such
reference now goes through :func:`studio.paths.confined_scene`.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from studio.paths import SCENES_DIR, OutsideError, confined_scene

ROOT = Path(__file__).resolve().parents[2]
TRAVERSALS = ["../../../../etc/passwd", "/etc/passwd", "/dev/zero", "..", "scenes/../../x"]


def studio(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *args], capture_output=True, text=True, timeout=120,
        cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip


@pytest.mark.parametrize("name", TRAVERSALS)
def test_confined_scene_refuses_what_is_not_shipped(name):
    with pytest.raises(OutsideError, match="not a shipped scene"):
        confined_scene(name)


def test_confined_scene_gives_shipped_scenes_and_the_explicit_file(tmp_path):
    assert confined_scene("kitchen") == SCENES_DIR / "kitchen.json"
    assert confined_scene("kitchen.json") == SCENES_DIR / "kitchen.json"
    assert confined_scene(str(SCENES_DIR / "kitchen.json")) == (SCENES_DIR / "kitchen.json")
    mine = tmp_path / "mine.json"
    mine.write_text("{}")
    assert confined_scene(str(mine), explicit=mine) == mine
    with pytest.raises(OutsideError):
        confined_scene(str(mine))
    for bad in (None, 3, {"a": 1}, "", "x\x00y"):
        with pytest.raises(OutsideError):
            confined_scene(bad)


def recording_script(tmp_path: Path, scene) -> Path:
    info = {
        "format": "teachin-recording/1", "scene": scene, "studio": "0", "robot": "kinematic",
        "participant": None, "condition": None, "started": "2026-12-22T10:00:00+00:00",
    }  # fmt: skip
    path = tmp_path / "r.jsonl"
    path.write_text(json.dumps({"recording": info}) + "\n" + json.dumps({"say": "hello"}) + "\n")
    return path


@pytest.mark.parametrize(
    "scene",
    [
        {"name": "../../../../etc/passwd", "content_hash": "x"},
        {"name": "workbench", "content_hash": "x", "path": "/etc/passwd"},
        {"name": "/dev/zero", "content_hash": "x", "path": "/dev/zero"},
        "x",
        ["workbench"],
    ],
)
def test_studio_run_does_not_follow_a_recorded_scene_out_of_the_shipped_ones(tmp_path, scene):
    proc = studio("run", str(recording_script(tmp_path, scene)), "--robot", "kinematic")
    assert "Traceback" not in proc.stderr
    if isinstance(scene, dict) and scene["name"] == "workbench":
        # the shipped name stands, the path is ignored: it replays (the dialogue stays open)
        assert proc.returncode in (0, 3) and "error" not in proc.stderr, proc.stderr
        return
    assert proc.returncode == 2, proc.stderr
    assert "shipped scene" in proc.stderr or "'scene'" in proc.stderr
    assert "passwd" not in proc.stderr or "not a shipped scene" in proc.stderr


def test_studio_parse_batch_scene_fields_are_confined(tmp_path):
    batch = tmp_path / "b.jsonl"
    batch.write_text(json.dumps({"text": "pick up the cube", "scene": "/etc/passwd"}) + "\n")
    proc = studio("parse", "--batch", str(batch))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "not a shipped scene" in proc.stderr
    batch.write_text(json.dumps({"text": "pick up the cube", "scene": "kitchen"}) + "\n")
    assert studio("parse", "--batch", str(batch)).returncode == 0
