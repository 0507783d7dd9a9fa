"""The fuzz tier (issue 14's habit): every input format and the language, fed by Hypothesis.

For scenes, task files, autosaves, ``studio run`` script lines, MQTT payloads and
utterances the property is the same: the input is either accepted and what comes
out is valid (finite numbers, JSON that ``allow_nan=False`` can write), or it is
refused with the format's own error whose message is one line. Anything else (a
traceback, an OverflowError, a RecursionError, NaN in the output) fails.

Inputs are the shipped documents mutated (a node replaced by a hostile value) and
raw hostile text (NaN, 1e400, 400-digit integers, deep nesting, junk). The tier is
marked ``fuzz``; it runs in the full suite (``.ci/run``) and in about a minute:
``python -m pytest -q -m fuzz``.
"""

from __future__ import annotations

import json
import math
import tempfile
import warnings
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from studio.cli.parse import frame
from studio.cli.run import ScriptError, parse_line
from studio.dialogue.language import LanguageModel
from studio.formats.autosave import AutosaveError, read_autosave
from studio.formats.taskfile import TaskFileError, load_task
from studio.remote import protocol
from studio.scene import SceneError, load_scene

pytestmark = pytest.mark.fuzz

ROOT = Path(__file__).resolve().parents[2]
#: One folder for the examples' files (Hypothesis reruns a test body many times per fixture).
FILES = Path(tempfile.mkdtemp(prefix="teachin-fuzz-"))
FUZZ = settings(
    max_examples=120,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    derandomize=True,  # the same examples every run: the tier never flakes in CI
)

HOSTILE_NUMBERS = st.sampled_from(
    [math.nan, math.inf, -math.inf, 1e308, -1e400, 10**400, -(10**30), 2**63, 1e-320, -0.0]
)
SCALARS = (
    st.none()
    | st.booleans()
    | st.integers()
    | st.floats(allow_nan=True, allow_infinity=True)
    | HOSTILE_NUMBERS
    | st.text(max_size=30)
)
JSON_VALUES = st.recursive(
    SCALARS,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4)
    ),
    max_leaves=12,
)
RAW_TEXT = st.one_of(
    st.text(max_size=200),
    st.sampled_from(
        [
            "[" * 5000 + "]" * 5000,
            '{"a":' * 3000 + "1" + "}" * 3000,
            "[" + "9" * 5000 + "]",
            '{"x": NaN}',
            "[Infinity, -Infinity]",
            "\ufeff{}",
            "",
            "null",
        ]
    ),
)


def as_file(text: str, name: str) -> Path:
    """The example as a file, read back by the studio's own loader (as a person's file is)."""
    path = FILES / name
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    return path


def dumps_any(value: Any) -> str:
    """JSON text of any value, NaN and Infinity included (what a careless writer emits)."""
    return json.dumps(value, allow_nan=True, default=str)


@st.composite
def mutated(draw: st.DrawFn, base: Any) -> Any:
    """``base`` with a few nodes replaced by hostile values (or deleted, or added to)."""

    def walk(node: Any, depth: int) -> Any:
        if draw(st.integers(0, 9)) == 0:
            return draw(JSON_VALUES)
        if isinstance(node, dict) and node:
            out = {k: walk(v, depth + 1) for k, v in node.items()}
            if draw(st.integers(0, 12)) == 0:
                out.pop(draw(st.sampled_from(sorted(out))), None)
            if draw(st.integers(0, 12)) == 0:
                out[draw(st.text(max_size=8))] = draw(JSON_VALUES)
            return out
        if isinstance(node, list) and node:
            return [walk(v, depth + 1) for v in node]
        return node

    return walk(base, 0)


def documents(base: Any) -> st.SearchStrategy[str]:
    return st.one_of(mutated(base).map(dumps_any), RAW_TEXT)


def one_line(exc: BaseException) -> None:
    for line in str(exc).splitlines() or [""]:
        assert line.strip(), f"an empty line in {exc!r}"
    assert "Traceback" not in str(exc)


def assert_finite_json(value: Any) -> None:
    json.dumps(value, allow_nan=False)  # raises ValueError on NaN/Infinity


SCENE = load_scene()
WORKBENCH = json.loads((ROOT / "scenes" / "workbench.json").read_text())
TASK = json.loads(
    json.dumps(
        {
            "format": "teachin-task/1",
            "scene": {"name": SCENE.name, "hash": SCENE.content_hash},
            "parameters": {
                "object": {"value": "red_cube", "provenance": {"modality": "speech"}},
                "destination": {"value": "box", "provenance": {"modality": "pointing"}},
                "force": {"value": 20.0},
                "postgrasp": {"value": {"position": [0, 0, 0.2], "wxyz": [0, 1, 0, 0]}},
            },
        }
    )
)
AUTOSAVE = {
    "format": "teachin-autosave/1",
    "scene": {"name": SCENE.name, "hash": SCENE.content_hash},
    "saved_at": "2026-12-16T20:00:00Z",
    "memory": {"object": "red_cube", "force": 20.0},
    "provenance": {"object": {"modality": "speech", "session_s": 1.0, "time": None}},
    "completed_tasks": [],
}


@FUZZ
@given(documents(WORKBENCH))
def test_fuzz_scene_documents(text):
    path = as_file(text, "scene.json")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            scene = load_scene(path)
    except SceneError as exc:
        one_line(exc)
        return
    for t in scene.twins:
        assert all(math.isfinite(v) for v in (*t.position, *t.size, t.yaw, t.mass))


@FUZZ
@given(documents(TASK))
def test_fuzz_task_documents(text):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            task = load_task(as_file(text, "task.json"), SCENE)
    except TaskFileError as exc:
        assert exc.problems and all("\n" not in p and p for p in exc.problems)
        return
    assert_finite_json(task.to_json())


