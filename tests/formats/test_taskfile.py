"""Taught-task files: round trip, provenance, and one clear message per broken field."""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest

from studio.formats.taskfile import (
    Modality,
    Provenance,
    SurfacePoint,
    TaskFileError,
    TaskFileWarning,
    TaughtTask,
    descriptor_defaults,
    dump_task,
    load_task,
    save_task,
    task_from_json,
)
from studio.pose import Pose
from studio.scene import Scene, load_scene
from studio.task.model import Param, answer, give, ready, reset


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture
def task(scene: Scene) -> TaughtTask:
    """A task taught by pointing at the red cube and saying 'in the box', then lifting 30 cm."""
    s, _ = give(reset(descriptor_defaults(scene)), {Param.O: "red_cube", Param.D: "box"})
    s, _ = answer(s, True)
    s, _ = answer(s, True)
    lift = Pose((0.0, 0.0, 0.3), (0.0, 1.0, 0.0, 0.0))
    s, _ = give(s, {Param.POST: lift, Param.R: "drop"})
    provenance = {
        Param.O: Provenance.now(Modality.POINTING, 2.5),
        Param.D: Provenance.now(Modality.CONFIRMATION, 4.0),
        Param.POST: Provenance.now("speech", 7.25),
        Param.R: Provenance.now("typed", 9.0),
    }
    return TaughtTask.from_state(s, scene, provenance)


def document(task: TaughtTask) -> dict[str, Any]:
    return copy.deepcopy(task.to_json())


def problems_of(data: Any, scene: Scene) -> list[str]:
    with pytest.raises(TaskFileError) as info:
        task_from_json(data, scene, where="t.json")
    return info.value.problems


def test_export_then_import_gives_an_equal_task(
    task: TaughtTask, scene: Scene, tmp_path: Path
) -> None:
    path = tmp_path / "task.json"
    save_task(task, path)
    again = load_task(path, scene)
    assert again == task
    assert dump_task(again) == path.read_text()


def test_provenance_marks_defaults_and_taught_values(task: TaughtTask) -> None:
    assert task.provenance[Param.O].modality is Modality.POINTING
    assert task.provenance[Param.POST].session_s == 7.25
    assert task.provenance[Param.POST].time.endswith("Z")
    for p in (Param.PRE, Param.G, Param.F):
        assert task.provenance[p].modality is Modality.DEFAULT
    assert task.values[Param.POST].position == (0.0, 0.0, 0.3)
    assert set(task.values) == set(Param)


def test_to_state_keeps_taught_values_and_derives_defaults(task: TaughtTask, scene: Scene) -> None:
    s = task.to_state(scene)
    assert ready(s)
    assert s.S_m == {Param.O, Param.D, Param.POST, Param.R}
    assert s.defaults[Param.G].distance(task.values[Param.G]) == pytest.approx((0.0, 0.0), abs=1e-6)


def test_scene_is_found_by_name_when_not_given(task: TaughtTask, tmp_path: Path) -> None:
    path = tmp_path / "task.json"
    save_task(task, path)
    assert load_task(path) == task


def test_omitted_parameters_get_defaults(scene: Scene) -> None:
    data = {
        "format": "teachin-task/1",
        "scene": {"name": scene.name, "hash": scene.content_hash},
        "parameters": {
            "object": {"value": "blue_cube"},
            "destination": {"value": {"twin": "tray", "point": [0.05, 0, 0.015]}},
        },
    }
    t = task_from_json(data, scene)
    assert t.values[Param.R] == "place" and t.provenance[Param.R].modality is Modality.DEFAULT
    assert t.provenance[Param.O].modality is Modality.IMPORT
    assert t.values[Param.D] == SurfacePoint("tray", (0.05, 0.0, 0.015))


def test_surface_point_follows_its_twin(scene: Scene) -> None:
    tray = scene.twin("tray")
    p = SurfacePoint.from_world(tray, (0.40, -0.60, 0.03))
    assert p.world(tray) == pytest.approx((0.40, -0.60, 0.03))


