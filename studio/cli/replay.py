"""``studio replay TASK.json``: run a taught task (or a program's steps, in order) in the
simulation; ``studio replay OUT.script``: dry-run an exported URScript program there.

``--move ID=X,Y[,YAW]`` relocates twins first; since Pregrasp, Grasp and
Postgrasp are stored relative to the object, the grasp follows the object (a
URScript program's targets are absolute: it goes where the object was).
Prints the same outcome JSON as ``studio pick``; a program (``teachin-program/1``) prints
``{"program": [outcome, ...]}``, one per step run (the first failure ends the run). A
URScript program outside the subset the exporter writes is refused before anything
moves, naming its line.
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from studio import jsonio
from studio.cli import add_task_scene_argument, fail, warn
from studio.formats.taskfile import TaskFileError, TaughtTask, load_task
from studio.scene import Scene

if TYPE_CHECKING:
    from studio.sim.robot import SimRobot


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "task",
        metavar="TASK.json|PROGRAM.json|OUT.script",
        help="a taught task (teachin-task/1), a program (teachin-program/1), or a program from `studio export --urscript`",
    )
    add_task_scene_argument(p)
    p.add_argument(
        "--move",
        action="append",
        default=[],
        metavar="ID=X,Y[,YAW]",
        help="move a twin before running (metres, degrees); repeatable",
    )


def parse_move(spec: str, scene: Scene) -> tuple[str, float, float, float | None]:
    """'red_cube=0.6,0.1,45' -> ('red_cube', 0.6, 0.1, 45.0); ValueError with a reason."""
    if "=" not in spec:
        raise ValueError(f"--move {spec!r}: expected ID=X,Y[,YAW]")
    twin_id, coords = spec.split("=", 1)
    if not scene.has(twin_id):
        raise ValueError(f"--move: unknown twin '{twin_id}'; known: {', '.join(scene.ids)}")
    try:
        nums = [jsonio.parse_number(c) for c in coords.split(",")]
    except ValueError:
        raise ValueError(
            f"--move {spec[:60]!r}: X, Y and YAW must be finite numbers within ±{jsonio._LIMIT}"
        ) from None
    if len(nums) not in (2, 3):
        raise ValueError(f"--move {spec!r}: expected ID=X,Y[,YAW]")
    return twin_id, nums[0], nums[1], nums[2] if len(nums) == 3 else None


def check_clear(moves: list[tuple[str, float, float, float | None]], scene: Scene) -> None:
    """A twin may not be moved onto another one (their footprints' circles overlapping)."""
    where = {t.id: t.position[:2] for t in scene.twins}
    for twin_id, x, y, _ in moves:
        where[twin_id] = (x, y)
    solid = [t for t in scene.twins if not t.surface]
    for twin_id, x, y, _ in moves:
        me = scene.twin(twin_id)
        for other in solid:
            if other.id == twin_id:
                continue
            gap = math.hypot(x - where[other.id][0], y - where[other.id][1])
            if gap < (min(me.size[:2]) + min(other.size[:2])) / 2:
                raise ValueError(
                    f"--move {twin_id}={x:g},{y:g} would put it on the {other.name} ('{other.id}')"
                )


def move_twin(robot: SimRobot, twin_id: str, x: float, y: float, yaw_deg: float | None) -> None:
    """Relocate a twin in the simulation (kept at its current height)."""
    from studio.pose import Pose

    w = robot.world
    cur = w.twin_pose(twin_id)
    yaw = math.radians(yaw_deg if yaw_deg is not None else w.bodies[twin_id].twin.yaw)
    w.place_twin(twin_id, Pose.from_xyz_yaw((x, y, cur.position[2]), yaw))


def run(args: argparse.Namespace) -> int:
    from studio.cli.pick import load_scene_or_exit, shipped_scene_or_exit

    if args.task.endswith(".script"):
        return run_script(args)
    scene = load_scene_or_exit(args.scene, "replay") if args.scene else None
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            steps = _load_steps(args.task, scene)
        for w in caught:
            warn("replay", str(w.message))
    except TaskFileError as exc:
        return fail("replay", str(exc))
    if scene is None:
        scene = shipped_scene_or_exit(steps[0].scene_name, "replay", args.task)
    try:
        moves = [parse_move(m, scene) for m in args.move]
        check_clear(moves, scene)
    except ValueError as exc:
        return fail("replay", str(exc))
    from studio.execution.placement import pick_place_of
    from studio.execution.skill import Execution, run_blocking
    from studio.motion.kernels import prepare
    from studio.sim.robot import SimRobot

    prepare()
    robot = SimRobot(scene)  # the simulator itself: replay moves twins about in its world
    cell = robot.cell
    try:
        for m in moves:
            move_twin(robot, *m)
        robot.advance(0.5)
        outcomes = []
        for step in steps:  # a program's steps in order; the first failure ends it
            task_now = pick_place_of(step.to_state(scene), cell.world)
            outcomes.append(run_blocking(cell, Execution(cell, scene, task_now)))
            if outcomes[-1].status != "success":
                break
    finally:
        cell.close()
    if len(steps) == 1:
        print(json.dumps(outcomes[0].to_json()))
    else:
        print(json.dumps({"program": [o.to_json() for o in outcomes]}))
    return 0 if all(o.status == "success" for o in outcomes) and len(outcomes) == len(steps) else 1


def _load_steps(path: str, scene: Scene | None) -> list[TaughtTask]:
    """A task file's one task, or a program file's steps (``teachin-program/1``)."""
    from studio.formats.program_file import is_program, load_program

    try:
        data = jsonio.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, jsonio.JsonInputError):
        data = None  # load_task says what is wrong with the file
    if is_program(data):
        return list(load_program(path, scene).steps)
    return [load_task(path, scene)]


