"""The real-command corpus (tests/data/nlu/real) is well formed, and its scorer reads frames right.

These tests never parse a line: the corpus is a measurement (bench/nlu_real.py), not a target.
They check what would make a figure wrong: a scene that does not load, a label naming a twin or a
part its scene lacks, an object that cannot be picked, a destination that is no place, and the
scorer's reading of the frame forms its README promises (a spot beside a landmark, refusals).
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path
from typing import Any

import pytest

from studio.scene import Scene, Twin, load_scene

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "data" / "nlu" / "real"
RELATIONS = {"right_of", "left_of", "front_of", "behind", "near"}
FILES = sorted(CORPUS.glob("*_dev.jsonl")) + sorted(CORPUS.glob("*_blind.jsonl"))


def _bench() -> Any:
    spec = importlib.util.spec_from_file_location("nlu_real", ROOT / "bench" / "nlu_real.py")
    assert spec and spec.loader
    module = importlib.util.module_from_spec(spec)
    sys.modules["nlu_real"] = module
    spec.loader.exec_module(module)
    return module


def _rows() -> list[tuple[str, int, dict[str, Any]]]:
    return [
        (f.name, k, json.loads(line))
        for f in FILES
        for k, line in enumerate(f.read_text().splitlines(), 1)
        if line.strip()
    ]


SCENES: dict[str, Scene] = {}


def _scene(rel: str) -> Scene:
    if rel not in SCENES:
        SCENES[rel] = load_scene(CORPUS / rel)
    return SCENES[rel]


def _twin(scene: Scene, twin_id: str) -> Twin:
    found = [t for t in scene.twins if t.id == twin_id]
    assert found, f"no twin {twin_id!r} in {scene.name}"
    return found[0]


def _check_destination(scene: Scene, dest: Any, part: Any) -> None:
    if dest is None:
        return
    if isinstance(dest, dict) and "any" in dest:
        for alt in dest["any"]:
            _check_destination(scene, alt, alt.get("part") if isinstance(alt, dict) else part)
        return
    if isinstance(dest, dict) and "relation" in dest:
        assert dest["relation"] in RELATIONS
        _twin(scene, dest["landmark"])
        return
    twin = _twin(scene, dest if isinstance(dest, str) else dest["twin"])
    assert twin.is_destination, f"{twin.id} is neither a container nor a surface"
    wanted = part if not isinstance(dest, dict) or "part" not in dest else dest["part"]
    for p in wanted if isinstance(wanted, list) else [wanted]:
        if p is not None:
            assert p in {q.id for q in twin.parts}, f"{twin.id} has no part {p!r}"


def test_every_source_has_a_dev_and_a_blind_part_of_the_planned_size() -> None:
    sources = {f.stem.rpartition("_")[0] for f in FILES}
    assert len(sources) >= 2
    for source in sources:
        dev = (CORPUS / f"{source}_dev.jsonl").read_text().splitlines()
        blind = (CORPUS / f"{source}_blind.jsonl").read_text().splitlines()
        assert 60 <= len(dev) <= 100 and 30 <= len(blind) <= 40, source


def test_every_scene_loads_and_every_label_names_what_its_scene_has() -> None:
    phenomena = set(_bench().PHENOMENA)  # what the bench reports by
    for name, k, row in _rows():
        where = f"{name}:{k}"
        scene = _scene(row["scene"])
        assert row["phenomenon"] in phenomena, where
        assert set(row.get("also", [])) <= phenomena, where
        assert row["source"].split()[0] in {"LIBERO", "CALVIN"}, where
        params = row["expected"]["params"]
        if params["object"] is not None:
            assert _twin(scene, params["object"]).graspable, where
        _check_destination(scene, params["destination"], params.get("part"))
        for move in row.get("expected_moves", []):
            if move["object"] is not None:
                assert _twin(scene, move["object"]).graspable, where
            _check_destination(scene, move["destination"], move.get("part"))
        if "expected_moves" in row:
            first = row["expected_moves"][0]
            assert (first["object"], first["destination"]) == (
                params["object"],
                params["destination"],
            ) or row.get("any_order"), where


def test_no_line_is_in_both_parts() -> None:
    by_source: dict[str, dict[str, set[tuple[str, str]]]] = {}
    for name, _, row in _rows():
        source, _, split = Path(name).stem.rpartition("_")
        by_source.setdefault(source, {}).setdefault(split, set()).add(
            (row["text"].lower(), row["scene"])
        )
    for source, parts in by_source.items():
        assert not parts["dev"] & parts["blind"], source


def test_a_spot_beside_the_landmark_is_right_and_the_landmark_itself_is_not() -> None:
    bench = _bench()
    scene = bench.Scene.load(CORPUS / "scenes" / "libero_living_room_scene6_1.json")
    plate = scene.twins["plate_1"]
    want = {"relation": "right_of", "landmark": "plate_1"}
    # the person stands at +x: their right is +y
    right = {"twin": "table", "point": [plate.x - 0.70, plate.y + 0.2, 0.0]}
    left = {"twin": "table", "point": [plate.x - 0.70, plate.y - 0.2, 0.0]}
    far = {"twin": "table", "point": [plate.x - 0.70, plate.y + 0.58, 0.0]}
    assert bench.dest_ok(scene, want, None, right, None)
    assert bench.dest_ok(scene, want, None, {"world": [plate.x, plate.y + 0.2, 0.0]}, None)
    assert bench.dest_ok(scene, want, None, {"relation": "right of", "landmark": "plate_1"}, None)
    assert not bench.dest_ok(scene, want, None, left, None)
    assert not bench.dest_ok(scene, want, None, far, None)
    assert not bench.dest_ok(scene, want, None, "plate_1", None)
    assert not bench.dest_ok(scene, want, None, "table", None)


def test_a_part_must_be_the_labelled_one() -> None:
    bench = _bench()
    scene = bench.Scene.load(CORPUS / "scenes" / "libero_kitchen_scene10_1.json")
    assert bench.dest_ok(scene, "wooden_cabinet_1", "top_drawer", "wooden_cabinet_1", "top_drawer")
    assert not bench.dest_ok(scene, "wooden_cabinet_1", "top_drawer", "wooden_cabinet_1", None)
    assert not bench.dest_ok(scene, "wooden_cabinet_1", None, "wooden_cabinet_1", "top_drawer")
    assert bench.dest_ok(scene, "wooden_cabinet_1", [None, "top_drawer"], "wooden_cabinet_1", None)


def test_moves_are_taught_in_order_or_refused_by_name() -> None:
    bench = _bench()
    scene = bench.Scene.load(CORPUS / "scenes" / "libero_kitchen_scene10_1.json")
    row = {
        "expected_moves": [
            {"object": "butter_2", "destination": "wooden_cabinet_1", "part": "top_drawer"}
        ],
        "refused": ["close"],
    }
    move = {"object": "butter_2", "destination": "wooden_cabinet_1", "part": "top_drawer"}
    assert bench.moves_ok(scene, row, {"params": move, "refused": ["closing the drawer"]})
    assert not bench.moves_ok(scene, row, {"params": move})
    assert not bench.moves_ok(scene, row, {"params": move, "refused": ["open"]})
    two = {
        "expected_moves": [
            {"object": "butter_1", "destination": "wooden_cabinet_1", "part": "top_drawer"},
            {
                "object": "butter_2",
                "destination": "wooden_cabinet_1",
                "part": "top_drawer",
                "optional_refusal": "carry",
            },
        ],
        "refused": [],
    }
    first = dict(move, object="butter_1")
    assert bench.moves_ok(scene, two, {"params": first, "program": [first, move]})
    assert not bench.moves_ok(scene, two, {"params": first, "program": [move, first]})
    assert not bench.moves_ok(scene, two, {"params": first})
    assert bench.moves_ok(scene, two, {"params": first, "refused": [{"action": "carry the stack"}]})


def test_a_scene_path_outside_the_corpus_is_refused(tmp_path: Path) -> None:
    bench = _bench()
    with pytest.raises(SystemExit):
        bench.safe_scene_path(CORPUS, "../../../../scenes/workbench.json")


def test_the_sources_own_target_spots_are_right() -> None:
    """LIBERO's goal region right of the plate (its table frame, +0.70 m in x) and CALVIN's push
    of the red block 10 cm to the robot's right (-y here) both satisfy the relation checker."""
    bench = _bench()
    libero = bench.Scene.load(CORPUS / "scenes" / "libero_living_room_scene6_1.json")
    assert bench.satisfies(libero, "right_of", "plate_1", (0.70 + 0.15, 0.10))
    assert not bench.satisfies(libero, "left_of", "plate_1", (0.70 + 0.15, 0.10))
    calvin = bench.Scene.load(CORPUS / "scenes" / "calvin_table.json")
    red = calvin.twins["block_red"]
    assert bench.satisfies(calvin, "right_of", "block_red", (red.x, red.y - 0.10))
    assert bench.satisfies(calvin, "left_of", "block_red", (red.x, red.y + 0.10))
    assert not bench.satisfies(calvin, "right_of", "block_red", (red.x, red.y + 0.10))


@pytest.mark.parametrize(
    "content, message",
    [
        ("not json\n", "not a corpus line"),
        ('{"text": "x"}\n', "needs text, scene"),
        ('{"text": "x", "scene": 3, "expected": {"params": {}}}\n', "needs text, scene"),
        (
            '{"text": "x", "scene": "../../etc/passwd", "expected": {"params": {}}}\n',
            "must be inside",
        ),
        ('{"text": "x", "scene": "bad.json", "expected": {"params": {}}}\n', "bad.json"),
    ],
)
def test_a_bad_corpus_file_ends_the_run_with_one_line(
    tmp_path: Path, content: str, message: str
) -> None:
    bench = _bench()
    (tmp_path / "bad.json").write_text(
        '{"format": "teachin-scene/1", "name": "b", "twins": [{"id": "a"}]}'
    )
    corpus = tmp_path / "x_dev.jsonl"
    corpus.write_text(content)
    with pytest.raises(SystemExit) as stop:
        bench.score([corpus], False)
    text = str(stop.value)
    assert message in text and "\n" not in text and "Traceback" not in text
