"""URScript that carries the planned path: every graspable twin of every shipped scene goes
from a taught task to ``studio export --urscript`` to ``studio replay`` and ends where it
was taught to, judged by the object's final position in the pybullet cell.

The export records the studio's own execution (grasp fitting, side grasps, the
collision-free planner) on the ideal arm, so a task among shelves exports round them; the
replay then runs exactly what was emitted on the simulated UR-10. Pybullet-heavy (two
processes per twin, a few seconds each): marked ``slow``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from test_urscript_attacks import studio

from studio.kinematic import kinematic_cell
from studio.paths import SCENES_DIR, shipped_scenes
from studio.scene import Scene, load_scene

pytestmark = pytest.mark.slow


def destination(scene: Scene) -> str:
    """The scene's roomiest container (a pen holder takes no stapler), else its first place."""
    containers = sorted(
        (t for t in scene.twins if t.container), key=lambda t: -t.size[0] * t.size[1]
    )
    return containers[0].id if containers else scene.destinations[0].id


#: Exported and replayed, these fail for a reason that is not the path: the studio teaches
#: them F = 3 N, a 2F-85 grips with at least 20 N, and in pybullet 20 N squeezes the thin
#: object out of the jaws (the same program replayed with 3 N succeeds).
TOO_THIN_FOR_20_N = {("office", "red_pen"), ("office", "usb_stick")}


def cases() -> list:
    out = []
    for name in (
        "shelves",
        "storage",
        *(n for n in shipped_scenes() if n not in ("shelves", "storage")),
    ):
        scene = load_scene(SCENES_DIR / f"{name}.json")
        for t in scene.twins:
            if not t.graspable:
                continue
            marks = ()
            if (name, t.id) in TOO_THIN_FOR_20_N:
                marks = (pytest.mark.xfail(strict=True, reason="F = 3 N below the 2F-85's 20 N"),)
            out.append(pytest.param(name, t.id, marks=marks, id=f"{name}-{t.id}"))
    return out


def taught(scene: Scene, obj: str, dest: str, folder: Path) -> Path:
    """A taught task file: the object and destination, the rest the studio's defaults."""
    doc = {
        "format": "teachin-task/1",
        "scene": {"name": scene.name, "hash": scene.content_hash},
        "parameters": {"object": {"value": obj}, "destination": {"value": dest}},
    }
    path = folder / f"{obj}.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("scene_name, obj", cases())
def test_every_graspable_twin_exports_and_replays_to_its_destination(tmp_path, scene_name, obj):
    scene = load_scene(SCENES_DIR / f"{scene_name}.json")
    dest = destination(scene)
    task = taught(scene, obj, dest, tmp_path)
    program = tmp_path / f"{obj}.script"
    res = studio("export", str(task), "--urscript", str(program))
    if "the studio's own execution ends" in res.stderr:
        # what the studio cannot do (a notebook wider than the jaws) is refused, saying why;
        # the studio's own run in pybullet fails too
        assert res.returncode == 2 and not program.exists()
        pick = studio("pick", obj, "--to", dest, "--scene", scene_name)
        assert json.loads(pick.stdout)["status"] != "success", pick.stdout
        return
    assert res.returncode == 0, res.stderr
    res = studio("replay", str(program))
    assert res.returncode == 0, res.stderr + res.stdout
    outcome = json.loads(res.stdout)
    assert outcome["status"] == "success" and outcome["placed_in"] == dest
    box = scene.twin(dest)
    x, y, _ = outcome["final_position"]
    bx, by, _ = box.position
    assert abs(x - bx) <= box.size[0] / 2 and abs(y - by) <= box.size[1] / 2, (x, y, box)


def test_a_task_among_shelves_exports_a_planned_path(tmp_path):
    """The shelves' cube is reached round the shelf: the program has via points."""
    from studio import __version__
    from studio.formats.taskfile import task_from_json
    from studio.urscript.emit import ExportOptions
    from studio.urscript.export import export_urscript

    scene = load_scene(SCENES_DIR / "shelves.json")
    doc = json.loads(taught(scene, "cube", "bin", tmp_path).read_text())
    text = export_urscript(
        task_from_json(doc, scene),
        scene,
        ExportOptions(),
        "t",
        __version__,
        ideal_cell=kinematic_cell,
    )
    assert "(planned round the obstacles): via 1 of" in text
