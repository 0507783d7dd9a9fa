"""Issue 20's six ways real commands were lost, each with sentences invented here (none taken from
a corpus), as parse frames; and what the session says for them (the scripted sessions in
tests/data/sessions play each one through to a successful run)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from cells import new_session, robot_lines

from studio.cli.parse import program_frame
from studio.cli.run import parse_script, play
from studio.dialogue.language import LanguageModel
from studio.paths import ROOT
from studio.scene import load_scene

SESSIONS = Path(__file__).parents[1] / "data" / "sessions"


@pytest.fixture(scope="module")
def alike() -> LanguageModel:
    return LanguageModel(load_scene(ROOT / "scenes" / "alike.json"))


@pytest.fixture(scope="module")
def storage() -> LanguageModel:
    return LanguageModel(load_scene(ROOT / "scenes" / "storage.json"))


@pytest.fixture(scope="module")
def spread() -> LanguageModel:
    return LanguageModel(load_scene(SESSIONS / "scenes" / "spread_cubes.json"))


def frame(model: LanguageModel, text: str) -> dict[str, Any]:
    return program_frame(model.understand_moves(text), model)


def said(f: dict[str, Any]) -> tuple[Any, Any, Any]:
    p = f["params"]
    return p["object"], p["destination"], p["part"]


# 1 --------------------------------------------------------------- an undeclared part
def test_an_undeclared_part_falls_back_to_its_twin_at_the_side_named(alike, storage) -> None:
    assert said(frame(alike, "put the blue cube in the right pouch of the organizer")) == (
        "blue_cube", "organizer", "right_section"
    )  # fmt: skip
    assert said(frame(alike, "slip the duck into the organizer's left slot")) == (
        "duck", "organizer", "left_section"
    )  # fmt: skip
    assert said(frame(alike, "drop the green cube in the back bit of the box")) == (
        "green_cube", "box", "back"
    )  # fmt: skip
    assert said(frame(alike, "put the duck in the pocket of the organizer"))[:2] == (
        "duck", "organizer"
    )  # fmt: skip
    assert said(frame(storage, "set the blue cube on the lowest tier of the rack")) == (
        "blue_cube", "rack", "bottom_shelf"
    )  # fmt: skip


# 2 --------------------------------------------------------------- a place that locates a landmark
def test_a_place_the_scene_lacks_only_says_where_the_landmark_is(alike) -> None:
    for text in (
        "put the duck on the bench in the garage",
        "place the duck onto the bench in the back room",
        "put the duck on the bench of the workshop",
    ):
        assert said(frame(alike, text))[:2] == ("duck", "bench"), text
    u = alike.understand("put the duck on the bench in the garage")
    assert u.destination is not None and "garage" in u.destination.description.set_aside


# 3 --------------------------------------------------------------- a relation as the destination
def test_a_relation_is_the_destination_beside_the_landmark(alike) -> None:
    dest = frame(alike, "set the duck down to the left of the mug")["params"]["destination"]
    assert dest == {"twin": "table", "relation": "left_of", "landmark": "mug"}
    dest = frame(alike, "put the red ball close to the box")["params"]["destination"]
    assert dest["relation"] == "near" and dest["landmark"] == "box"
    dest = frame(alike, "move the duck round the back of the green cube")["params"]["destination"]
    assert dest["relation"] == "behind" and dest["landmark"] == "green_cube"
    dest = frame(alike, "shift the green cube towards the right")["params"]["destination"]
    assert dest["relation"] == "right_of" and dest["landmark"] == "green_cube"  # beside itself
    assert frame(alike, "move the cube on the left")["params"]["destination"] is None


# 4 --------------------------------------------------------------- the middle of a group
def test_the_middle_of_a_spread_group_is_the_one_nearest_its_centre(spread) -> None:
    assert frame(spread, "take the cube in the middle")["params"]["object"] == "yellow_cube"
    assert frame(spread, "grab the middle cube")["params"]["object"] == "yellow_cube"


def test_the_middle_of_a_row_runs_along_the_row(alike) -> None:
    # three cups in a row running away from the person: the middle in depth, not in left-right
    row = {"cup_left": (0.45, 0.10, 0.05), "cup_middle": (0.60, 0.16, 0.05),
           "cup_right": (0.75, 0.05, 0.05)}  # fmt: skip
    u = alike.understand("pick the middle cup", row)
    assert u.object is not None and u.object.best == "cup_middle"


# 5 --------------------------------------------------------------- actions the arm cannot do
def test_an_action_the_arm_cannot_do_is_named_and_the_rest_taught(alike) -> None:
    f = frame(alike, "open the box and drop the duck inside")
    assert said(f)[:2] == ("duck", "box") and f["refused"] == ["open the box"]
    f = frame(alike, "put the red cube in the box and then shut it")
    assert said(f)[:2] == ("red_cube", "box") and f["refused"] == ["shut it"]
    f = frame(alike, "please switch on the lamp")
    assert f["intent"] == "unknown" and f["refused"] == ["switch on the lamp"]
    f = frame(alike, "lift the lid then put the blue cube in the box")
    assert said(f)[:2] == ("blue_cube", "box") and f["refused"] == ["lift the lid"]
    assert "refused" not in frame(alike, "put the duck close to the mug")  # "close" is no verb


def test_a_stack_then_both_moved_is_two_moves(alike) -> None:
    moves = alike.understand_moves(
        "stack the red cube on the blue cube then move both onto the right tray"
    )
    assert [(m.object.best, m.destination.best) for m in moves] == [
        ("red_cube", "blue_cube"),
        ("blue_cube", "tray_right"),
    ]
    assert moves[1].carries == "the red cube"


# 6 --------------------------------------------------------------- unknown modifiers
def test_unknown_modifiers_are_set_aside_and_the_reference_kept(alike) -> None:
    for text, obj in (
        ("grab the shiny plastic toy duck", "duck"),
        ("take the glossy ceramic mug", "mug"),
        ("pick up the acme turbo red cube", "red_cube"),
    ):
        u = alike.understand(text)
        assert u.object is not None and u.object.best == obj, text
        assert u.object.description.set_aside, text


# ----------------------------------------------------------------- what the session says
@pytest.mark.parametrize(
    ("script", "scene", "line"),
    [
        ("unsupported_action_rest_taught", "alike", "I can't open things: I only pick things up"),
        ("landmark_in_a_room", "alike", "I don't know 'workshop'."),
        ("unknown_modifiers_set_aside", "alike", "I don't know 'shiny'."),
    ],
)
def test_the_session_says_what_it_set_aside(script: str, scene: str, line: str) -> None:
    s = new_session(load_scene(ROOT / "scenes" / f"{scene}.json"))
    try:
        play(s, parse_script((SESSIONS / f"{script}.jsonl").read_text()))
        assert any(said.startswith(line) for said in robot_lines(s))
        assert s.execution_outcome["status"] == "success"
    finally:
        s.cell.close()


def test_pour_alone_is_named_not_misunderstood() -> None:
    s = new_session(load_scene(ROOT / "scenes" / "alike.json"))
    try:
        s.say("pour the cup into the box")
        assert robot_lines(s)[-1] == "I can't pour: I only pick things up and put them down."
        assert not s.state.memory
    finally:
        s.cell.close()


def test_the_middle_of_two_is_the_one_nearer_the_middle_of_their_surface(write_scene) -> None:
    doc = json.loads((SESSIONS / "scenes" / "spread_cubes.json").read_text())
    doc["twins"] = [t for t in doc["twins"] if t["id"] in ("red_cube", "blue_cube", "table")]
    for twin, xy in (("red_cube", (0.55, 0.02)), ("blue_cube", (0.62, 0.40))):
        next(t for t in doc["twins"] if t["id"] == twin)["position"][:2] = xy
    model = LanguageModel(load_scene(write_scene(doc)))
    assert frame(model, "take the cube in the middle")["params"]["object"] == "red_cube"
