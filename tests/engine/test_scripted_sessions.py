"""The scripted sessions in tests/data/sessions, each against its expected result."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from cells import new_session

from studio.cli.run import parse_script, play
from studio.paths import ROOT
from studio.scene import load_scene

SESSIONS = sorted((Path(__file__).parents[1] / "data" / "sessions").glob("*.jsonl"))


def subset_mismatches(expected, actual, where=""):
    """Every expected key must match; extra keys in the actual result are fine."""
    if isinstance(expected, dict):
        if not isinstance(actual, dict):
            return [f"{where}: expected an object, got {actual!r}"]
        out = []
        for k, v in expected.items():
            out += subset_mismatches(v, actual.get(k), f"{where}.{k}")
        return out
    return [] if expected == actual else [f"{where}: expected {expected!r}, got {actual!r}"]


def played_as_expected(session, script, spec) -> dict:
    """Play the script on the session (closed afterwards); the result must hold what the spec
    expects, or the failure shows what differs and the transcript. Returns the result."""
    try:
        play(session, parse_script(script.read_text()))
        result = session.docs.result_json()
    finally:
        session.cell.close()
    problems = subset_mismatches(spec["expect"], result)
    transcript = "\n".join(f"{t['who']}: {t['text']}" for t in result["transcript"])
    assert not problems, "\n".join(problems) + "\n" + transcript
    return result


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
