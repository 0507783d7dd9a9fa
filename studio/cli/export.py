"""``studio export TASK.json --urscript OUT.script``: a taught task as a URScript program.

The program performs the task as the studio would (same IK solutions, same order of
steps) on a real UR-10; ``studio replay OUT.script`` dry-runs it in the simulated cell.
A task a real arm must not run is refused with one line and exit 2, writing nothing:
a target out of reach or beyond the joint limits, a straight segment that leaves the
workspace, a task taught in another scene (name or content hash differ), and a
program whose dry run in the pybullet cell does not succeed (the simulator's
collision check stopped the arm, the grasp missed, the object did not end up there).
"""

from __future__ import annotations

import argparse
import warnings
from pathlib import Path

from studio import __version__
from studio.cli import add_task_scene_argument, fail, warn
from studio.execution.skill import Outcome
from studio.formats.taskfile import TaskFileError, load_task
from studio.scene import Scene
from studio.task.model import Param


def add_arguments(p: argparse.ArgumentParser) -> None:
    from studio.urscript.emit import DEFAULT_SPEED, GRIPPERS

    p.add_argument("task", metavar="TASK.json", help="a taught task (teachin-task/1)")
    p.add_argument(
        "--urscript", required=True, metavar="OUT.script", help="write the URScript program here"
    )
    add_task_scene_argument(p)
    p.add_argument(
        "--gripper",
        choices=GRIPPERS,
        default="robotiq",
        help="how the gripper is driven: a Robotiq 2F-85 URCap (default), a tool digital output "
        "or a controller digital output (high = closed)",
    )
    p.add_argument(
        "--speed",
        type=float,
        default=DEFAULT_SPEED,
        metavar="FRACTION",
        help=f"fraction of full speed, 0-1 (default {DEFAULT_SPEED}: cautious, for a first run)",
    )
    p.add_argument(
        "--gripper-output",
        type=int,
        default=0,
        metavar="N",
        help="the digital output the gripper is on (default 0; high = closed)",
    )
    p.add_argument(
        "--handover-input",
        type=int,
        default=0,
        metavar="N",
        help="hand-over: let go when controller digital input N goes high (default 0)",
    )
    p.add_argument(
        "--handover-timeout",
        type=float,
        default=30.0,
        metavar="S",
        help="hand-over: let go after S seconds without the input (default 30)",
    )
    p.add_argument(
        "--gripper-mass",
        type=float,
        default=0.925,
        metavar="KG",
        help="the gripper's mass, part of every set_payload (default 0.925, a Robotiq 2F-85)",
    )


def check_options(args: argparse.Namespace) -> str | None:
    """A message for a flag value outside what a real arm accepts."""
    if not 0.0 < args.speed <= 1.0:
        return f"--speed must be in (0, 1], got {args.speed:g}"
    if not 0 <= args.gripper_output <= (1 if args.gripper == "tool-do" else 7):
        return f"--gripper-output {args.gripper_output}: a UR-10 has tool outputs 0-1, controller outputs 0-7"
    if not 0 <= args.handover_input <= 7:
        return f"--handover-input {args.handover_input}: controller digital inputs are 0-7"
    if not 0.0 < args.handover_timeout <= 600.0:
        return "--handover-timeout must be in (0, 600] seconds"
    if not 0.0 <= args.gripper_mass <= 5.0:
        return "--gripper-mass must be in [0, 5] kg"
    return None


def run(args: argparse.Namespace) -> int:
    from studio.cli.pick import load_scene_or_exit, shipped_scene_or_exit

    problem = check_options(args)
    if problem:
        return fail("export", problem)
    scene = load_scene_or_exit(args.scene, "export") if args.scene else None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # another scene is refused below, not warned about
            task = load_task(args.task, scene)
    except TaskFileError as exc:
        return fail("export", str(exc))
    if scene is None:
        scene = shipped_scene_or_exit(task.scene_name, "export", args.task)
    from studio.urscript.emit import ExportOptions
    from studio.urscript.export import export_urscript
    from studio.urscript.segments import ProgramError

    options = ExportOptions(
        gripper=args.gripper,
        speed=args.speed,
        gripper_output=args.gripper_output,
        handover_input=args.handover_input,
        handover_timeout=args.handover_timeout,
        gripper_mass=args.gripper_mass,
    )
    from studio.motion.kernels import prepare

    prepare()
    try:
        from studio.kinematic import kinematic_cell

        text = export_urscript(
            task, scene, options, Path(args.task).name, __version__, ideal_cell=kinematic_cell
        )
    except ProgramError as exc:
        return fail("export", f"{args.task}: not exported: {exc}")
    from studio.urscript.dry_run import DryRunError
    from studio.urscript.parse import ScriptSyntaxError

    try:
        outcome = dry_run_in_sim(text, scene)
    except (DryRunError, ScriptSyntaxError) as exc:
        return fail("export", f"{args.task}: not exported: its dry run refused it: {exc}")
    if outcome.status != "success":
        return fail(
            "export",
            f"{args.task}: not exported: its dry run in the simulated cell ended "
            f"'{outcome.status}': {outcome.message}",
        )
    for note in force_notes(task.values[Param.F], args.gripper):
        warn("export", note)
    try:
        Path(args.urscript).write_text(text, encoding="utf-8")
    except OSError as exc:
        return fail("export", f"cannot write {args.urscript}: {exc.strerror or exc}")
    return 0


def dry_run_in_sim(text: str, scene: Scene) -> Outcome:
    """The program run on the pybullet UR-10 as ``studio replay`` would: the last check."""
    from studio.sim.robot import sim_cell
    from studio.urscript.dry_run import DryRun
    from studio.urscript.parse import parse_script

    cell = sim_cell(scene)
    try:
        cell.advance(0.5)
        return DryRun(parse_script(text), cell, scene).run()
    finally:
        cell.close()


def force_notes(force: float, gripper: str) -> list[str]:
    """What the chosen gripper cannot do of the taught force F."""
    from studio.urscript.emit import ROBOTIQ_FORCE_RANGE

    lo, hi = ROBOTIQ_FORCE_RANGE
    if gripper == "robotiq" and not lo <= force <= hi:
        edge = lo if force < lo else hi
        return [
            f"the taught force {force:g} N is outside the 2F-85's {lo:g}-{hi:g} N: it grips with {edge:g} N"
        ]
    if gripper != "robotiq":
        return [
            f"a digital-output gripper cannot be told a force: set {force:g} N on the gripper itself"
        ]
    return []