def run_script(args: argparse.Namespace) -> int:
    """The dry run of an exported URScript program on the simulated UR-10.

    Refused in one line, exit 2, before anything moves: a file over
    :data:`~studio.urscript.parse.MAX_SCRIPT_BYTES`, a syntax error, a check that fails,
    a ``# scene:`` header that is not a shipped scene (unless ``--scene`` is given: the
    header never names a path). A program that runs out of its interpreter-step budget
    is stopped with the same kind of line."""
    from studio.urscript.dry_run import DryRun, DryRunError, intent_of
    from studio.urscript.parse import ScriptSyntaxError, parse_script

    text = read_script(args.task)
    try:
        script = parse_script(text)
        intent = intent_of(script)
    except (ScriptSyntaxError, DryRunError) as exc:
        return fail("replay", f"{args.task}: {exc}")
    scene = script_scene(args, intent.scene_name)
    if (scene.name, scene.content_hash) != (intent.scene_name, intent.scene_hash):
        warn(
            "replay",
            f"{args.task}: computed in scene '{intent.scene_name}' "
            f"({intent.scene_hash[:19]}…), run in '{scene.name}' ({scene.content_hash[:19]}…)",
        )
    try:
        moves = [parse_move(m, scene) for m in args.move]
        check_clear(moves, scene)
    except ValueError as exc:
        return fail("replay", str(exc))
    from studio.motion.kernels import prepare
    from studio.sim.robot import SimRobot

    prepare()
    robot = SimRobot(scene)
    cell = robot.cell
    try:
        for m in moves:
            move_twin(robot, *m)
        robot.advance(0.5)
        outcome = DryRun(script, cell, scene).run()
    except DryRunError as exc:
        return fail("replay", f"{args.task}: {exc}")
    finally:
        cell.close()
    print(json.dumps(outcome.to_json()))
    return 0 if outcome.status == "success" else 1


def read_script(path: str) -> str:
    """The program's text; :class:`CliError` for a file that cannot be read or is too big
    (the size is looked at before a byte is read)."""
    from studio.cli import CliError
    from studio.urscript.parse import MAX_SCRIPT_BYTES

    try:
        size = Path(path).stat().st_size
        if size > MAX_SCRIPT_BYTES:
            raise CliError(
                f"{path}: the program is {size} bytes, more than the {MAX_SCRIPT_BYTES} read"
            )
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise CliError(f"{path}: cannot read the program ({exc})") from None


def script_scene(args: argparse.Namespace, header_name: str) -> Scene:
    """``--scene`` when given, else the shipped scene the header names (never a path)."""
    from studio.cli.pick import load_scene_or_exit, shipped_scene_or_exit

    if args.scene:
        return load_scene_or_exit(args.scene, "replay")
    return shipped_scene_or_exit(header_name, "replay", f"{args.task}: its header")
