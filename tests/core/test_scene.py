"""Scene files: the default and our own load; every kind of bad file gets one clear message."""

from __future__ import annotations

import copy
import json

import pytest

from studio.paths import SCENES_DIR
from studio.scene import SceneError, load_scene

REQUIRED_IDS = {
    "red_cube",
    "blue_cube",
    "green_cylinder",
    "red_ball",
    "yellow_duck",
    "mug",
    "box",
    "tray",
    "table",
}


def test_default_scene_has_the_required_twins(scene):
    assert set(scene.ids) == REQUIRED_IDS
    assert (
        scene.twin("box").container and scene.twin("tray").container and scene.twin("table").surface
    )
    assert scene.twin("red_cube").color == "red" and "block" in scene.twin("red_cube").synonyms
    assert "cup" in scene.twin("mug").synonyms
    assert scene.content_hash.startswith("sha256:")


def test_default_twins_do_not_touch_each_other(scene):
    things = [t for t in scene.twins if not t.surface]
    for i, a in enumerate(things):
        for b in things[i + 1 :]:
            gap_x = abs(a.position[0] - b.position[0]) - (max(a.size[:2]) + max(b.size[:2])) / 2
            gap_y = abs(a.position[1] - b.position[1]) - (max(a.size[:2]) + max(b.size[:2])) / 2
            assert max(gap_x, gap_y) > 0.0, (a.id, b.id)


@pytest.mark.parametrize("path", sorted(SCENES_DIR.glob("*.json")), ids=lambda p: p.name)
def test_every_shipped_scene_loads(path):
    s = load_scene(path)
    assert s.twins and s.destinations and s.graspable


def base_doc():
    return json.loads((SCENES_DIR / "workbench.json").read_text())


def mutate(fn):
    doc = copy.deepcopy(base_doc())
    fn(doc)
    return doc


@pytest.mark.parametrize(
    "doc, expected",
    [
        (mutate(lambda d: d["twins"][0].pop("id")), ["twin #1", "'id'"]),
        (
            mutate(lambda d: d["twins"][1].update(id="red_cube")),
            ["twin 'red_cube'", "'id'", "duplicate"],
        ),
        (mutate(lambda d: d["twins"][2].update(size="big")), ["twin 'green_cylinder'", "'size'"]),
        (mutate(lambda d: d["twins"][3].update(mass=-1)), ["twin 'red_ball'", "'mass'"]),
        (
            mutate(lambda d: d["twins"][0].update(graspable="yes")),
            ["twin 'red_cube'", "'graspable'", "boolean"],
        ),
        (mutate(lambda d: d["twins"][0].update(shape="pyramid")), ["twin 'red_cube'", "'shape'"]),
        (
            mutate(lambda d: d["twins"][4].update(mesh="nowhere/duck.urdf")),
            ["twin 'yellow_duck'", "'mesh'", "not found"],
        ),
        (mutate(lambda d: d.update(format="teachin-scene/9")), ["'format'"]),
        (mutate(lambda d: d.pop("twins")), ["'twins'"]),
        ('{"format": "teachin-scene/1", "name": "x", "twins": [', ["not valid JSON", "line 1"]),
    ],
)
def test_bad_scene_files_get_one_clear_error(write_scene, doc, expected):
    path = write_scene(doc)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    msg = str(info.value)
    assert str(path) in msg
    for part in expected:
        assert part in msg, msg
    assert "Traceback" not in msg and "\n" not in msg


def test_twin_out_of_reach_loads_with_a_warning(write_scene):
    doc = mutate(lambda d: d["twins"][0].update(position=[2.5, 0.0, 0.025]))
    with pytest.warns(UserWarning, match="red_cube.*beyond its reach"):
        s = load_scene(write_scene(doc))
    assert s.has("red_cube")


def test_optional_fields_get_defaults(write_scene):
    doc = {
        "format": "teachin-scene/1",
        "name": "minimal",
        "twins": [{"id": "a", "name": "Thing"}, {"id": "b", "name": "bin", "container": True}],
    }
    s = load_scene(write_scene(doc))
    a, b = s.twin("a"), s.twin("b")
    assert a.name == "thing" and a.shape == "box" and a.graspable and not a.static
    assert a.position[2] == pytest.approx(a.size[2] / 2)
    assert b.static and not b.graspable
