"""Issue 14, items 9 and 14: paths built from names stay in their folders; a scene's size
is bounded. Through the CLI where a person meets them (one line, exit 2)."""

from __future__ import annotations

import json

import pytest
from command import studio

from studio.scene import MAX_TWINS, SceneError, load_scene, scene_from_dict


def mesh_scene(mesh: str) -> dict:
    return {
        "format": "teachin-scene/1",
        "name": "m",
        "twins": [{"id": "thing", "name": "thing", "shape": "mesh", "mesh": mesh}],
    }


@pytest.fixture()
def folders(tmp_path):
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "secret.obj").write_text("v 0 0 0\n")
    (tmp_path / "scene").mkdir()
    (tmp_path / "scene" / "ok.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    return tmp_path


@pytest.mark.parametrize(
    "mesh, why",
    [
        ("/etc/passwd", "must be relative"),
        ("../outside/secret.obj", "not found in the scene's folder"),
        ("notes.txt", "must be a .obj"),
        ("evil.urdf", "outside its folder"),
        ("bad.urdf", "not a readable URDF"),
    ],
)
def test_a_scene_mesh_outside_its_folder_is_refused(folders, mesh, why):
    scene_dir = folders / "scene"
    (scene_dir / "evil.urdf").write_text(
        '<robot name="e"><link name="l"><visual><geometry>'
        '<mesh filename="../outside/secret.obj"/></geometry></visual></link></robot>'
    )
    (scene_dir / "bad.urdf").write_text("<robot")
    path = scene_dir / "s.json"
    path.write_text(json.dumps(mesh_scene(mesh)))
    with pytest.raises(SceneError, match=why):
        load_scene(path)
    proc = studio("pick", "thing", "--to", "thing", "--scene", str(path))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr and why in proc.stderr


def test_meshes_in_the_scene_folder_and_pybullet_data_still_load(folders):
    path = folders / "scene" / "s.json"
    path.write_text(json.dumps(mesh_scene("ok.obj")))
    assert load_scene(path).twin("thing").mesh == "ok.obj"
    assert load_scene("workbench").twin("mug").mesh == "objects/mug.urdf"


@pytest.mark.parametrize("name", ["../../../etc/passwd", "../scenes/workbench", "/tmp/x", ".."])
def test_a_task_files_scene_name_cannot_load_a_file_outside_the_scenes(tmp_path, name):
    task = {
        "format": "teachin-task/1",
        "scene": {"name": name, "hash": "sha256:" + "0" * 64},
        "parameters": {"object": {"value": "red_cube"}, "destination": {"value": "box"}},
    }
    path = tmp_path / "t.json"
    path.write_text(json.dumps(task))
    proc = studio("replay", str(path))
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "not a shipped scene's name" in proc.stderr


def test_a_scene_with_too_many_twins_is_refused_at_once():
    twins = [{"id": f"t{i}", "name": "cube", "position": [0.5, 0, 0.025]} for i in range(10_000)]
    doc = {"format": "teachin-scene/1", "name": "big", "twins": twins}
    with pytest.raises(SceneError, match=f"more than the {MAX_TWINS}") as info:
        scene_from_dict(doc)
    # refused by its count, before any twin is read: one reason, not one per twin
    assert str(info.value).count("more than the") == 1 and "t9999" not in str(info.value)


def test_a_scene_at_the_limit_loads(tmp_path):
    twins = [
        {
            "id": f"t{i}",
            "name": "cube",
            "position": [0.3 + (i % 25) * 0.03, -0.4 + (i // 25) * 0.04, 0.025],
        }
        for i in range(MAX_TWINS)
    ]
    doc = {"format": "teachin-scene/1", "name": "big", "twins": twins}
    assert len(scene_from_dict(doc).twins) == MAX_TWINS
