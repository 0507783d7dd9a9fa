"""RtdeRobot at the ur-rtde API boundary, through an in-process stand-in (tests/ur_rtde_standin.py).

The stand-in is not a UR controller: it records the calls RtdeRobot makes and answers with
states from the studio's ideal kinematic arm. These tests prove what RtdeRobot does with
ur-rtde's interfaces (what it sends, when, and what it never sends); what a real controller
does with them is for URSim or a real arm (docs/robot.md).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest
from sessions import SESSIONS, played_as_expected
from ur_rtde_standin import StandInController

from studio.cli.run import parse_script, play
from studio.engine.session import Session
from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.kinematic import kinematic_cell
from studio.paths import ROOT
from studio.robot import Command, run_to_completion
from studio.rtde.robot import CONTROL_TICK, RtdeRobot
from studio.scene import load_scene

HOST = "ur10.standin"
#: Set to a URSim's (or a real arm's) address to run the scripted sessions through the real
#: ur-rtde instead of the stand-in, in real time (docs/robot.md).
URSIM = os.environ.get("STUDIO_URSIM_HOST")


def rtde_robot(ctl: StandInController) -> RtdeRobot:
    return RtdeRobot(ctl.scene, HOST, ctl.interfaces, sleep=ctl.sleep, clock=lambda: ctl.now)


def session_robot(ctl: StandInController) -> RtdeRobot:
    """The stand-in, or with STUDIO_URSIM_HOST set the controller there over the real ur-rtde."""
    return RtdeRobot(ctl.scene, URSIM) if URSIM else rtde_robot(ctl)


@pytest.fixture
def ctl(scene) -> StandInController:
    return StandInController(scene)


def test_the_interfaces_come_from_the_factory_and_the_cell_is_configured(ctl):
    robot = rtde_robot(ctl)
    assert [c.args for c in ctl.named("connect")] == [(HOST,)]
    assert ctl.named("setTcp")[0].args == ([0.0, 0.0, 0.12, 0.0, 0.0, 0.0],)
    assert robot.state().joints == ctl.arm.joints() and robot.state().online


@pytest.mark.parametrize("script", SESSIONS, ids=lambda p: p.stem)
def test_the_scripted_sessions_pass_through_the_standin(script):
    spec = json.loads(script.with_suffix(".expected.json").read_text())
    ctl = StandInController(load_scene(ROOT / spec["scene"]))
    played_as_expected(
        Session(ctl.scene, session_robot(ctl).cell, ghost_cell=kinematic_cell), script, spec
    )
    if not URSIM and (spec["expect"].get("execution") or {}).get("status") == "success":
        assert ctl.named("moveJ") and ctl.named("moveL")  # it really went through ur-rtde
        assert ctl.named("setToolDigitalOut")


def test_speed_is_reduced_by_default(ctl):
    cell = rtde_robot(ctl).cell
    task = PickPlace.with_defaults(ctl.scene, "red_cube", "box")
    assert run_blocking(cell, Execution(cell, ctl.scene, task)).status == "success"
    assert max(c.args[1] for c in ctl.named("moveJ")) <= 2.16 * 0.25 + 1e-9
    assert max(c.args[1] for c in ctl.named("moveL")) <= 1.0 * 0.25 + 1e-9
    assert all(c.args[-1] is True for c in ctl.named("moveJ") + ctl.named("moveL"))  # async


def test_stop_sends_stopj_within_one_control_tick(ctl):
    robot = rtde_robot(ctl)
    cell = robot.cell
    far = ctl.scene.robot_base.compose(robot.kin.fk((1.2, -1.6, 1.7, -1.7, -1.5, 0.3)))
    cid = cell.submit(Command("move", pose=far))
    cell.advance(0.3)
    assert cell.result(cid) is None and ctl.arm.busy
    asked = ctl.now
    stop = cell.submit(Command("stop"))
    [call] = ctl.named("stopJ")
    assert call.time - asked <= CONTROL_TICK
    assert cell.result(cid).status == "stopped" and cell.result(stop).status == "ok"
    cell.advance(CONTROL_TICK)
    assert not ctl.arm.busy and not cell.state().busy


def test_the_studios_stop_button_stops_the_arm_in_the_same_tick(scene):
    """Session.stop (the browser's Stop, a scripted "stop") mid-execution: stopJ/stopL at once."""
    ctl = StandInController(scene)
    session = Session(scene, rtde_robot(ctl).cell, ghost_cell=kinematic_cell)
    events = parse_script(
        (ROOT / "tests" / "data" / "sessions" / "paper_sentence.jsonl").read_text()
    )
    play(session, events[:-1])
    session.say("go")
    for _ in range(45):
        session.advance(1 / 30)
    assert ctl.arm.busy
    asked = ctl.now
    session.stop()
    stops = [c for c in ctl.calls if c.name in ("stopJ", "stopL") and c.time >= asked]
    assert stops and stops[0].time - asked <= CONTROL_TICK
    session.advance(CONTROL_TICK)
    assert not ctl.arm.busy
    assert session.docs.result_json()["params"]["object"] == "red_cube"  # nothing taught is lost
    session.cell.close()


def test_stop_during_a_straight_move_sends_stopl(ctl):
    robot = rtde_robot(ctl)
    cell = robot.cell
    up = cell.arm.state().tcp.translated(dz=-0.2)
    cid = cell.submit(Command("move", pose=up, linear=True))
    cell.advance(0.2)
    assert cell.result(cid) is None
    cell.submit(Command("stop"))
    assert ctl.named("stopL") and not ctl.named("stopJ")


def test_a_protective_stop_is_said_in_the_dialogue_the_task_is_kept_and_go_carries_on(scene):
    ctl = StandInController(scene)
    session = Session(scene, rtde_robot(ctl).cell, ghost_cell=kinematic_cell)
    script = (ROOT / "tests" / "data" / "sessions" / "paper_sentence.jsonl").read_text()
    events = parse_script(script)
    play(session, events[:-1])  # taught and confirmed; "go" not said yet
    session.say("go")
    for _ in range(60):
        session.advance(1 / 30)
    ctl.protective_stop = True
    for _ in range(30):
        session.advance(1 / 30)
    result = session.docs.result_json()
    said = " ".join(t["text"] for t in result["transcript"] if t["who"] != "person")
    assert "protective stop" in said
    assert result["params"]["object"] == "red_cube" and result["params"]["destination"] == "box"
    assert result["execution"]["status"] != "success"
    ctl.protective_stop = False  # cleared on the pendant
    session.say("go")
    for _ in range(int(30 / (1 / 30))):
        session.advance(1 / 30)
        if session.docs.result_json()["state"] == "Done":
            break
    result = session.docs.result_json()
    assert result["execution"]["status"] == "success", result["transcript"][-3:]
    assert result["execution"]["placed_in"] == "box"
    session.cell.close()


def test_a_target_the_controller_rejects_is_never_sent(ctl):
    """The controller's safety limits (here: a plane 10 cm above the table) reject the grasp."""
    ctl.rejects_pose = lambda pose: pose[2] < 0.1
    cell = rtde_robot(ctl).cell
    task = PickPlace.with_defaults(ctl.scene, "red_cube", "box")
    outcome = run_blocking(cell, Execution(cell, ctl.scene, task))
    assert outcome.status == "unreachable" and "safety limits" in outcome.message
    checked = [c.args[0] for c in ctl.named("isPoseWithinSafetyLimits")]
    rejected = [p for p in checked if p[2] < 0.1]
    assert rejected, "the grasp pose was checked"
    sent = [c.args[0] for c in ctl.named("moveL")]
    assert all(s[2] >= 0.1 for s in sent)
    assert all(
        ctl.arm.kin.to_base_values(ctl.arm.kin.fk(c.args[0]))[2] >= 0.1 for c in ctl.named("moveJ")
    )
    every_send = ctl.named("moveJ") + ctl.named("moveL")
    for call in every_send:  # each motion sent was checked, just before, by both safety queries
        before = [c.name for c in ctl.calls if c.time <= call.time]
        assert "isJointsWithinSafetyLimits" in before and "isPoseWithinSafetyLimits" in before


def test_rejected_joints_are_never_sent(ctl):
    ctl.rejects_joints = lambda q: True
    cell = rtde_robot(ctl).cell
    res = run_to_completion(
        cell, Command("move_joints", joints=(0.1, -1.9, 1.9, -1.571, -1.571, 0))
    )
    assert res.status == "unreachable" and not ctl.named("moveJ")


def test_a_lost_connection_is_the_robot_offline_path(scene):
    ctl = StandInController(scene)
    robot = rtde_robot(ctl)
    session = Session(scene, robot.cell, ghost_cell=kinematic_cell)
    events = parse_script(
        (ROOT / "tests" / "data" / "sessions" / "paper_sentence.jsonl").read_text()
    )
    play(session, events[:-1])
    session.say("go")
    for _ in range(30):
        session.advance(1 / 30)
    ctl.connected = False
    for _ in range(10):
        session.advance(1 / 30)
    assert not robot.state().online
    said = " ".join(t["text"] for t in session.docs.result_json()["transcript"])
    assert "offline" in said and "kept" in said
    assert session.docs.result_json()["params"]["object"] == "red_cube"
    ctl.connected = True
    for _ in range(int(4 / (1 / 30))):  # the reconnect is retried every 3 s
        session.advance(1 / 30)
    assert robot.state().online
    said = " ".join(t["text"] for t in session.docs.result_json()["transcript"])
    assert "back online" in said


def test_ur_rtde_is_imported_only_behind_the_rtde_back_end():
    """The engine imports no ur-rtde (also held by lint-imports); the real classes exist."""
    code = (
        "import sys, studio.engine.session, studio.urscript.dry_run, studio.cli.cells;"
        "print(any(m.startswith('rtde_') for m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert out.stdout.strip() == "False", out.stderr
    import rtde_control
    import rtde_io
    import rtde_receive

    for cls, names in (
        (rtde_control.RTDEControlInterface, ["moveJ", "moveL", "stopJ", "stopL", "isPoseWithinSafetyLimits",
                                             "isJointsWithinSafetyLimits", "getAsyncOperationProgress",
                                             "setTcp", "setPayload", "isConnected", "reconnect", "disconnect"]),
        (rtde_receive.RTDEReceiveInterface, ["getActualQ", "isProtectiveStopped", "isConnected", "reconnect", "disconnect"]),
        (rtde_io.RTDEIOInterface, ["setToolDigitalOut", "setStandardDigitalOut", "reconnect", "disconnect"]),
    ):  # fmt: skip
        missing = [n for n in names if not hasattr(cls, n)]
        assert not missing, (
            f"{cls.__name__} lacks {missing}: the stand-in no longer matches ur-rtde"
        )


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "tests/data/sessions/paper_sentence.jsonl"],
        ["serve", "--port", "0"],
        ["robot", "--broker", "mqtt://127.0.0.1:1", "--cell", "c1"],
    ],
    ids=lambda a: a[0],
)
def test_an_unreachable_controller_is_one_error_line(argv):
    """The real ur-rtde, connecting to a port nobody listens on: one line, exit 2."""
    res = subprocess.run(
        [sys.executable, "-m", "studio.cli", *argv, "--ur", "127.0.0.1"],
        capture_output=True, text=True, cwd=ROOT, timeout=60,
    )  # fmt: skip
    assert res.returncode == 2
    assert res.stderr.startswith(
        f"studio {argv[0]}: error: cannot connect to the UR-10 at 127.0.0.1"
    )
    assert len(res.stderr.strip().splitlines()) == 1


def test_a_planned_path_goes_as_one_movej_through_its_via_points():
    """The cube behind the partition: the planner's path reaches ur-rtde as one asynchronous
    ``moveJ(path)`` through every via point, blend 0 (the arm stops at each, on exactly the
    checked polyline), never cut straight to its goal."""
    ctl = StandInController(load_scene(ROOT / "scenes" / "shelves.json"))
    cell = rtde_robot(ctl).cell
    ex = Execution(cell, ctl.scene, PickPlace.with_defaults(ctl.scene, "cube", "bin"))
    assert run_blocking(cell, ex).status == "success"
    planned = [p for p in ex.planned if p.via]
    paths = [c.args[0] for c in ctl.named("moveJ") if isinstance(c.args[0][0], list)]
    assert planned and len(paths) >= len(planned)
    for plan in planned:
        sent = next(p for p in paths if len(p) == len(plan.path) - 1)
        assert [tuple(e[:6]) for e in sent] == [*plan.via, plan.path[-1]]
        assert all(e[8] == 0.0 and e[6] <= 2.16 * 0.25 + 1e-9 for e in sent)
