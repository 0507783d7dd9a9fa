"""URScript export and its dry run: shape, golden file, refusals, and the sessions end to end.

The golden file tests/data/paper_task.script is the paper's task (tests/data/paper_task.json)
exported with a fixed date; regenerate it with ``python tests/urscript/test_urscript.py`` after a
deliberate change, and read the diff.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest
from cells import new_cell, new_session
from command import studio as run_studio

from studio import __version__
from studio.cli.run import parse_script as parse_events
from studio.cli.run import play
from studio.execution.placement import pick_place_of
from studio.execution.skill import Execution, run_blocking
from studio.formats.taskfile import load_task, task_from_json
from studio.kinematic import kinematic_cell
from studio.paths import ROOT
from studio.robot import Cell, Command, CommandResult
from studio.scene import load_scene
from studio.ur10.kinematics import fk_tool0
from studio.ur10.model import TCP_OFFSET
from studio.urscript.dry_run import DryRun, DryRunError
from studio.urscript.emit import ExportOptions, robotiq_force, robotiq_newtons
from studio.urscript.export import export_urscript, task_program
from studio.urscript.parse import ScriptSyntaxError, parse_script
from studio.urscript.segments import JointMove, LinearMove

DATA = Path(__file__).parents[1] / "data"
PAPER_TASK = DATA / "paper_task.json"
GOLDEN = DATA / "paper_task.script"
GOLDEN_DATE = "2026-01-01 00:00 UTC"
SESSIONS = sorted((DATA / "sessions").glob("*.jsonl"))


def _ends_in_success(script: Path) -> bool:
    expect = json.loads(script.with_suffix(".expected.json").read_text())["expect"]
    return (expect.get("execution") or {}).get("status") == "success"


SUCCESSFUL = [s for s in SESSIONS if _ends_in_success(s)]


def paper_script(gripper: str = "robotiq") -> str:
    task = load_task(PAPER_TASK)
    scene = load_scene()
    options = ExportOptions(gripper=gripper)  # type: ignore[arg-type]
    return export_urscript(
        task, scene, options, PAPER_TASK.name, __version__, GOLDEN_DATE, ideal_cell=kinematic_cell
    )


def studio(*args: str):
    return run_studio(*args, cwd=ROOT)


# ----- the program's shape -----------------------------------------------------------------


def test_the_paper_task_matches_the_golden_file():
    assert paper_script() == GOLDEN.read_text(), (
        "the exported program changed: regenerate with `python tests/urscript/test_urscript.py` and "
        "check the diff"
    )


@pytest.mark.parametrize(
    "gripper, present, absent",
    [
        (
            "robotiq",
            ["rq_activate_and_wait()", "rq_set_force(", "rq_move_and_wait(255)"],
            ["digital_out"],
        ),
        ("tool-do", ["set_tool_digital_out(0, True)", "set_tool_digital_out(0, False)"], ["rq_"]),
        (
            "controller-do",
            ["set_digital_out(0, True)", "set_digital_out(0, False)"],
            ["rq_", "tool_digital"],
        ),
    ],
)
def test_the_program_reads_as_a_ur_programmer_expects(gripper, present, absent):
    text = paper_script(gripper)
    lines = text.splitlines()
    header = [ln for ln in lines[: lines.index("def studio_task():")] if ln]
    for key in (
        "task:",
        "scene: workbench (sha256:",
        "studio:",
        "gripper:",
        "object: red_cube -> box",
    ):
        assert any(key in ln for ln in header), key
    assert lines[-3:] == ["end", "", "studio_task()"]  # def ... end, then the one call
    assert f"set_tcp(p[0, 0, {TCP_OFFSET:g}, 0, 0, 0])" in text
    assert text.count("set_payload(") == 3  # empty, holding, empty again
    program = task_program(load_task(PAPER_TASK), load_scene(), kinematic_cell)
    movej = [ln for ln in lines if ln.strip().startswith("movej(")]
    movel = [ln for ln in lines if ln.strip().startswith("movel(")]
    assert len(movej) == sum(isinstance(m, JointMove) for m in program.motions) == 2
    assert len(movel) == sum(isinstance(m, LinearMove) for m in program.motions)
    assert not re.search(r"\br\s*=\s*[1-9.]", text), "no blending anywhere"
    for p in present:
        assert p in text, p
    for a in absent:
        assert a not in text, a


def test_movel_poses_are_the_tcp_in_the_controller_base_frame():
    """The base frame is the DH base (base_link turned 180 deg about z), the TCP 12 cm out."""
    scene = load_scene(ROOT / "scenes" / "kitchen.json")
    kin = kinematic_cell(scene).arm.kinematics
    q = (0.3, -1.4, 1.6, -1.8, -1.5, 0.4)
    flange = fk_tool0(q)
    expect = flange[:3, 3] + flange[:3, 2] * TCP_OFFSET
    values = kin.to_base_values(kin.fk(q))
    np.testing.assert_allclose(values[:3], expect, atol=1e-12)
    back = kin.from_base_values(values)
    assert back.distance(kin.fk(q))[0] < 1e-12 and back.distance(kin.fk(q))[1] < 1e-9


def test_robotiq_force_maps_the_taught_newtons_onto_0_to_255():
    assert robotiq_force(20.0) == 0 and robotiq_force(235.0) == 255
    assert robotiq_force(5.0) == 0 and robotiq_force(500.0) == 255
    assert abs(robotiq_newtons(robotiq_force(80.0)) - 80.0) < 0.5


# ----- what a real arm must not run -----------------------------------------------------------


def test_a_task_taught_in_another_version_of_the_scene_is_refused(tmp_path):
    doc = json.loads(PAPER_TASK.read_text())
    doc["scene"]["hash"] = "sha256:" + "0" * 64
    task = tmp_path / "t.json"
    task.write_text(json.dumps(doc))
    out = tmp_path / "t.script"
    res = studio("export", str(task), "--urscript", str(out))
    assert res.returncode == 2
    assert res.stderr.startswith("studio export: error: ") and "changed since" in res.stderr
    assert not out.exists()


def test_a_target_out_of_reach_is_refused(tmp_path):
    doc = json.loads(PAPER_TASK.read_text())
    doc["parameters"]["pregrasp"] = {
        "value": {"position": [0.0, 0.0, 1.5], "wxyz": [0.0, 0.707107, 0.707107, 0.0]},
        "provenance": {"modality": "typed"},  # a default would be derived again from the scene
    }
    task = tmp_path / "t.json"
    task.write_text(json.dumps(doc))
    res = studio("export", str(task), "--urscript", str(tmp_path / "t.script"))
    assert res.returncode == 2 and "out of the arm's reach" in res.stderr
    assert not (tmp_path / "t.script").exists()


def test_a_path_the_simulators_collision_check_stops_is_refused(tmp_path):
    """A grasp taught 3 cm below the cube's centre: the fingers would hit the table."""
    doc = json.loads(PAPER_TASK.read_text())
    doc["parameters"]["grasp"] = {
        "value": {"position": [0.0, 0.0, -0.03], "wxyz": [0.0, 0.707107, 0.707107, 0.0]},
        "provenance": {"modality": "typed"},
    }
    task = tmp_path / "t.json"
    task.write_text(json.dumps(doc))
    res = studio("export", str(task), "--urscript", str(tmp_path / "t.script"))
    assert res.returncode == 2 and "touched the table" in res.stderr, res.stderr
    assert not (tmp_path / "t.script").exists()


