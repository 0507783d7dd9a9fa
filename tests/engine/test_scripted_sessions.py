"""The scripted sessions in tests/data/sessions, each against its expected result."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cells import new_session
from sessions import SESSIONS, played_as_expected

from studio.cli.run import parse_script, play
from studio.paths import ROOT
from studio.scene import load_scene


@pytest.mark.parametrize("script", SESSIONS, ids=lambda p: p.stem)
def test_scripted_session(script):
    spec = json.loads(script.with_suffix(".expected.json").read_text())
    played_as_expected(new_session(load_scene(ROOT / spec["scene"])), script, spec)


def test_there_are_enough_sessions():
    assert len(SESSIONS) >= 5


def test_next_to_a_landmark_lands_beside_it(scene):
    session = new_session(scene)
    try:
        play(
            session,
            parse_script(
                (
                    Path(__file__).parents[1] / "data" / "sessions" / "beside_landmark.jsonl"
                ).read_text()
            ),
        )
        ball = session.cell.world.pose_of("red_ball").position
        mug = session.cell.world.pose_of("mug").position
        gap = ((ball[0] - mug[0]) ** 2 + (ball[1] - mug[1]) ** 2) ** 0.5
        assert 0.06 < gap < 0.2
    finally:
        session.cell.close()