def test_missing_field(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    del data["parameters"]["destination"]
    assert problems_of(data, scene) == [
        "t.json: field 'parameters': missing required field 'destination'"
    ]


def test_wrong_types_each_give_one_problem(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["force"]["value"] = "strong"
    data["parameters"]["grasp"]["value"]["position"] = [0.0, 0.1]
    data["parameters"]["release"]["value"] = "throw"
    problems = problems_of(data, scene)
    assert problems == [
        "t.json: field 'parameters.force.value': must be of type number, got \"strong\"",
        "t.json: field 'parameters.grasp.value.position': must have 3 items, got [0.0, 0.1]",
        "t.json: field 'parameters.release.value': must be one of drop, place, got \"throw\"",
    ]


def test_negative_force_and_unknown_modality(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["force"]["value"] = -3
    data["parameters"]["object"]["provenance"]["modality"] = "telepathy"
    problems = problems_of(data, scene)
    assert len(problems) == 2
    assert "parameters.force.value': must be more than 0" in problems[0]
    assert "parameters.object.provenance.modality': must be one of speech" in problems[1]


def test_wrong_format_and_unknown_field(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["format"] = "teachin-task/2"
    data["colour"] = "red"
    problems = problems_of(data, scene)
    assert any("field 'format': must be \"teachin-task/1\"" in p for p in problems)
    assert any("top level: unknown field" in p and "colour" in p for p in problems)


def test_unknown_object(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["object"]["value"] = "purple_cube"
    (problem,) = problems_of(data, scene)
    assert problem.startswith(
        "t.json: field 'parameters.object.value': no twin 'purple_cube' in scene 'workbench'"
    )


def test_object_must_be_graspable(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["object"]["value"] = "table"
    assert problems_of(data, scene) == [
        "t.json: field 'parameters.object.value': twin 'table' is not graspable"
    ]


def test_destination_must_be_container_or_surface(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["destination"]["value"] = "blue_cube"
    assert problems_of(data, scene) == [
        "t.json: field 'parameters.destination.value': twin 'blue_cube' is neither a container nor a surface"
    ]


def test_destination_shape_and_point_off_the_surface(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["destination"]["value"] = 7
    (problem,) = problems_of(data, scene)
    assert 'must be a twin id, "person", or {"twin": ID, "point": [x, y, z]}, got 7' in problem
    data["parameters"]["destination"]["value"] = {"twin": "tray", "point": [1.0, 0.0, 0.0]}
    (problem,) = problems_of(data, scene)
    assert (
        "field 'parameters.destination.value.point': point [1.0, 0.0, 0.0] is off 'tray'" in problem
    )


def test_hand_over_to_person_is_a_destination(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["destination"]["value"] = "person"
    assert task_from_json(data, scene).values[Param.D] == "person"


def test_several_scene_problems_are_collected(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["parameters"]["object"]["value"] = "box"
    data["parameters"]["destination"]["value"] = "ghost"
    data["parameters"]["grasp"]["value"]["wxyz"] = [0, 0, 0, 0]
    problems = problems_of(data, scene)
    assert len(problems) == 3
    assert "twin 'box' is not graspable" in problems[0]
    assert "no twin 'ghost'" in problems[1]
    assert "parameters.grasp.value': 'wxyz' must be a non-zero quaternion" in problems[2]


def test_malformed_json(tmp_path: Path, scene: Scene) -> None:
    path = tmp_path / "bad.json"
    path.write_text('{"format": "teachin-task/1",\n  "scene": }')
    with pytest.raises(TaskFileError) as info:
        load_task(path, scene)
    assert info.value.problems == [f"{path}: not valid JSON (line 2, column 12: Expecting value)"]


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(TaskFileError, match="no such task file"):
        load_task(tmp_path / "nope.json")


def test_unknown_scene_name(task: TaughtTask) -> None:
    data = document(task)
    data["scene"]["name"] = "moonbase"
    with pytest.raises(TaskFileError, match="no scene 'moonbase'"):
        task_from_json(data)


def test_changed_scene_hash_is_a_warning(task: TaughtTask, scene: Scene) -> None:
    data = document(task)
    data["scene"]["hash"] = "sha256:" + "0" * 64
    with pytest.warns(TaskFileWarning, match="changed since the task was taught"):
        loaded = task_from_json(data, scene)
    assert loaded.values == task.values


def test_document_is_plain_json(task: TaughtTask) -> None:
    assert json.loads(dump_task(task)) == task.to_json()