def test_a_force_the_gripper_cannot_give_is_warned_about(tmp_path):
    res = studio("export", str(PAPER_TASK), "--urscript", str(tmp_path / "t.script"))
    assert res.returncode == 0
    assert res.stderr == (
        "studio export: warning: the taught force 10 N is outside the 2F-85's 20-235 N: "
        "it grips with 20 N\n"
    )


def test_a_carry_whose_straight_line_fails_exports_as_the_studio_moves(write_scene):
    """A tray behind the robot: the straight carry would pass through the base column. The
    studio moves round it in joint space instead, and so does the program (it used to be
    refused: the export did not plan)."""
    doc = json.loads((ROOT / "scenes" / "workbench.json").read_text())
    tray = next(t for t in doc["twins"] if t["id"] == "box")
    red = next(t for t in doc["twins"] if t["id"] == "red_cube")
    tray["position"][:2] = [-red["position"][0], -red["position"][1]]
    scene = load_scene(write_scene(doc))
    with pytest.warns(UserWarning, match="changed since"):
        task = task_from_json(json.loads(PAPER_TASK.read_text()), scene)
    task = type(task)(scene.name, scene.content_hash, task.values, task.provenance)
    program = task_program(task, scene, kinematic_cell)
    to_dest = next(m for m in program.motions if m.label.startswith("D: above"))
    assert not isinstance(to_dest, LinearMove)


