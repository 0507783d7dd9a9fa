"""From a taught task to URScript text: what ``studio export --urscript`` and the browser's
Export URScript button both call.

The program is computed in the scene as its file describes it, on a fresh ideal
cell (arm at home, twins where the scene puts them) that the caller's cell factory
builds (:func:`studio.kinematic.kinematic_cell`: only the command line picks back ends): the studio's own
planning, no physics. A task taught in another scene (another name or content hash)
is refused: a real arm runs only what was taught where it was taught.
"""

from __future__ import annotations

import hashlib
from datetime import UTC, datetime

from studio.execution.placement import pick_place_of
from studio.execution.preview import CellFactory
from studio.formats.taskfile import TaughtTask, dump_task
from studio.scene import Scene
from studio.ur10.kinematics import UR10Kinematics
from studio.urscript.emit import ExportOptions, Header, emit
from studio.urscript.recorded import record_program
from studio.urscript.segments import Program, ProgramError


def check_scene(task: TaughtTask, scene: Scene) -> None:
    """:class:`ProgramError` unless the task was taught in exactly this scene."""
    if task.scene_name != scene.name:
        raise ProgramError(
            f"the task was taught in scene '{task.scene_name}', not '{scene.name}': "
            "a real arm runs a task only in the scene it was taught in"
        )
    if task.scene_hash != scene.content_hash:
        raise ProgramError(
            f"scene '{scene.name}' changed since the task was taught "
            f"(taught in {task.scene_hash[:19]}…, now {scene.content_hash[:19]}…): "
            "teach it again, or export with the scene file it was taught in"
        )


def task_program(task: TaughtTask, scene: Scene, ideal_cell: CellFactory) -> Program:
    """The task's segments in ``scene`` (checked: same scene, every target reachable)."""
    check_scene(task, scene)
    cell = ideal_cell(scene)
    try:
        return record_program(cell, scene, pick_place_of(task.to_state(scene), cell.world))
    finally:
        cell.close()


def task_id(task: TaughtTask, name: str) -> str:
    """A name and the digest of the task's canonical file text: the same task, the same id."""
    digest = hashlib.sha256(dump_task(task).encode()).hexdigest()[:12]
    return f"{name} (sha256:{digest})"


def export_urscript(
    task: TaughtTask,
    scene: Scene,
    options: ExportOptions,
    name: str,
    studio_version: str,
    date: str | None = None,
    *,
    ideal_cell: CellFactory,
) -> str:
    """The URScript program text for ``task``; :class:`ProgramError` if it must not run.

    ``name`` (the task file's, say), ``studio_version`` and ``date`` (default: now) go
    into the header comment.
    """
    program = task_program(task, scene, ideal_cell)
    header = Header(
        task_id=task_id(task, name),
        scene_name=scene.name,
        scene_hash=scene.content_hash,
        studio_version=studio_version,
        date=date or datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
    )
    return emit(program, UR10Kinematics(scene.robot_base), header, options)
