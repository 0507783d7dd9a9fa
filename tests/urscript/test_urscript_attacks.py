"""The export and the replay attacked as a crafted file would: each defect of issue 21 found
by the adversarial sweep, reproduced, and refused in one line with nothing moved.

- code injection through a scene name, a task (file) name or a twin id (a newline in a
  ``#`` comment ends it; the rest of the line is code on the controller);
- replay that never ends, or ends in a traceback (budget, recursion, types);
- a header ``# scene:`` that escapes the scenes folder; scripts and programs without
  size bounds; a scene name with a space; a dry run that trusted the editable header.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from command import Ran
from command import studio as run_studio

from studio import __version__, schemas
from studio.formats.program_file import MAX_STEPS, program_from_json
from studio.formats.taskfile import TaskFileError, load_task, task_from_json
from studio.kinematic import kinematic_cell
from studio.paths import ROOT, SCENES_DIR
from studio.scene import SceneError, load_scene, scene_from_dict
from studio.urscript.dry_run import DryRun, DryRunError
from studio.urscript.emit import ExportOptions
from studio.urscript.export import export_urscript
from studio.urscript.parse import MAX_DEPTH, MAX_SCRIPT_BYTES, ScriptSyntaxError, parse_script
from studio.urscript.safe_text import comment_safe

DATA = Path(__file__).parents[1] / "data"
PAPER_TASK = DATA / "paper_task.json"
GOLDEN = (DATA / "paper_task.script").read_text()
INJECTED = 'x\nsocket_open("10.0.0.66", 4444, "evil")\nset_digital_out(0, True)\n# '


def studio(*args: str) -> Ran:
    return run_studio(*args, cwd=ROOT)


def one_error_line(res: Ran, command: str) -> str:
    """The run was refused with exit 2 and exactly one error line, no traceback."""
    assert res.returncode == 2, (res.returncode, res.stderr[-2000:])
    lines = [ln for ln in res.stderr.splitlines() if "warning:" not in ln]
    assert len(lines) == 1 and lines[0].startswith(f"studio {command}: error: "), res.stderr
    assert "Traceback" not in res.stderr
    return lines[0]


def code_lines(text: str) -> list[str]:
    """The lines the controller would run: everything that is not blank or a comment."""
    out = []
    for line in text.splitlines():
        code = line.split("#", 1)[0].strip() if not line.lstrip().startswith("#") else ""
        if code:
            out.append(code)
    return out


def renamed_workbench(name: str) -> dict:
    doc = json.loads((SCENES_DIR / "workbench.json").read_text())
    doc["name"] = name
    return doc


# ----- 1. code injection -------------------------------------------------------------------


def test_the_safe_comment_text_keeps_every_character_on_one_printable_line():
    for evil in ("a\nb", "a\r\nb", "a\u2028b", "a\u2029b", "a\x85b", "a\x0bb", "a\x00b", "\u202e"):
        safe = comment_safe(evil)
        assert safe.isprintable() and len(safe.splitlines()) == 1, repr(safe)
    assert comment_safe("workbench (sha256:ab)") == "workbench (sha256:ab)"
    assert len(comment_safe("x" * 10_000)) <= 160


def test_a_scene_name_cannot_put_code_into_the_program():
    """The root: even a scene that got past the schema writes its name as a comment."""
    scene = load_scene()
    object.__setattr__(scene, "name", INJECTED)  # as if the schema had let it through
    task = load_task(PAPER_TASK)
    object.__setattr__(task, "scene_name", INJECTED)
    text = export_urscript(
        task, scene, ExportOptions(), "t.json", __version__, ideal_cell=kinematic_cell
    )
    assert not any("socket_open" in c or "set_digital_out" in c for c in code_lines(text))
    assert "set_digital_out" not in {c.name for c in parse_script(text).body if hasattr(c, "name")}


def test_a_task_name_cannot_put_code_into_the_program():
    task, scene = load_task(PAPER_TASK), load_scene()
    text = export_urscript(
        task, scene, ExportOptions(), INJECTED, __version__, ideal_cell=kinematic_cell
    )
    assert not any("socket_open" in c or "set_digital_out" in c for c in code_lines(text))
    assert code_lines(text) == code_lines(
        export_urscript(
            task, scene, ExportOptions(), "t.json", __version__, ideal_cell=kinematic_cell
        )
    )


@pytest.mark.parametrize(
    "name",
    [INJECTED, "workbench\n", "a\u2028b", "<img src=x>", "x" * 81, ""],
    ids=["newline-code", "trailing-newline", "line-separator", "markup", "too-long", "empty"],
)
def test_a_scene_name_that_is_not_one_printable_line_is_refused(name):
    with pytest.raises(SceneError, match="name"):
        scene_from_dict(renamed_workbench(name))


def test_a_twin_id_with_a_trailing_newline_fails_the_schema():
    """Python's re.search lets ``$`` match before a final newline: the patterns exclude it."""
    doc = renamed_workbench("workbench")
    doc["twins"][0]["id"] += "\n"
    with pytest.raises(SceneError, match=r"twin #1, field 'id'") as err:
        scene_from_dict(doc)
    assert "\n" not in str(err.value)
    for name in ("scene", "task", "mqtt", "program", "autosave", "recording"):
        text = json.dumps(schemas.schema(name))
        for pattern in re.findall(r'"pattern": "((?:[^"\\]|\\.)*)"', text):
            ends = ("$(?!\\n)", "(?![\\s\\S])")  # both refuse a final newline
            assert json.loads(f'"{pattern}"').endswith(ends), (name, pattern)


