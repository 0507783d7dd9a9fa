"""The scripted sessions of tests/data/sessions and how one is judged against its expected result.

Shared by tests/engine (each session on the kinematic arm) and tests/rtde (through the stand-in).
"""

from __future__ import annotations

from pathlib import Path

from studio.cli.run import parse_script, play

SESSIONS = sorted((Path(__file__).parent / "data" / "sessions").glob("*.jsonl"))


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
