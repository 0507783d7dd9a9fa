"""``studio pick OBJECT --to DEST``: one headless pick-and-place, its outcome as JSON.

Pregrasp, Grasp and Postgrasp are the defaults derived from the twin's shape
(studio.grasp); the outcome is the same JSON that ``studio replay`` and
``studio run`` report, so scripts can compare them.
"""

from __future__ import annotations

import argparse
import json
import warnings

from studio.cli import CliError, fail, warn
from studio.scene import Scene, SceneError, load_scene


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.description = (
        "Run one pick-and-place in the pybullet simulation (no window) with default grasp poses "
        "derived from the object's shape, and print one JSON object: status (success, unreachable, "
        "dropped, missed or error), object, destination, placed_in, final_position, sim_seconds, "
        "wall_seconds, message. Exit status 0 on success, 1 otherwise, 2 for bad arguments."
    )
    p.add_argument("object", metavar="OBJECT", help="id of the twin to pick, e.g. red_cube")
    p.add_argument(
        "--to",
        dest="destination",
        required=True,
        metavar="DEST",
        help="id of a container or surface twin, or 'person'",
    )
    p.add_argument(
        "--release",
        choices=("place", "drop"),
        default="place",
        help="lower until contact then open (place), or open above (drop)",
    )
    p.add_argument(
        "--force",
        type=float,
        default=None,
        metavar="N",
        help="gripper force in newtons (default: from the object's mass)",
    )
    p.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="scene file, or a shipped scene's name such as kitchen (default: workbench)",
    )


def load_scene_or_exit(path: str | None, command: str = "pick") -> Scene:
    """Load a scene for a CLI; a bad file raises :class:`CliError` (one message, exit 2)."""
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            scene = load_scene(path)
        for w in caught:
            warn(command, str(w.message))
        return scene
    except SceneError as exc:
        raise CliError(str(exc)) from None


def shipped_scene_or_exit(name: str, command: str, what: str) -> Scene:
    """The shipped scene a file names (``what`` says which file); never a path outside
    the scenes folder: anything else is a :class:`CliError` asking for ``--scene``."""
    from studio.paths import SCENES_DIR, shipped_scene_file

    path = shipped_scene_file(name)
    if path is None:
        raise CliError(
            f"{what} names scene {json.dumps(name)[:60]}, which is not a scene in "
            f"{SCENES_DIR}: give the scene file with --scene"
        )
    return load_scene_or_exit(str(path), command)


def check_ids(scene: Scene, object_id: str, destination: str) -> str | None:
    """A message when an id is unknown or of the wrong kind, listing the known ones."""
    graspable = [t.id for t in scene.twins if t.graspable]
    dests = [t.id for t in scene.destinations] + ["person"]
    if not scene.has(object_id):
        return f"unknown object '{object_id}'; known objects: {', '.join(graspable)}"
    if not scene.twin(object_id).graspable:
        return f"'{object_id}' cannot be picked up; graspable objects: {', '.join(graspable)}"
    if destination != "person" and not scene.has(destination):
        return f"unknown destination '{destination}'; known destinations: {', '.join(dests)}"
    if destination != "person" and not scene.twin(destination).is_destination:
        return f"'{destination}' is neither a container nor a surface; destinations: {', '.join(dests)}"
    return None


def run(args: argparse.Namespace) -> int:
    scene = load_scene_or_exit(args.scene)
    problem = check_ids(scene, args.object, args.destination)
    if problem:
        return fail("pick", problem)
    if args.force is not None and not (0 < args.force <= 200):
        return fail("pick", "--force must be between 0 and 200 newtons")
    from studio.execution.placement import PickPlace
    from studio.execution.skill import Execution, run_blocking
    from studio.motion.kernels import prepare
    from studio.sim.robot import sim_cell

    prepare()  # a cold numba cache says so (about 30 s, once) before the silent compile
    cell = sim_cell(scene)
    try:
        task = PickPlace.with_defaults(
            scene, args.object, args.destination, release=args.release, force=args.force
        )
        outcome = run_blocking(cell, Execution(cell, scene, task))
    finally:
        cell.close()
    print(json.dumps(outcome.to_json()))
    return 0 if outcome.status == "success" else 1
