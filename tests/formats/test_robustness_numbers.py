"""Issue 14, items 10, 11 and 17: hostile numbers and nesting in every input format.

One reader (studio.jsonio) refuses NaN, infinities, huge magnitudes, long integers and
deep nesting for scenes, tasks, autosaves, script lines, MQTT payloads and ``--move``;
each refusal is one line and exit 2, never a traceback, never NaN in the output.
"""

from __future__ import annotations

import json

import pytest
from cells import new_session
from command import studio

from studio import jsonio
from studio.pose import is_number, is_vector
from studio.remote import protocol
from studio.task.model import Param

HUGE_INT = "1" + "0" * 400
GIANT_INT = "7" * 5000  # beyond Python's 4,300-digit int conversion limit
DEEP = "[" * 100_000 + "]" * 100_000


def one_line_error(proc, cmd: str) -> str:
    """The process failed with exit 2 and exactly one ``studio CMD: error:`` line."""
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-2000:])
    assert "Traceback" not in proc.stderr
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"studio {cmd}: error:"), proc.stderr[-2000:]
    return lines[0]


@pytest.mark.parametrize(
    "text, why",
    [
        ("[NaN]", "NaN is not a number"),
        ('{"a": Infinity}', "Infinity is not a number"),
        ("[-Infinity]", "-Infinity is not a number"),
        ("[1e400]", "beyond"),
        ("[1e308]", "beyond"),
        (f"[{HUGE_INT}]", "401 digits"),
        (f"[{GIANT_INT}]", "5000 digits"),
        (DEEP, "nested deeper"),
        ("[" * 40 + "]" * 40, "nested deeper"),
        ('{"a": ', "line 1, column 7"),
    ],
)
def test_the_one_reader_refuses_what_is_not_plain_json(text, why):
    with pytest.raises(jsonio.JsonInputError) as info:
        jsonio.loads(text)
    assert why in str(info.value) and "\n" not in str(info.value)


def test_the_one_reader_keeps_ordinary_documents():
    doc = {"a": [1, -2.5, 1e-9, 1.7e9, {"b": [[True, None, "x"]]}], "seq": 123456789012}
    assert jsonio.loads(json.dumps(doc)) == doc


@pytest.mark.parametrize(
    "value, ok",
    [
        (1, True),
        (2.5, True),
        (float("nan"), False),
        (float("inf"), False),
        (10**400, False),
        (1e300, False),
        (True, False),
        ("1", False),
    ],
)
def test_is_number_rejects_nan_infinity_and_huge_ints(value, ok):
    assert is_number(value) is ok
    assert is_vector([0.0, value, 0.0], 3) is ok


def _scene_doc(position):
    return (
        '{"format": "teachin-scene/1", "name": "x", "twins": [{"id": "c", "name": "cube",'
        f' "position": {position}}}]}}'
    )


@pytest.mark.parametrize(
    "position", ["[NaN, 0, 0]", "[1e308, 0, 0]", f"[{HUGE_INT}, 0, 0]", "[Infinity, 0, 0]"]
)
def test_a_scene_with_a_bad_number_is_one_line_exit_2(tmp_path, position):
    path = tmp_path / "s.json"
    path.write_text(_scene_doc(position))
    line = one_line_error(studio("pick", "c", "--to", "c", "--scene", str(path)), "pick")
    assert "not valid JSON" in line


def test_a_deeply_nested_scene_is_one_line_exit_2(tmp_path):
    path = tmp_path / "s.json"
    path.write_text(DEEP)
    assert "nested deeper" in one_line_error(
        studio("pick", "c", "--to", "c", "--scene", str(path)), "pick"
    )


def test_a_task_with_a_400_digit_integer_or_deep_nesting_is_refused(tmp_path):
    for i, body in enumerate(
        [
            '{"format": "teachin-task/1", "scene": {"name": "workbench", "hash": "x"},'
            f' "parameters": {{"force": {{"value": {HUGE_INT}}}}}}}',
            DEEP,
            f"[{GIANT_INT}]",
        ]
    ):
        path = tmp_path / f"t{i}.json"
        path.write_text(body)
        assert "not valid JSON" in one_line_error(studio("replay", str(path)), "replay")


@pytest.mark.parametrize(
    "line",
    [
        '{"wait": NaN}',
        f'{{"wait": {HUGE_INT}}}',
        f'{{"wait": {GIANT_INT}}}',
        '{"say": "go", "t": Infinity}',
        '{"point": {"at": [1e400, 0, 0]}}',
        '{"guide": {"position": [NaN, 0, 0.3], "wxyz": [0, 1, 0, 0]}}',
        "[" * 50_000 + "]" * 50_000,
    ],
)
def test_a_script_line_with_a_bad_number_is_one_line_exit_2(tmp_path, line):
    path = tmp_path / "s.jsonl"
    path.write_text(line + "\n")
    assert "line 1" in one_line_error(studio("run", str(path)), "run")


@pytest.mark.parametrize("move", [f"red_cube={HUGE_INT},0", "red_cube=nan,0", "red_cube=1e400,0"])
def test_move_with_a_huge_number_is_one_line_exit_2(tmp_path, move):
    task = tmp_path / "t.json"
    task.write_text("{}")
    proc = studio("replay", str(task), "--move", move, "--scene", "workbench")
    assert proc.returncode == 2 and "Traceback" not in proc.stderr


@pytest.mark.parametrize(
    "payload",
    [
        b'{"version": "teachin-mqtt/1", "seq": 1, "stamp": 1, "joints": [NaN]}',
        ('{"joints": [' + HUGE_INT + "]}").encode(),
        ('{"joints": [' + GIANT_INT + "]}").encode(),
        b"[" * 100_000 + b"]" * 100_000,
        b"\xff\xfe",
    ],
)
def test_mqtt_payloads_with_bad_numbers_are_a_payload_error(payload):
    with pytest.raises(protocol.PayloadError):
        protocol.decode("command", payload)


def _settle(s, limit=120.0):
    t = 0.0
    while s.busy and t < limit:
        s.advance(1 / 30)
        t += 1 / 30


def test_an_absurd_lift_is_bounded_with_a_reply_and_the_task_still_runs(scene):
    s = new_session(scene)
    try:
        s.say("pick the red cube and put it in the box")
        s.advance(1.5)
        while s.dialogue_state == "Confirm":
            _settle(s)
            s.confirm(True)
        s.say(f"lift it {HUGE_INT} m")
        s.advance(1.5)
        post = s.docs.params_json()["postgrasp"]
        assert post is not None and 0.1 < post["position"][2] <= 0.5
        said = " ".join(t.text for t in s.transcript if t.who == "robot")
        assert "higher than I can lift it" in said
        json.dumps(s.docs.result_json(), allow_nan=False)  # the output stays JSON
        s.say("go")
        _settle(s)
        assert s.dialogue_state == "Done", s.docs.result_json()["transcript"][-3:]
        assert s.execution_outcome["status"] == "success"
        assert s.state.memory[Param.O] == "red_cube"
    finally:
        s.cell.close()


def test_parse_of_an_absurd_number_prints_json(tmp_path):
    proc = studio("parse", f"lift it {HUGE_INT} m with 1e400 newtons")
    assert proc.returncode == 0, proc.stderr
    json.loads(proc.stdout, parse_constant=lambda c: pytest.fail(f"{c} in the output"))
