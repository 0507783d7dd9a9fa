"""Carrying out the taught task on the cell, with the task model following step by step.

:class:`Executor` starts an :class:`studio.execution.skill.Execution` from the taught
values and reports each completed step to the task machine (the one owner of the task
state), which takes exactly the transition the step names (Pre, G, F, Post, D, R; a
mismatch is a bug and raises). The outcome becomes the machine's Done, its Drop bad
state, or back to teaching with everything kept. It also makes the hover motions while
Confirm asks, and says so when the robot goes offline.

It knows no dialogue: what it has to say goes to a :class:`Narrator` the engine hands
it, which words it (``studio.dialogue.replies``) and puts it in the transcript.
"""

from __future__ import annotations

from typing import Any, Protocol

from studio.execution.free_moves import free_move_command
from studio.execution.placement import PickPlace, pick_place_of
from studio.execution.preview import CellFactory, Preview, execution_of, preview_task
from studio.execution.skill import Execution, Outcome
from studio.grasp import fits_in
from studio.pose import DOWN_WXYZ, Pose
from studio.robot import Cell, Command
from studio.scene import Scene
from studio.task import model
from studio.task.machine import ExecutionMismatch, TaskMachine
from studio.task.model import Param
from studio.ur10.model import HOME_JOINTS
from studio.world.queries import WorldQueries

HOVER = 0.15  # metres above a candidate's top while asking to confirm it

__all__ = ["Executor", "ExecutionMismatch", "Narrator"]


class Narrator(Protocol):
    """Where the executor's news goes: the engine's transcript, worded by the dialogue."""

    def say(self, text: str) -> None: ...
    def changed(self) -> None: ...
    def describe(self, twin: str) -> str: ...
    def next_question(self) -> str: ...
    def recovered(self, effects: tuple[Any, ...]) -> None: ...