def test_a_task_whose_scene_name_has_a_newline_is_refused():
    doc = json.loads(PAPER_TASK.read_text())
    doc["scene"]["name"] = "workbench\n"
    with pytest.raises(TaskFileError, match="scene.name"):
        task_from_json(doc)


# ----- 2 and 3. replay that never ends, or ends in a traceback -----------------------------


def _with(statement: str, after: str = "  rq_activate_and_wait()") -> str:
    """The golden program with ``statement`` after the line that starts with ``after``."""
    end = GOLDEN.index("\n", GOLDEN.index("\n" + after) + 1)
    return GOLDEN[:end] + "\n" + statement + GOLDEN[end:]


ATTACKS = [
    ("  x = 1/0", r"line 14, column 8: division by zero"),
    ('  x = "a" * 3', r"line 14, column 11: '\*' needs numbers, got a string"),
    ('  sleep("abc")', r"line 14, column 3: sleep\(a string\)"),
    ('  movej([0, -1.9, 1.9, -1.571, -1.571, 0], r="x")', r"line 14, column 3: movej: r must"),
    ("  x = [1]\n  while True:\n    x = x + x\n  end", r"line 16, column 11: '\+' needs numbers"),
    (
        "  x = " + "- " * 500 + "1",
        rf"line 14, column \d+: an expression nested more than {MAX_DEPTH}",
    ),
    ("  x = " + "not " * 500 + "True", r"line 14, column \d+: an expression nested"),
    ("  x = " + "+".join(["1"] * 5000), r"line 14, column 7: an expression nested"),
    ("  x = 1e308 * 10", r"line 14, column 13: '\*' gives inf"),
    ("  sleep(61)", r"line 14, column 3: sleep\(61\)"),
    ("  y = z + 1", r"line 14, column 7: 'z' is not assigned"),
    ("  while 1:\n    sleep(0.1)\n  end", r"line 14: a while condition must be a boolean, got a n"),
]


@pytest.mark.parametrize("statement, message", ATTACKS, ids=[a[1][:30] for a in ATTACKS])
def test_a_crafted_statement_is_refused_in_one_line_before_anything_moves(statement, message):
    scene = load_scene()
    cell = kinematic_cell(scene)
    before = cell.state().joints
    try:
        with pytest.raises((DryRunError, ScriptSyntaxError)) as err:
            DryRun(parse_script(_with(statement)), cell, scene)
        assert re.search(message, str(err.value)), str(err.value)
        assert "\n" not in str(err.value)
        assert cell.state().joints == before
    finally:
        cell.close()


def test_a_bad_sleep_at_the_very_end_is_refused_before_the_first_motion():
    """It used to fail only after the whole pick-and-place had moved."""
    text = _with('  sleep("abc")', after="  movel(p[-0.35, -0.62, 0.195")
    scene = load_scene()
    cell = kinematic_cell(scene)
    try:
        with pytest.raises(DryRunError, match=r"sleep\(a string\)"):
            DryRun(parse_script(text), cell, scene)
        assert cell.state().joints == kinematic_cell(scene).state().joints
    finally:
        cell.close()


@pytest.mark.parametrize(
    "loop",
    ["  while True:\n    x = 1\n  end", "  while True:\n    set_payload(1)\n  end"],
    ids=["no-robot-time", "set-payload"],
)
def test_a_loop_that_takes_no_robot_time_ends_within_the_step_budget(loop):
    scene = load_scene()
    cell = kinematic_cell(scene)
    try:
        dry = DryRun(parse_script(_with(loop)), cell, scene)
        with pytest.raises(DryRunError, match=r"line 15: .*more than \d+ interpreter steps"):
            dry.run()
    finally:
        cell.close()


@pytest.mark.parametrize(
    "statement",
    ["  x = 1/0", '  sleep("abc")', '  movej([0, -1.9, 1.9, -1.571, -1.571, 0], r="x")'],
    ids=["div0", "sleep-str", "r-str"],
)
def test_replay_refuses_with_exit_2_and_one_line(tmp_path, statement):
    path = tmp_path / "crafted.script"
    path.write_text(_with(statement))
    res = studio("replay", str(path))
    assert "line 14, column" in one_error_line(res, "replay") and res.stdout == ""