def test_a_bad_speed_is_refused(tmp_path):
    res = studio(
        "export", str(PAPER_TASK), "--urscript", str(tmp_path / "t.script"), "--speed", "2"
    )
    assert res.returncode == 2 and "--speed" in res.stderr


# ----- hand-edited programs ---------------------------------------------------------------------


def _edited(tmp_path, old: str, new: str) -> tuple[Path, int]:
    text = GOLDEN.read_text()
    assert old in text
    line = text[: text.index(old)].count("\n") + 1
    path = tmp_path / "edited.script"
    path.write_text(text.replace(old, new, 1))
    return path, line


@pytest.mark.parametrize(
    "old, new, why",
    [
        (
            "movej([0, -1.9, 1.9",
            "movej([7, -1.9, 1.9",
            "joint 1 at 7.0000 rad is beyond its limits",
        ),
        ("rq_move_and_wait(255)", "rq_squeeze_hard(255)", "unknown function 'rq_squeeze_hard'"),
        ("movel(p[", "movel(p[[", "unexpected"),
    ],
    ids=["joint-beyond-2pi", "unknown-function", "syntax-error"],
)
def test_a_hand_edited_program_is_refused_naming_the_line(tmp_path, old, new, why):
    path, line = _edited(tmp_path, old, new)
    res = studio("replay", str(path))
    assert res.returncode == 2, res.stderr
    assert res.stdout == ""  # no outcome: nothing ran
    assert f"line {line}" in res.stderr and why in res.stderr, res.stderr


def test_a_missing_end_is_refused_naming_the_last_line(tmp_path):
    path, _ = _edited(tmp_path, "\nend\n", "\n")
    res = studio("replay", str(path))
    last = len(path.read_text().rstrip().splitlines())
    assert res.returncode == 2 and f"line {last}" in res.stderr and "end" in res.stderr


def test_nothing_moves_when_a_program_is_refused():
    scene = load_scene()
    cell = new_cell(scene, "kinematic")
    before = cell.state().joints
    text = GOLDEN.read_text().replace("rq_move_and_wait(0)  # R", "rq_wiggle(0)  # R")
    with pytest.raises(DryRunError, match=r"line \d+, column \d+: unknown function 'rq_wiggle'"):
        DryRun(parse_script(text), cell, scene)
    assert cell.state().joints == before


def test_syntax_errors_carry_line_and_column():
    with pytest.raises(ScriptSyntaxError) as err:
        parse_script("def f():\n  movej([1, 2,, 3])\nend\nf()\n")
    assert (err.value.line, err.value.column) == (2, 15)


# ----- the dry run against the studio's own execution -------------------------------------------


class Recording:
    """A cell that notes the arm's joints after each arm command's result (the studio's run)."""

    def __init__(self, cell: Cell) -> None:
        self.cell = cell
        self.arrived: list[tuple[float, ...]] = []
        self._arm: set[str] = set()

    def __getattr__(self, name):  # the rest of the Cell as it is
        return getattr(self.cell, name)

    def submit(self, command: Command) -> str:
        cid = self.cell.submit(command)
        if command.kind in ("move", "move_joints"):
            self._arm.add(cid)
        return cid

    def result(self, command_id: str) -> CommandResult | None:
        res = self.cell.result(command_id)
        if res is not None and command_id in self._arm:
            self._arm.discard(command_id)
            self.arrived.append(self.cell.arm.state().joints)
        return res


