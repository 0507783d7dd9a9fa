"""What front ends read of a session: the task state, the transcript, the run, the robot.

The read side of :class:`studio.engine.session.Session`, apart from the events it takes:
every property here only reads the parts the session owns (the teaching and its task
machine, the transcript, the executor, the cell), so no front end can change them by
reading.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from studio.pose import Pose
from studio.robot import RobotState
from studio.task import model
from studio.task.model import Param
from studio.world.queries import twin_of

if TYPE_CHECKING:
    from studio.dialogue.teaching import Teaching
    from studio.dialogue.transcript import Transcript, Turn
    from studio.engine.documents import SessionDocuments
    from studio.execution.executor import Executor
    from studio.execution.skill import Execution
    from studio.robot import Cell
    from studio.speech.listening import Listening
    from studio.world.queries import WorldQueries


class SessionReadout:
    """Read-only views of a session's parts (mixed into :class:`Session`, which owns them)."""

    teaching: Teaching
    log: Transcript
    executor: Executor
    cell: Cell
    where: WorldQueries
    docs: SessionDocuments
    listening: Listening

    @property
    def state(self) -> model.TaskState:
        return self.teaching.state

    @property
    def transcript(self) -> list[Turn]:
        return self.log.turns

    @property
    def prompt(self) -> str:
        return self.log.prompt

    @property
    def revision(self) -> int:
        return self.log.revision

    @property
    def provenance(self) -> dict[Param, Any]:
        return self.teaching.provenance

    @property
    def confirmations(self) -> int:
        return self.teaching.confirmations

    @property
    def completed_tasks(self) -> list[dict[str, Any]]:
        return self.teaching.completed_tasks

    @property
    def execution(self) -> Execution | None:
        return self.executor.execution

    @property
    def execution_outcome(self) -> dict[str, Any] | None:
        return self.executor.outcome

    @property
    def dialogue_state(self) -> str:
        return self.docs.dialogue_state()

    @property
    def highlighted(self) -> str | None:
        c = self.state.candidate
        return None if c is None else twin_of(c.value)

    @property
    def asking_heard(self) -> bool:
        """A doubtful spoken reading waits for its yes or no ("Did you say ...?")."""
        return self.listening.pending is not None

    @property
    def choices(self) -> list[str]:
        c = self.state.candidate
        return [] if c is None else [twin_of(v) for v in (c.value, *c.queue)]

    @property
    def busy(self) -> bool:
        return (
            self.executor.execution is not None
            or self.executor.releasing
            or self.cell.arm.state().busy
        )

    @property
    def robot_offline(self) -> bool:
        """The robot went offline and has not come back (said once in the transcript)."""
        return self.executor.offline

    @property
    def progress(self) -> float | None:
        return self.executor.progress

    def robot_state(self) -> RobotState:
        return self.cell.state()

    def twin_poses(self) -> dict[str, Pose]:
        return self.where.poses()