@FUZZ
@given(documents(AUTOSAVE))
def test_fuzz_autosave_documents(text):
    try:
        saved = read_autosave(as_file(text, "autosave.json"), SCENE)
    except AutosaveError as exc:
        one_line(exc)
        return
    assert_finite_json(saved.to_json(SCENE))


SCRIPT_LINES = [
    {"say": "pick the red cube"},
    {"point": "red_cube", "t": 1.0},
    {"point": {"origin": [1.4, 0, 0.5], "direction": [-1, 0, -0.5]}},
    {"point": {"at": [0.5, 0.1, 0.0]}},
    {"confirm": True},
    {"guide": {"position": [0.5, 0.0, 0.3], "wxyz": [0, 1, 0, 0]}},
    {"wait": 2},
]


@FUZZ
@given(st.one_of(*(documents(line) for line in SCRIPT_LINES)))
def test_fuzz_script_lines(raw):
    if "\n" in raw or "\r" in raw:
        raw = raw.splitlines()[0] if raw.splitlines() else ""
    try:
        ev = parse_line(raw, 7)
    except ScriptError as exc:
        one_line(exc)
        assert str(exc).startswith("line 7:")
        return
    assert ev.t is None or math.isfinite(ev.t)
    assert_finite_json({"v": ev.value if not hasattr(ev.value, "to_json") else ev.value.to_json()})


COMMAND = {
    "version": "teachin-mqtt/1",
    "seq": 3,
    "stamp": 1.7e9,
    "id": "s:1",
    "client": "s",
    "kind": "move_joints",
    "pose": None,
    "joints": [0.3, -1.9, 1.9, -1.571, -1.571, 0.0],
    "force": None,
    "speed": 1.0,
    "until_contact": False,
    "linear": False,
    "watch_held": None,
}
STATE = {
    "version": "teachin-mqtt/1", "seq": 3, "stamp": 1.7e9, "session": "r",
    "joints": [0.0] * 6, "tcp": {"position": [0.5, 0, 0.5], "wxyz": [0, 1, 0, 0]},
    "gripper_width": 0.08, "gripper_closed": False, "held": None, "busy": False, "time": 1.0,
    "active": [],
}  # fmt: skip


@FUZZ
@given(st.one_of(documents(COMMAND), documents(STATE)), st.sampled_from(["command", "state"]))
def test_fuzz_mqtt_payloads(text, kind):
    try:
        data = protocol.decode(kind, text.encode("utf-8", "surrogatepass"))
        if kind == "command":
            command = protocol.command_from(data)
            assert command.joints is None or all(abs(v) <= 6.3 for v in command.joints)
        else:
            state = protocol.state_from(data, True)
            assert all(math.isfinite(v) for v in state.joints)
    except protocol.PayloadError as exc:
        one_line(exc)


LANGUAGE = LanguageModel(SCENE)
WORDS = st.sampled_from(
    "pick place put the red blue cube box tray it this there that lift by 30 cm "
    "1e400 100000000000000000000000000000 nan inf newtons N with gently from above side "
    "undo stop go start over yes no not , . ? 0,3 -5 ½ 🤖 é".split()
)


@FUZZ
@given(st.one_of(st.lists(WORDS, max_size=14).map(" ".join), st.text(max_size=80)))
def test_fuzz_utterances_parse_to_json(text):
    assert_finite_json(frame(LANGUAGE.understand(text), LANGUAGE))


@settings(max_examples=25, deadline=None, derandomize=True)
@given(st.lists(st.one_of(st.lists(WORDS, max_size=10).map(" ".join), st.text(max_size=40)),
                min_size=1, max_size=4))  # fmt: skip
def test_fuzz_utterances_in_a_session_never_raise(texts):
    from cells import new_session

    s = new_session(SCENE)
    try:
        for text in texts:
            s.say(text)
            s.advance(0.5)
        assert_finite_json(s.docs.result_json())
    finally:
        s.cell.close()


def _studio(*args: str, stdin: str | None = None) -> Any:
    import subprocess
    import sys

    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *args],
        capture_output=True, text=True, timeout=120, input=stdin,
    )  # fmt: skip


def assert_cli_contract(proc: Any, cmd: str) -> None:
    """Exit 0/1/3 with JSON on stdout, or exit 2 with one ``studio CMD: error:`` line."""
    assert "Traceback" not in proc.stderr, proc.stderr[-2000:]
    if proc.returncode == 2:
        errors = [line for line in proc.stderr.splitlines() if ": error: " in line]
        assert len(errors) == 1 and errors[0].startswith(f"studio {cmd}: error:"), proc.stderr
        return
    assert proc.returncode in (0, 1, 3), (proc.returncode, proc.stderr[-2000:])
    json.loads(proc.stdout, parse_constant=lambda c: pytest.fail(f"{c} in the output"))


@settings(max_examples=6, deadline=None, derandomize=True)
@given(st.lists(st.one_of(*(documents(line) for line in SCRIPT_LINES)), min_size=1, max_size=3))
def test_fuzz_studio_run_scripts_end_to_end(lines):
    script = as_file("\n".join(x.replace("\n", " ") for x in lines) + "\n", "script.jsonl")
    assert_cli_contract(_studio("run", str(script), "--robot", "kinematic"), "run")


@settings(max_examples=6, deadline=None, derandomize=True)
@given(documents(WORKBENCH))
def test_fuzz_studio_parse_with_a_fuzzed_scene_end_to_end(text):
    scene = as_file(text, "cli_scene.json")
    assert_cli_contract(_studio("parse", "pick the red cube", "--scene", str(scene)), "parse")