def test_the_dry_run_reaches_the_studios_own_joint_targets():
    """On the ideal arm, every motion up to the release ends on the same joints (1e-6 rad)."""
    scene = load_scene()
    taught = load_task(PAPER_TASK)
    studio_cell = kinematic_cell(scene)
    rec = Recording(studio_cell)
    task = pick_place_of(taught.to_state(scene), studio_cell.world)
    assert run_blocking(studio_cell, Execution(rec, scene, task)).status == "success"  # type: ignore[arg-type]
    cell = kinematic_cell(scene)
    dry = DryRun(parse_script(GOLDEN.read_text()), cell, scene)
    assert dry.run().status == "success"
    ours = dry.arrived[1:]  # the first movej is the start pose, where the studio begins
    up_to_release = len(rec.arrived) - 2  # the studio's place is a guarded move, then the retreat
    diff = np.abs(np.array(ours[:up_to_release]) - np.array(rec.arrived[:up_to_release]))
    assert diff.max() <= 1e-6, diff.max()


def test_most_sessions_end_in_success():
    assert len(SUCCESSFUL) >= 10


@pytest.mark.parametrize("script", SUCCESSFUL, ids=lambda p: p.stem)
def test_every_successful_session_exports_and_dry_runs_to_success(script):
    spec = json.loads(script.with_suffix(".expected.json").read_text())
    scene = load_scene(ROOT / spec["scene"])
    session = new_session(scene)
    try:
        play(session, parse_events(script.read_text()))
        doc = session.docs.result_json()["task"]
    finally:
        session.cell.close()
    taught = task_from_json(doc, scene)
    text = export_urscript(
        taught, scene, ExportOptions(), script.stem, __version__, ideal_cell=kinematic_cell
    )
    cell = new_cell(scene, "sim")
    try:
        cell.advance(0.5)
        outcome = DryRun(parse_script(text), cell, scene).run()
    finally:
        cell.close()
    expect = spec["expect"]["execution"]
    assert outcome.status == "success", outcome.message
    if "placed_in" in expect:
        assert outcome.placed_in == expect["placed_in"]


def test_export_then_replay_on_the_command_line(tmp_path):
    out = tmp_path / "t.script"
    assert studio("export", str(PAPER_TASK), "--urscript", str(out)).returncode == 0
    res = studio("replay", str(out))
    assert res.returncode == 0, res.stderr
    outcome = json.loads(res.stdout)
    assert outcome["status"] == "success" and outcome["placed_in"] == "box"


if __name__ == "__main__":
    GOLDEN.write_text(paper_script())
    print(f"wrote {GOLDEN}")


def test_a_hand_over_waits_for_the_input_or_the_timeout():
    """The person's input high: let go at once; never high: after the timeout, as taught."""
    spec = DATA / "sessions" / "handover.jsonl"
    scene = load_scene(ROOT / json.loads(spec.with_suffix(".expected.json").read_text())["scene"])
    session = new_session(scene)
    try:
        play(session, parse_events(spec.read_text()))
        taught = task_from_json(session.docs.result_json()["task"], scene)
    finally:
        session.cell.close()
    options = ExportOptions(handover_input=3, handover_timeout=12)
    text = export_urscript(
        taught, scene, options, "handover", __version__, ideal_cell=kinematic_cell
    )
    assert "while not get_standard_digital_in(3) and waited < 12:" in text
    seconds = {}
    for person_ready in (True, False):
        cell = kinematic_cell(scene)
        outcome = DryRun(parse_script(text), cell, scene, inputs=person_ready).run()
        assert outcome.status == "success" and outcome.destination == "person"
        seconds[person_ready] = outcome.sim_seconds
    assert 11.9 <= seconds[False] - seconds[True] <= 12.2


def test_a_program_replayed_in_another_scene_is_warned_about_and_checked_against_it():
    res = studio("replay", str(GOLDEN), "--scene", "kitchen")
    assert res.returncode == 2 and res.stdout == ""
    warning, error = res.stderr.splitlines()
    assert (
        warning.startswith("studio replay: warning: ")
        and "computed in scene 'workbench'" in warning
    )
    assert error.startswith("studio replay: error: ") and "has no twin 'red_cube'" in error
