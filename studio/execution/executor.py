"""Carrying out the taught task on the cell, with the task model following step by step.

:class:`Executor` starts an :class:`studio.execution.skill.Execution` from the taught
values, lets the model take exactly the transition each completed step names
(Pre, G, F, Post, D, R: a mismatch raises :class:`ExecutionMismatch`, it is a bug),
and turns the outcome into the model's Done, its Drop bad state, or back to
teaching with everything kept. It also makes the hover motions while Confirm
asks, and says so when the robot goes offline.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from studio.dialogue import replies
from studio.dialogue.teaching import Teaching
from studio.dialogue.transcript import Transcript
from studio.execution.free_moves import free_move_command
from studio.execution.placement import PickPlace, pick_place_of
from studio.execution.preview import Preview, execution_of, preview_task
from studio.execution.skill import Execution, Outcome
from studio.grasp import fits_in
from studio.pose import DOWN_WXYZ, Pose
from studio.robot import Cell, Command
from studio.scene import Scene
from studio.task import model
from studio.task.model import Param
from studio.ur10.model import HOME_JOINTS
from studio.world.queries import WorldQueries

HOVER = 0.15  # metres above a candidate's top while asking to confirm it


class ExecutionMismatch(RuntimeError):
    """The executor carried out a step the task model did not expect next (a bug, never input)."""


class Executor:
    """The one execution at a time of a session, and the arm motions teaching asks for."""

    def __init__(
        self, scene: Scene, cell: Cell, teaching: Teaching, log: Transcript, where: WorldQueries
    ) -> None:
        self.scene, self.cell, self.teaching, self.log, self.where = (
            scene,
            cell,
            teaching,
            log,
            where,
        )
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
        t = self.teaching
        if self.execution is not None:
            self.log.say("I'm already on it.")
            return
        if t.state.candidate is not None:
            self.log.say("First, please answer: " + t.next_question())
            return
        if not model.ready(t.state):
            self.log.say("I can't start yet. " + t.next_question())
            return
        task = pick_place_of(t.state, self.cell.world)
        warning = self._fit_warning(task)
        t.state, _ = model.execute(t.state)
        self.execution = self._execution_of(task)
        self.outcome = None
        t.after_drop = False
        resuming = self.cell.gripper.state().held == task.object
        self.execution.start()
        if resuming:
            self.log.say(
                warning
                + f"I'm still holding {replies.describe(self.scene, task.object)}; carrying on."
            )
        else:
            self.log.say(warning + self.execution.note + "Executing.")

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
        t = self.teaching
        if self.execution is not None:
            self.log.say("I'm already on it.")
            return
        if not model.ready(t.state):
            self.log.say("I can't plan it yet. " + t.next_question())
            return
        pv = preview_task(self.cell, self.scene, pick_place_of(t.state, self.cell.world))
        if pv.outcome.status != "success":
            self.preview = None
            self.log.say(f"{pv.outcome.message[:1].upper()}{pv.outcome.message[1:]}.")
            return
        self.preview = pv
        how = "going round what is in the way" if pv.planned else "on the straight way"
        self.log.say(pv.note + f"Here is how I'll do it, {how}: Run task follows this path.")

    def poll(self) -> None:
        if self.execution is None:
            return
        out = self.execution.poll()
        if out is not None:
            self._finished(out)
        self.log.changed()

    def stop(self, message: str | None) -> None:
        self.cell.submit(Command("stop"))
        if self.execution is not None:
            self.execution.abort("error", "stopped by the person")
            self._abandon("stopped by the person")
        if message:
            self.log.say(message)

    def _abandon(self, why: str) -> None:
        self.execution = None
        self.teaching.state = back_to_teach(self.teaching.state)
        self.outcome = {"status": "error", "message": why}

    def _on_step(self, p: Param) -> None:
        """The robot carried out p: the model takes exactly that transition."""
        t = self.teaching
        expected = model.required(t.state)
        if expected is not p:
            raise ExecutionMismatch(
                f"the robot carried out {p.name}, the task model expected {expected}"
            )
        t.state, _ = model.step(t.state)
        self.log.changed()

    def _finished(self, out: Outcome) -> None:
        t = self.teaching
        self.execution = None
        self.outcome = out.to_json()
        if out.status == "success":
            if model.required(t.state) is not None:
                raise ExecutionMismatch(f"success with {model.required(t.state)} still to do")
            t.state = replace(t.state, phase=model.Phase.DONE)
            self.log.say(f"Done: {out.message.replace('_', ' ')}.")
        elif out.status == "dropped" and t.state.gripper is model.Gripper.CLOSED:
            t.state, _ = model.f_drop(t.state)
            t.state, effects = model.f_recover(t.state)
            t.after_drop = True
            self.log.say(f"Oops, I dropped {replies.describe(self.scene, out.object)}.")
            t.react(effects)
        else:
            t.state = back_to_teach(t.state)
            self.log.say(f"I couldn't do it: {out.message}.")
        self.log.changed()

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
        what, where = (
            replies.describe(self.scene, obj.id).capitalize(),
            replies.describe(self.scene, dest),
        )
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
            self.log.say(
                "The robot is offline (no connection). Everything you taught is kept; "
                "I'll carry on when it is back."
            )
            self.log.changed()
        elif online and self.offline:
            self.offline = False
            self.log.say("The robot is back online. " + self.teaching.next_question())

    def went_offline(self, why: str) -> None:
        """Stop what runs, keep every taught parameter, tell the person once."""
        if self.execution is not None:
            self._abandon(f"the robot went offline ({why})")
        if not self.offline:
            self.offline = True
            self.log.say(
                f"The robot is offline ({why}). Everything you taught is kept; I'll carry on when it is back."
            )
        self.log.changed()


def back_to_teach(state: model.TaskState) -> model.TaskState:
    """After a failed or stopped execution: keep everything taught, teach phase, arm unknown (P_1)."""
    return replace(
        state,
        phase=model.Phase.TEACH,
        done=tuple(p for p in model.ORDER if p in state.confirmed),
        arm=model.Arm.P_1,
        gripper=model.Gripper.OPEN,
        candidate=None,
    )


def _same_task(a: PickPlace, b: PickPlace) -> bool:
    """The same object, destination, release and grasp (a preview's grasp may be a fitted one)."""
    return (a.object, a.destination, a.release, a.force) == (
        b.object,
        b.destination,
        b.release,
        b.force,
    )