class Executor:
    """The one execution at a time of a session, and the arm motions teaching asks for."""

    def __init__(
        self,
        scene: Scene,
        cell: Cell,
        machine: TaskMachine,
        narrator: Narrator,
        where: WorldQueries,
        ghost_cell: CellFactory,
    ) -> None:
        self.scene, self.cell, self.machine, self.where = scene, cell, machine, where
        #: who words what the execution has to say (the engine's transcript): never the dialogue
        self.narrator = narrator
        #: builds the ideal arm a preview runs on (handed in: the engine imports no back end)
        self.ghost_cell = ghost_cell
        self.execution: Execution | None = None
        #: the last "show me": what Run task then follows, while the task is the same
        self.preview: Preview | None = None
        self.outcome: dict[str, Any] | None = None
        self.offline = False
        #: the gripper's ``open`` that must finish before the arm goes home (start over)
        self._release: str | None = None

    @property
    def progress(self) -> float | None:
        return None if self.execution is None else self.execution.progress

    # ----- execution ------------------------------------------------------------------------------
    def start(self) -> None:
        state = self.machine.state
        if self.execution is not None:
            self.narrator.say("I'm already on it.")
            return
        if state.candidate is not None:
            self.narrator.say("First, please answer: " + self.narrator.next_question())
            return
        if not model.ready(state):
            self.narrator.say("I can't start yet. " + self.narrator.next_question())
            return
        task = pick_place_of(state, self.cell.world)
        warning = self._fit_warning(task)
        self.machine.started()
        self.execution = self._execution_of(task)
        self.outcome = None
        resuming = self.cell.gripper.state().held == task.object
        self.execution.start()
        if resuming:
            self.narrator.say(
                warning + f"I'm still holding {self.narrator.describe(task.object)}; carrying on."
            )
        else:
            self.narrator.say(warning + self.execution.note + "Executing.")

    def _execution_of(self, task: PickPlace) -> Execution:
        """The previewed run when the task is the one previewed, else a fresh one."""
        pv, self.preview = self.preview, None
        if pv is not None and _same_task(pv.task, task):
            ex = execution_of(self.cell, self.scene, pv)
            ex.on_step = self._on_step
            return ex
        return Execution(self.cell, self.scene, task, on_step=self._on_step)

    def show_plan(self) -> None:
        """ "show me" / Preview: plan the whole task and keep it for Run; nothing moves."""
        state = self.machine.state
        if self.execution is not None:
            self.narrator.say("I'm already on it.")
            return
        if not model.ready(state):
            self.narrator.say("I can't plan it yet. " + self.narrator.next_question())
            return
        task = pick_place_of(state, self.cell.world)
        pv = preview_task(self.cell, self.scene, task, self.ghost_cell)
        if pv.outcome.status != "success":
            self.preview = None
            self.narrator.say(f"{pv.outcome.message[:1].upper()}{pv.outcome.message[1:]}.")
            return
        self.preview = pv
        how = "going round what is in the way" if pv.planned else "on the straight way"
        self.narrator.say(pv.note + f"Here is how I'll do it, {how}: Run task follows this path.")

    def poll(self) -> None:
        if self.execution is None:
            return
        out = self.execution.poll()
        if out is not None:
            self._finished(out)
        self.narrator.changed()

    def stop(self, message: str | None) -> None:
        self.cell.submit(Command("stop"))
        if self.execution is not None:
            self.execution.abort("error", "stopped by the person")
            self._abandon("stopped by the person")
        if message:
            self.narrator.say(message)

    def _abandon(self, why: str) -> None:
        self.execution = None
        self.machine.abandoned()
        self.outcome = {"status": "error", "message": why}

    def _on_step(self, p: Param) -> None:
        """The robot carried out p: the task machine takes exactly that transition."""
        self.machine.stepped(p)
        self.narrator.changed()

    def _finished(self, out: Outcome) -> None:
        self.execution = None
        self.outcome = out.to_json()
        if out.status == "success":
            self.machine.succeeded()
            self.narrator.say(f"Done: {out.message.replace('_', ' ')}.")
            self.narrator.changed()
            return
        effects = self.machine.dropped() if out.status == "dropped" else None
        if effects is not None:
            self.narrator.say(f"Oops, I dropped {self.narrator.describe(out.object)}.")
            self.narrator.recovered(effects)
        else:
            if out.status != "dropped":
                self.machine.abandoned()
            self.narrator.say(f"I couldn't do it: {out.message}.")
        self.narrator.changed()

    def _fit_warning(self, task: PickPlace) -> str:
        """Say so when the object is too big for the container (the robot still tries)."""
        dest = task.destination.twin
        if not (
            self.scene.has(dest) and self.scene.twin(dest).container and self.scene.has(task.object)
        ):
            return ""
        obj, box = self.scene.twin(task.object), self.scene.twin(dest)
        if fits_in(obj, box):
            return ""
        what, where = self.narrator.describe(obj.id).capitalize(), self.narrator.describe(dest)
        return f"{what} may not fit in {where}; I'll try. "

    def release_and_go_home(self) -> str | None:
        """Start over: let go of whatever the gripper holds, then take the arm home.

        Going home still gripping (as before) carried the object off and left the
        gripper closed on it, so the next task's grasp failed. The gripper opens
        where it is first, and only once it has opened does the arm leave, so it
        does not drag the object along. Returns the twin let go of, if any.
        """
        grip = self.cell.gripper.state()
        if grip.held is None and not grip.closed:
            self.cell.submit(Command("move_joints", joints=HOME_JOINTS))
            return None
        self._release = self.cell.submit(Command("open"))
        return grip.held

    @property
    def releasing(self) -> bool:
        """The start-over release has not finished yet (the arm has not left for home)."""
        return self._release is not None

    def poll_release(self) -> None:
        """Once the start-over release finished, the arm goes home."""
        if self._release is not None and self.cell.result(self._release) is not None:
            self._release = None
            self.cell.submit(Command("move_joints", joints=HOME_JOINTS))

    # ----- teaching's motions and the robot's presence ---------------------------------------------
    def hover(self, param: Param, value: Any) -> None:
        """Move the arm over the candidate (S_a = P_c) so the person sees what it means."""
        target = self.where.destination_point(value) if param is Param.D else None
        if param is Param.O and isinstance(value, str) and self.scene.has(value):
            p = self.where.pose(value).position
            target = (p[0], p[1], p[2] + self.scene.twin(value).size[2] / 2)
        if target is None:
            return
        pose = Pose((target[0], target[1], target[2] + HOVER), DOWN_WXYZ)
        if self.cell.reachable(pose):
            cmd = free_move_command(self.cell, self.scene, pose, speed=0.8)
            if cmd is not None:
                self.cell.submit(cmd)

    def watch_online(self, online: bool) -> None:
        """Say when the robot goes and comes back; a running execution is left to its results.

        A broker restart takes the robot away for a second or two and the client resends
        what is pending when it returns, so the execution carries on; a robot that is
        really gone answers its pending command ``offline`` (at once, when its state stream
        stops) and the execution ends on that result.
        """
        if not online and not self.offline:
            self.offline = True
            self.narrator.say(
                "The robot is offline (no connection). Everything you taught is kept; "
                "I'll carry on when it is back."
            )
            self.narrator.changed()
        elif online and self.offline:
            self.offline = False
            self.narrator.say("The robot is back online. " + self.narrator.next_question())

    def went_offline(self, why: str) -> None:
        """Stop what runs, keep every taught parameter, tell the person once."""
        if self.execution is not None:
            self._abandon(f"the robot went offline ({why})")
        if not self.offline:
            self.offline = True
            self.narrator.say(
                f"The robot is offline ({why}). Everything you taught is kept; I'll carry on when it is back."
            )
        self.narrator.changed()


def _same_task(a: PickPlace, b: PickPlace) -> bool:
    """The same object, destination, release and grasp (a preview's grasp may be a fitted one)."""
    return (a.object, a.destination, a.release, a.force) == (
        b.object,
        b.destination,
        b.release,
        b.force,
    )
