"""``studio parse`` frames carry the reply the dialogue would give, so an empty frame says why.

Each reply is checked against a real session (the kinematic cell) told the same words:
the frame's ``reply`` is what that session's robot says first.
"""

from __future__ import annotations

import json

import pytest

from studio.cli import main
from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.scene import load_scene

CASES = [
    ("kitchen", "pick the red cube"),  # absent
    ("alike", "pick the cup"),  # ambiguous: four cups, the first is asked about
    ("workbench", "florp the wibble"),  # no word known
    ("workbench", "pick the florpy red cube"),  # one unknown word
    ("workbench", "pick the table"),  # not graspable
    ("workbench", "put the red cube on the lamp"),  # the lamp is not here
    ("workbench", "pick the red cube and put it in the box"),
]


def parsed(text: str, scene: str, capsys: pytest.CaptureFixture[str]) -> dict:
    assert main(["parse", text, "--scene", scene]) == 0
    return json.loads(capsys.readouterr().out)


def session_says(scene_name: str, text: str) -> str:
    scene = load_scene(scene_name)
    session = Session(scene, kinematic_cell(scene), ghost_cell=kinematic_cell)
    session.say(text)
    session.advance(0.2)
    return " ".join(t.text for t in session.transcript if t.who == "robot")


@pytest.mark.parametrize("scene, text", CASES)
def test_the_reply_is_what_the_session_says(scene, text, capsys):
    assert parsed(text, scene, capsys)["reply"] == session_says(scene, text)


def test_an_absent_thing_says_there_is_none(capsys):
    f = parsed("pick the red cube", "kitchen", capsys)
    assert f["params"]["object"] is None and f["candidates"]["object"] == []
    assert f["reply"].startswith("I don't see the red cube here; I see the apple")


def test_a_count_that_selects_nothing_says_so(capsys):
    f = parsed("put the two cups in the box", "alike", capsys)
    assert f["reply"] == "I see four cups; which two?"
    assert session_says("alike", "put the two cups in the box").startswith(f["reply"])


def test_a_command_has_no_reply_of_its_own(capsys):
    assert parsed("go", "workbench", capsys)["reply"] is None


def test_batch_frames_carry_the_reply_too(tmp_path, capsys):
    batch = tmp_path / "b.jsonl"
    batch.write_text(
        json.dumps({"text": "pick the red cube", "scene": "kitchen"})
        + "\n"
        + json.dumps({"text": "florp", "scene": "workbench"})
        + "\n"
    )
    assert main(["parse", "--batch", str(batch)]) == 0
    frames = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert frames[0]["reply"].startswith("I don't see the red cube here")
    assert frames[1]["reply"].startswith("Sorry, I didn't understand that.")
