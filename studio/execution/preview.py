"""Preview: the whole pick-and-place planned and played on an ideal arm before anything moves.

"show me" (and the Preview button) need the path the arm *will* take: the same grasp
choice, the same straight-or-planned decisions, the same planned joint paths. So the
preview runs the very :class:`studio.execution.skill.Execution` on a kinematic twin of the cell
(an ideal arm built by the cell factory the engine is handed, :func:`studio.kinematic.kinematic_cell`
in every front end; started at the real arm's joints, the twins
where the real world model has them now) and records the joints it passes. ``Run`` then
hands the preview to the real execution, which follows its planned paths as long as the
cell is as it was; if something moved since, it plans again and says so.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, Outcome
from studio.motion.planner import JointPath
from studio.pose import Pose, Vec3
from studio.robot import Cell, Joints
from studio.scene import Scene, Twin

#: Builds an ideal cell of a scene: the arm a preview or dry run plays on (no physics).
CellFactory = Callable[[Scene], Cell]
#: Robot seconds between the recorded joint vectors (the ghost arm's steps).
SAMPLE_PERIOD = 0.05
#: A twin moved farther than this (metres) since the preview: the plan is redone.
MOVED = 0.005


@dataclass(frozen=True)
class Preview:
    """What a task will do, computed without moving the arm."""

    task: PickPlace
    joints: tuple[Joints, ...]  # the arm every SAMPLE_PERIOD of the run
    tcp: tuple[Vec3, ...]  # the TCP at those instants: the line drawn in the browser
    planned: tuple[JointPath, ...]
    outcome: Outcome  # on the ideal arm: success, or why not (an obstacle named)
    note: str
    world: tuple[tuple[str, Vec3], ...]  # where every twin was when previewed

    def still_valid(self, cell: Cell, scene: Scene) -> bool:
        """The cell as previewed: every twin within MOVED of where it was."""
        now = {t.id: cell.world.pose_of(t.id).position for t in scene.twins}
        return all(math.dist(now[tid], p) <= MOVED for tid, p in self.world if tid in now)


def preview_task(cell: Cell, scene: Scene, task: PickPlace, ghost_cell: CellFactory) -> Preview:
    """Play ``task`` on an ideal copy of ``cell`` as it is now; the real arm does not move."""
    world = tuple((t.id, cell.world.pose_of(t.id).position) for t in scene.twins)
    here = replace(scene, twins=tuple(_where_now(t, cell) for t in scene.twins))
    ghost = ghost_cell(here)
    ghost.arm.jog(cell.arm.state().joints)
    execution = Execution(ghost, here, task)
    joints: list[Joints] = []

    def record() -> None:
        joints.append(ghost.arm.state().joints)

    outcome = _run_recording(ghost, execution, record)
    kin = ghost.arm.kinematics
    tcp = tuple(kin.fk(q).position for q in joints)
    return Preview(
        execution.task, tuple(joints), tcp, tuple(execution.planned), outcome, execution.note, world
    )


def execution_of(cell: Cell, scene: Scene, preview: Preview) -> Execution:
    """The real run of a previewed task: along the previewed paths while the cell is as it
    was; planned afresh, and said, when something moved since."""
    if preview.still_valid(cell, scene):
        return Execution(cell, scene, preview.task, follow=list(preview.planned))
    return Execution(cell, scene, preview.task, note=CHANGED)


#: Said when Run follows a preview the cell no longer matches.
CHANGED = "Something moved since the preview; I planned again. "


def _run_recording(ghost: Cell, execution: Execution, record: Callable[[], None]) -> Outcome:
    """run_blocking, with the joints recorded every SAMPLE_PERIOD."""
    execution.start()
    elapsed = 0.0
    record()
    while (out := execution.poll()) is None:
        if elapsed > 120.0:
            return execution.abort("error", "the preview did not finish within 120 s")
        ghost.advance(SAMPLE_PERIOD)
        elapsed += SAMPLE_PERIOD
        record()
    return out


def _where_now(twin: Twin, cell: Cell) -> Twin:
    pose = cell.world.pose_of(twin.id)
    return replace(twin, position=pose.position, yaw=math.degrees(_yaw(pose)))


def _yaw(pose: Pose) -> float:
    w, x, y, z = pose.wxyz
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
