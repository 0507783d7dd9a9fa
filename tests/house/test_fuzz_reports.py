"""The fuzz tier over what issue 22 hardened: recordings read into ``studio report``, program
files, and the MQTT command path as the robot takes it (presence, ledger, budget).

Same property as :mod:`test_fuzz`: accepted and everything downstream works (the
summary, the HTML page, the CSV), or refused with the format's own one-line error.
"""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st
from test_fuzz import COMMAND, FUZZ, SCENE, TASK, as_file, documents, dumps_any, mutated, one_line

from studio.formats.program_file import load_program
from studio.formats.recording import FORMAT, RecordingError, read_recording
from studio.formats.taskfile import TaskFileError
from studio.remote import protocol
from studio.study.metrics import session_metrics
from studio.study.report import FORMULA_STARTS, report_html, spreadsheet_cell, write_csv

pytestmark = pytest.mark.fuzz

HEADER = {
    "recording": {
        "format": FORMAT,
        "scene": {"name": SCENE.name, "content_hash": SCENE.content_hash, "path": None},
        "studio": "0", "robot": "kinematic", "participant": "P01", "condition": "speech",
        "started": "2026-12-22T10:00:00+00:00",
    }
}  # fmt: skip
LINES = [
    {"say": "pick up the red cube", "t": 0.5},
    {"observed": {"state": "Confirm", "executing": False, "candidate": "red_cube", "params": {}}, "t": 0.6},
    {"confirm": True, "t": 1.0},
    {"label": {"participant": "=1+1", "condition": "a$^$b"}, "t": 1.1},
    {"robot": "Do you mean the red cube?", "t": 1.2},
    {"executed": {"status": "success", "sim_seconds": 3.0, "message": "done"}, "t": 5.0},
]  # fmt: skip
PROGRAM = {
    "format": "teachin-program/1",
    "scene": {"name": SCENE.name, "hash": SCENE.content_hash},
    "steps": [
        TASK,
        {**TASK, "parameters": {**TASK["parameters"], "destination": {"value": "tray"}}},
    ],
}


@st.composite
def recordings(draw: st.DrawFn) -> str:
    header = draw(documents(HEADER))
    lines = [draw(st.one_of(mutated(line).map(dumps_any), st.just(json.dumps(line))))
             for line in LINES]  # fmt: skip
    return "\n".join([header, *lines]) + draw(st.sampled_from(["\n", "", '\n{"say"']))


@FUZZ
@given(recordings())
def test_fuzz_recordings_into_the_report(text):
    path = as_file(text, "r.jsonl")
    try:
        rec = read_recording(path)
    except RecordingError as exc:
        one_line(exc)
        assert "r.jsonl" in str(exc)
        return
    metrics = session_metrics(rec)
    page = report_html([metrics], "fuzz")
    assert "<script" not in page.split("<svg", 1)[0].lower()
    write_csv([metrics], path.with_suffix(".csv"))
    for value in metrics.row().values():
        cell = spreadsheet_cell(value)
        assert not (isinstance(cell, str) and cell.startswith(FORMULA_STARTS))


@FUZZ
@given(documents(PROGRAM))
def test_fuzz_program_files(text):
    path = as_file(text, "program.json")
    try:
        program = load_program(path, SCENE)
    except TaskFileError as exc:
        for line in str(exc).splitlines():
            assert line.strip() and "Traceback" not in line
        return
    assert len(program.steps) >= 1
    json.dumps(program.to_json(), allow_nan=False)


@FUZZ
@given(documents(COMMAND))
def test_fuzz_mqtt_commands_as_the_robot_reads_them(text):
    """The decoder, then what the robot takes from a command (its id and client for the
    presence check and the ledger, the command itself)."""
    try:
        data = protocol.decode("command", text.encode("utf-8", "surrogatepass"))
    except protocol.PayloadError as exc:
        one_line(exc)
        return
    assert isinstance(data["id"], str) and 0 < len(data["id"]) <= 128
    assert isinstance(data["client"], str)
    try:
        command = protocol.command_from(data)
    except protocol.PayloadError as exc:
        one_line(exc)
        return
    assert command.joints is None or all(math.isfinite(v) for v in command.joints)
