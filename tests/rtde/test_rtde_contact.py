""" "Until contact" on RTDE: the controller's TCP force, modelled by the stand-in.

A place lowers towards a target below the planned resting pose; RtdeRobot watches
``getActualTCPForce`` every control tick and stops the ``moveL`` with ``stopL`` once the
force rises by :data:`~studio.rtde.robot.CONTACT_FORCE`, answering ``contact``. The stand-in
models contact as a stiff spring on how far the ideal arm's held object is pressed into
its support, so the arm must stop where the ideal arm's own guarded move stops.
"""

from __future__ import annotations

from test_rtde import rtde_robot
from ur_rtde_standin import StandInController

from studio.execution.placement import pick_place_of, plan_waypoints
from studio.formats.taskfile import load_task
from studio.kinematic import kinematic_cell
from studio.paths import ROOT
from studio.robot import Cell, Command, CommandResult, run_to_completion
from studio.scene import load_scene

TASK = ROOT / "tests" / "data" / "paper_task.json"
DEEP = 0.06


def lower_until_contact(cell: Cell) -> tuple[CommandResult, float]:
    """Pick the paper's cube, carry it above the box, and lower until contact: the result
    and the TCP height where the arm stopped."""
    scene = load_scene()
    task = pick_place_of(load_task(TASK).to_state(scene), cell.world)
    wp = plan_waypoints(cell, scene, task)
    for cmd in (
        Command("open"),
        Command("move", pose=wp.pregrasp),
        Command("move", pose=wp.grasp, linear=True),
        Command("close", force=task.force),
        *(Command("move", pose=p, linear=True) for p in (wp.postgrasp, *wp.carry)),
        Command("move", pose=wp.above_destination, linear=True),
    ):
        assert run_to_completion(cell, cmd, 1 / 30).status == "ok", cmd
    assert cell.state().held == "red_cube"
    # far enough down that the cube meets what the world model has under it
    lower = Command("move", pose=wp.release.translated(dz=-DEEP), linear=True, speed=0.25,
                    until_contact=True)  # fmt: skip
    res = run_to_completion(cell, lower, 1 / 30)
    return res, cell.state().tcp.position[2]


def test_a_guarded_move_stops_at_contact_by_the_tcp_force(scene):
    ctl = StandInController(scene)
    res, z = lower_until_contact(rtde_robot(ctl).cell)
    assert res.status == "contact", res
    assert ctl.named("getActualTCPForce") and ctl.named("stopL")
    ideal, z_ideal = lower_until_contact(kinematic_cell(scene))
    assert ideal.status == "contact"
    assert z_ideal > z_target(scene) + 0.01  # the ideal arm met the support on the way
    assert abs(z - z_ideal) < 0.002  # and RTDE stopped there too, not at the target


def test_a_free_move_never_reads_as_contact(scene):
    ctl = StandInController(scene)
    cell = rtde_robot(ctl).cell
    res = run_to_completion(cell, Command("move", pose=cell.state().tcp.translated(dz=-0.1),
                                          linear=True, until_contact=True), 1 / 30)  # fmt: skip
    assert res.status == "ok" and not ctl.named("stopL")


def z_target(scene) -> float:
    cell = kinematic_cell(scene)
    task = pick_place_of(load_task(TASK).to_state(scene), cell.world)
    return plan_waypoints(cell, scene, task).release.position[2] - DEEP
