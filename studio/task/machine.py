"""The task machine: the one writer of the task state S = (S_a, S_g, S_m).

The paper keeps the task model apart from the dialogue model: the dialogue decides
*what* was taught or confirmed, the robot reports *which* step it carried out, and
the model alone moves S through its transitions. Here that split is enforced by
ownership. The dialogue (:mod:`studio.dialogue.teaching`) and the execution
(:mod:`studio.execution.executor`) send this machine events — taught, answered,
started, stepped, succeeded, dropped, abandoned — and read :attr:`TaskMachine.state`;
neither assigns it. Every transition is one of :mod:`studio.task.model`'s pure
functions, so the machine adds no rule of its own beyond checking that the robot
did what the model expected next.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace
from typing import Any

from studio.task import model
from studio.task.model import Param, TaskState


class ExecutionMismatch(RuntimeError):
    """The robot carried out a step the task model did not expect next (a bug, never input)."""


class TaskMachine:
    """The task being taught or run, as the paper's model has it, and its one writer."""

    def __init__(self, defaults: model.Defaults | None = None) -> None:
        self.defaults = defaults
        self._state = model.reset(defaults)
        self._after_drop = False

    @property
    def state(self) -> TaskState:
        """S = (S_a, S_g, S_m) with the candidate under Confirm and the phase."""
        return self._state

    @property
    def after_drop(self) -> bool:
        """The last request follows a drop (the reply says so)."""
        return self._after_drop

    # ----- teaching events ------------------------------------------------------------------
    def reset(self) -> None:
        """Forget the task: P_1, open, S_m empty (start over, a new task)."""
        self._state = model.reset(self.defaults)
        self._after_drop = False

    def resume(self, state: TaskState) -> None:
        """Take over a task from a file or an autosave."""
        self._state = state

    def taught(self, params: Mapping[Param, Any], guided: bool = False) -> tuple[Any, ...]:
        """Parameters given by an input; the model's effects (Approach, Request, Ready, ...)."""
        self._state, effects = model.give(self._state, params, guided=guided)
        return effects

    def answered(self, yes: bool, extra: Mapping[Param, Any] | None = None) -> tuple[Any, ...]:
        """A Yes or No to the candidate under Confirm (with what else the answer carried)."""
        self._state, effects = model.answer(self._state, yes, extra or None)
        return effects

    def candidate_guided(self) -> None:
        """Guiding took over from Confirm: the candidate is dropped, the arm is at P_c."""
        self._state = replace(self._state, candidate=None, arm=model.Arm.P_c)

    def undone(self) -> bool:
        """One teaching step back, never out of the teach phase; False if nothing to undo."""
        before = self._state
        if before.phase is not model.Phase.TEACH:
            return False
        target = model.undo(before)
        if target is before or target == before or target.phase is not model.Phase.TEACH:
            return False
        self._state = target
        return True

    # ----- execution events -----------------------------------------------------------------
    def started(self) -> None:
        """Execute: the teach phase ends, the robot begins with Pre."""
        self._state, _ = model.execute(self._state)
        self._after_drop = False

    def stepped(self, p: Param) -> None:
        """The robot carried out p: exactly that transition, or :class:`ExecutionMismatch`."""
        expected = model.required(self._state)
        if expected is not p:
            raise ExecutionMismatch(
                f"the robot carried out {p.name}, the task model expected {expected}"
            )
        self._state, _ = model.step(self._state)

    def succeeded(self) -> None:
        """The object is at its destination: Done, once every step was taken."""
        if model.required(self._state) is not None:
            raise ExecutionMismatch(f"success with {model.required(self._state)} still to do")
        self._state = replace(self._state, phase=model.Phase.DONE)

    def dropped(self) -> tuple[Any, ...] | None:
        """The object fell while held: the Drop bad state, then recovery (a Request for O).

        Returns the recovery's effects, or None when nothing was held (then it is a failure
        like any other, and the state goes back to teaching).
        """
        if self._state.gripper is not model.Gripper.CLOSED:
            self.abandoned()
            return None
        self._state, _ = model.f_drop(self._state)
        self._state, effects = model.f_recover(self._state)
        self._after_drop = True
        return effects

    def abandoned(self) -> None:
        """A failed or stopped execution: everything taught kept, teach phase, arm unknown (P_1)."""
        s = self._state
        self._state = replace(
            s,
            phase=model.Phase.TEACH,
            done=tuple(p for p in model.ORDER if p in s.confirmed),
            arm=model.Arm.P_1,
            gripper=model.Gripper.OPEN,
            candidate=None,
        )