def test_a_loop_without_end_in_replay_is_one_line_exit_2(tmp_path):
    path = tmp_path / "loop.script"
    path.write_text(_with("  while True:\n    x = 1\n  end"))
    assert "interpreter steps" in one_error_line(studio("replay", str(path)), "replay")


# ----- 6. the header's scene never names a path ----------------------------------------------


def test_the_header_scene_cannot_name_a_file_outside_the_scenes(tmp_path):
    elsewhere = tmp_path / "x.json"
    elsewhere.write_text(json.dumps(renamed_workbench("x")))
    rel = Path("../" * 12) / elsewhere.relative_to("/")
    name = str(rel.with_suffix(""))
    text = GOLDEN.replace("# scene: workbench (", f"# scene: {name} (", 1)
    path = tmp_path / "escape.script"
    path.write_text(text)
    line = one_error_line(studio("replay", str(path)), "replay")
    assert "not a scene in" in line and "--scene" in line


# ----- 7. size bounds ---------------------------------------------------------------------


def test_a_script_over_a_megabyte_is_refused_unread(tmp_path):
    path = tmp_path / "big.script"
    path.write_text(GOLDEN + "#" * MAX_SCRIPT_BYTES)
    line = one_error_line(studio("replay", str(path)), "replay")
    assert f"more than the {MAX_SCRIPT_BYTES}" in line
    with pytest.raises(ScriptSyntaxError, match="bytes, more than"):
        parse_script(GOLDEN + "#" * MAX_SCRIPT_BYTES)


def test_a_program_of_more_than_a_thousand_steps_is_refused_in_one_line():
    task = json.loads(PAPER_TASK.read_text())
    doc = {
        "format": "teachin-program/1",
        "scene": task["scene"],
        "steps": [task] * (MAX_STEPS + 1),
    }
    with pytest.raises(TaskFileError) as err:
        program_from_json(doc)
    assert len(err.value.problems) == 1 and f"at most {MAX_STEPS} steps" in str(err.value)


# ----- 5. a scene name with a space --------------------------------------------------------


def _task_in(scene_path: Path, tmp_path: Path) -> Path:
    scene = load_scene(scene_path)
    doc = json.loads(PAPER_TASK.read_text())
    doc["scene"] = {"name": scene.name, "hash": scene.content_hash}
    task = tmp_path / "t.json"
    task.write_text(json.dumps(doc))
    return task


def test_a_scene_name_with_a_space_exports_and_replays(tmp_path):
    scene_path = tmp_path / "my bench.json"
    scene_path.write_text(json.dumps(renamed_workbench("my bench")))
    task = _task_in(scene_path, tmp_path)
    out = tmp_path / "t.script"
    res = studio("export", str(task), "--scene", str(scene_path), "--urscript", str(out))
    assert res.returncode == 0, res.stderr
    assert "# scene: my bench (sha256:" in out.read_text()
    res = studio("replay", str(out), "--scene", str(scene_path))
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["placed_in"] == "box"


def test_the_browsers_export_of_a_scene_with_a_space_replays(tmp_path):
    """The browser calls export_urscript without the dry run: its text must replay."""
    scene_path = tmp_path / "my bench.json"
    scene_path.write_text(json.dumps(renamed_workbench("my bench")))
    scene = load_scene(scene_path)
    task = load_task(_task_in(scene_path, tmp_path), scene)
    text = export_urscript(
        task, scene, ExportOptions(), "my bench-task.json", __version__, ideal_cell=kinematic_cell
    )
    cell = kinematic_cell(scene)
    try:
        outcome = DryRun(parse_script(text), cell, scene).run()
    finally:
        cell.close()
    assert outcome.status == "success" and outcome.placed_in == "box"


# ----- 8. success is where the object ended up, not what the header says -----------------------


def _dry(text: str) -> str:
    scene = load_scene()
    cell = kinematic_cell(scene)
    try:
        outcome = DryRun(parse_script(text), cell, scene).run()
    finally:
        cell.close()
    return f"{outcome.status}: {outcome.message}"


def test_an_edited_header_claiming_a_hand_over_does_not_make_success():
    text = GOLDEN.replace("# object: red_cube -> box,", "# object: red_cube -> person,")
    assert _dry(text).startswith("dropped: let go of the red_cube")


def test_a_program_that_never_picks_the_object_up_is_not_a_success():
    lines = GOLDEN.splitlines(keepends=True)
    body = [ln for ln in lines if not ln.lstrip().startswith(("movej", "movel", "rq_move"))]
    assert _dry("".join(body)).startswith("missed: the program never picked up the red_cube")
