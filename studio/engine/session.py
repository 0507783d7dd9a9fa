"""``studio.Session``: the one engine every front end drives.

Inputs are modality-tagged events on the session's clock (utterance, pointing,
confirmation, guiding, time passing); outputs are the robot's utterances, the
dialogue state (Request / Confirm / Execute, and Done), the candidate under
confirmation, the task-model state and the taught task. The browser studio,
``studio run`` scripts and the tests all call these same methods; no front end
holds dialogue logic.

The session itself only routes. Its parts, each one concern:

- :class:`studio.dialogue.fusion.Fusion`: deictic words and pointing matched in time;
- :class:`studio.dialogue.params.ParameterBuilder`: understood words (and their
  gesture) as the task model's parameters, pure;
- :class:`studio.dialogue.teaching.Teaching`: the task state, its transitions and replies;
- :class:`studio.execution.executor.Executor`: the execution on the robot cell;
- :class:`studio.world.queries.WorldQueries`: where things are, what a gesture designates.

The robot cell (arm, gripper, world model) is an argument: the command-line
entry points build it (pybullet, the kinematic arm, a remote robot); the
engine imports no back end.
"""

from __future__ import annotations

import functools
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any, ParamSpec, TypeVar

from studio import jsonio
from studio.dialogue import replies
from studio.dialogue.fusion import Fusion, FusionWindow, Gesture, HeldUtterance, needs_pointing
from studio.dialogue.intents import EngineActions, Intents
from studio.dialogue.language import LanguageModel
from studio.dialogue.params import ParameterBuilder
from studio.dialogue.program_teaching import ProgramTeaching
from studio.dialogue.teaching import Teaching
from studio.dialogue.transcript import Transcript, Turn
from studio.engine import events
from studio.engine.documents import SessionDocuments
from studio.engine.narration import RUN_STOPPED, Narration
from studio.engine.readout import SessionReadout
from studio.execution.executor import Executor
from studio.execution.free_moves import guided_pose_hits
from studio.execution.preview import CellFactory, Preview
from studio.formats.autosave import Autosaved, read_autosave, usable_memory, write_autosave
from studio.formats.script import Event
from studio.formats.taskfile import Modality, TaskFileError, task_from_json
from studio.motion.planner import the
from studio.pose import Pose
from studio.robot import Cell, RobotUnavailable
from studio.scene import Scene
from studio.speech.heard import Heard
from studio.speech.listening import Listening, pointing_times
from studio.task import model
from studio.task.model import Param
from studio.world.queries import WorldQueries

__all__ = ["FusionWindow", "Session", "Turn"]

_P = ParamSpec("_P")
_R = TypeVar("_R")


def _robot_guard(method: Callable[..., _R]) -> Callable[..., _R | None]:
    """A robot that goes offline mid-call is reported, never raised into a front end."""

    @functools.wraps(method)
    def wrapper(self: Session, *args: Any, **kwargs: Any) -> _R | None:
        with self.lock:
            try:
                return method(self, *args, **kwargs)
            except RobotUnavailable as exc:
                self.executor.went_offline(str(exc))
                return None

    return wrapper


class Session(SessionReadout):
    """A teaching session in one scene, with one robot cell."""

    def __init__(
        self,
        scene: Scene,
        cell: Cell,
        *,
        ghost_cell: CellFactory,
        window: FusionWindow | None = None,
    ) -> None:
        """``ghost_cell`` builds the ideal arm Preview and the URScript export plan on (the
        front end chooses it, :func:`studio.kinematic.kinematic_cell`: the engine imports no
        back end)."""
        self.scene, self.cell, self.ghost_cell = scene, cell, ghost_cell
        self._taking_moves = False  # _next_move's loop is running (see there)
        self._hover_wanted: tuple[Param, Any] | None = None
        self.clock = 0.0
        self.lock = threading.RLock()
        self.language = LanguageModel(scene)
        self.log = Transcript(lambda: self.clock, replies.request("object"))
        self.where = WorldQueries(scene, cell.world)
        self.fusion = Fusion(window)
        self.listening = Listening()
        self.builder = ParameterBuilder(scene, self.language, self.where)
        self.teaching = Teaching(scene, self.log, self.where, self._hover, lambda: self.clock)
        self.executor = Executor(
            scene,
            cell,
            self.teaching.machine,
            Narration(scene, self.log, self.teaching),
            self.where,
            ghost_cell,
        )
        self.program = ProgramTeaching(scene, self.teaching, self.log)
        actions = EngineActions(
            start=self._execute,
            stop=self.executor.stop,
            reset=self.reset,
            executing=lambda: self.executor.execution is not None,
            new_task=self._new_task,
            tcp=lambda: self.cell.arm.state().tcp,
            next_move=self._next_move,
            preview=self.executor.show_plan,
        )
        self.intents = Intents(self.teaching, self.builder, self.log, actions, self.program)
        #: the documents front ends read (what was taught, the model, results, exports)
        self.docs = SessionDocuments(
            scene, self.teaching, self.program, self.executor, self.log, self.where, self.builder
        )

    # ===== inputs ==================================================================
    @_robot_guard
    def say(self, text: Any, modality: str = "typed") -> None:
        """An utterance (typed or spoken). Never raises; nonsense gets a polite reply."""
        text = _clean_text(text)
        self.log.log("user", text if text else "(nothing)")
        mod = Modality.SPEECH if modality == "speech" else Modality.TYPED
        if self.listening.pending is not None:
            intent = self.language.understand_moves(text, self.where.positions())[0].intent
            if intent in ("confirm", "reject"):
                return self._heard_answered(intent == "confirm")
            self.listening.take()
        self._understand(text, mod, None)

    @_robot_guard
    def hear(self, heard: Heard) -> None:
        """A spoken utterance as recognised, its audio ending now. Acted on only when heard
        clearly; its pointing words are fused with the gestures made as each was said."""
        self.log.log("user", heard.text or "(nothing heard)", heard.to_json())
        if self.listening.pending is not None and heard.text:
            intent = self.language.understand_moves(heard.text, self.where.positions())[0].intent
            if intent in ("confirm", "reject") and heard.confidence >= self.listening.confident:
                return self._heard_answered(intent == "confirm")
        u = self.language.understand_moves(heard.text, self.where.positions())[0]
        reply = self.listening.judge(heard, u)
        if reply is not None:
            if self.listening.pending is not None:  # the gestures made while it was said, kept
                self.listening.gesture = self._fused(pointing_times(u, heard, self.clock))
            self.log.say(reply)
            self.log.changed()
            return
        self._understand(heard.text, Modality.SPEECH, heard)

    def unheard(self, reason: str) -> None:
        """Audio that could not be listened to (not a WAV, too long, silent): said back in one
        line of the transcript. Nothing else changes, the prompt and a question waiting for its
        answer included (a muted microphone must not cancel "Did you say ...?")."""
        self.log.log("robot", f"I didn't catch that: {_clean_text(reason)}.")

    def _heard_answered(self, yes: bool) -> None:
        """Yes or no to "Did you say ...?": the reading acted on, or asked for again."""
        gesture = self.listening.gesture
        heard = self.listening.take()
        if not yes or heard is None:
            self.log.say("Sorry. Please say it again.")
            self.log.changed()
            return
        self._understand(heard.text, Modality.SPEECH, heard, gesture)

    def _understand(
        self, text: str, mod: Modality, heard: Heard | None, kept: Gesture | None = None
    ) -> None:
        moves = self.language.understand_moves(text, self.where.positions())
        u = self.intents.resolve_anaphora(moves[0])
        if self.program.listed is not None and u.intent in ("confirm", "reject"):
            return self._list_answered(u.intent == "confirm", mod)
        if self.program.queue(u, moves[1:]):
            return self.log.changed()  # "all the cubes": the list is confirmed first
        if kept is not None:  # asked back: the gestures made while it was said
            return self.intents.handle(u, mod, kept)
        times = [self.clock] if heard is None else pointing_times(u, heard, self.clock)
        near = [self.fusion.gesture_near(t, consume=False) for t in times]
        if needs_pointing(u) and not any(near):
            self.fusion.hold(HeldUtterance(self.clock, u, mod))
            self.log.changed()
            return
        self.intents.handle(u, mod, self._fused(times))

    def _fused(self, times: list[float]) -> Gesture | None:
        """One gesture per pointing word, nearest when it was said; with two ("put this there"),
        the second is the destination's."""
        found = self.fusion.gestures_for(times)
        first = next((g for g in found if g is not None), None)
        second = found[1] if len(found) > 1 and found[0] is not None else None
        if first is None or second is None:
            return first
        return Gesture(first.t, first.result, then=second)

    @_robot_guard
    def point(self, target: Any) -> None:
        """A pointing gesture: a twin id, ``{"origin", "direction"}`` ray, or ``{"at": [x, y, z]}``."""
        result = self.where.resolve_pointing(target)
        if result is None:
            self.log.say("I couldn't tell what you pointed at.")
            return
        if not result.candidates and result.hit is None:
            self.log.say(
                "You pointed at nothing I know; try pointing at an object, the box or the table."
            )
            return
        gesture = Gesture(self.clock, result)
        held = self.fusion.take_held(self.clock)
        if held is not None:
            self.intents.handle(held.understanding, held.modality, gesture)
        else:
            self.fusion.add_gesture(gesture)
        self.log.changed()

    @_robot_guard
    def confirm(self, yes: bool) -> None:
        """A yes/no from a button."""
        self.log.log("user", "Yes" if yes else "No")
        if self.listening.pending is not None:
            return self._heard_answered(bool(yes))
        if self.program.listed is not None:
            return self._list_answered(bool(yes), Modality.CONFIRMATION)
        self.teaching.answer(bool(yes), Modality.CONFIRMATION)
        self._next_move(Modality.CONFIRMATION)

    @_robot_guard
    def guide(self, pose: Pose) -> str | None:
        """The person dragged the TCP to ``pose``: the arm follows by IK. Returns a message if not."""
        if self.executor.execution is not None:
            return "I'm busy executing; say stop first."
        ik = self.cell.arm.kinematics.ik(pose, self.cell.arm.state().joints)
        if ik.joints is None:
            msg = "I can't reach that pose; I stay where I was."
            self.log.say(msg)
            return msg
        if (hit := guided_pose_hits(self.cell, self.scene, ik.joints)) is not None:
            msg = f"That would put the arm into {the(hit)}; I stay where I was."
            self.log.say(msg)
            return msg
        self.cell.arm.jog(ik.joints)
        self.teaching.guided_onto(pose)
        self.log.changed()
        return None

    @_robot_guard
    def teach_current_pose(self, label: str) -> None:
        """Buttons 'Teach as pregrasp/grasp/postgrasp/destination'."""
        params, said = self.builder.current_pose_as(
            label, self.teaching.state, self.cell.arm.state().tcp
        )
        for text in said:
            self.log.say(text)
        if params:
            self.teaching.give(params, dict.fromkeys(params, Modality.GUIDING), Modality.GUIDING)
        self.log.changed()

    @_robot_guard
    def run_task(self) -> None:
        """Button 'Run task': the same as saying "go" (a program runs all its steps; this
        started only the task taught last, dropping a program's other steps)."""
        self._execute()

    @_robot_guard
    def show_plan(self) -> None:
        """Button 'Preview' (and "show me"): the planned path, drawn before anything moves."""
        self.executor.show_plan()
        self.log.changed()

    @property
    def plan_preview(self) -> Preview | None:
        """The path Run task will follow, once previewed (None after it ran or was not asked)."""
        return self.executor.preview

    @_robot_guard
    def stop(self) -> None:
        self.executor.stop("Stopped.")

    @_robot_guard
    def reset(self) -> None:
        """Start over: forget the task, the arm goes back to its start, objects stay where they are.
        A run it interrupts is stopped visibly (a Reset pressed in another tab was silent)."""
        self._stop_run_for("a Reset")
        self.teaching.start_over()
        self.program.forget()
        self.fusion.clear()
        self.listening.take()
        self.executor.outcome = None
        held = self.executor.release_and_go_home()
        let_go = (
            ""
            if held is None
            else f"I've let go of {replies.describe(self.scene, held)} where it was. "
        )
        self.log.say(let_go + "Let's start over. " + replies.request("object"))

    @_robot_guard
    def reset_scene(self) -> None:
        """Put the twins (and the arm) back as the scene file has them; the task stays taught
        (``reset``, "start over", is the one that forgets it). A running task is stopped."""
        self.executor.stop(None)
        self.cell.world.reset()
        self.log.say(
            f"The {self.scene.name} scene is back as its file has it. "
            + self.teaching.next_question()
        )

    def apply(self, ev: Event) -> str | None:
        """One script (or recording) event: the same call the browser's input makes; why it
        changed nothing, for inputs that can fail that way (:func:`studio.engine.events.apply`)."""
        return events.apply(self, ev)

    @_robot_guard
    def advance(self, seconds: float) -> None:
        """Let time pass: the robot moves, executions progress, fusion windows expire."""
        seconds = max(0.0, float(seconds))
        self.cell.advance(seconds)
        self.clock += seconds
        arm = self.cell.arm.state()
        self.executor.watch_online(arm.online)
        self.executor.poll_release()
        if self.executor.execution is not None:
            self.executor.poll()
            if self.executor.execution is None and self.state.phase is model.Phase.DONE:
                if self.program.step_done():  # a program's next step, right after the last
                    self.executor.start()
        elif arm.busy:
            self.log.changed()
        expired = self.fusion.expire(self.clock)
        for h in expired.utterances:
            self.intents.handle(h.understanding, h.modality, None)
        for g in expired.gestures:
            self.teaching.lone_gesture(g)

    def import_task_text(self, text: str) -> None:
        """Load a taught task (validated against the schema and this scene); a bad file changes nothing."""
        try:
            data = jsonio.loads(text)
        except jsonio.JsonInputError as exc:
            raise TaskFileError([f"<upload>: {exc}"]) from None
        task = task_from_json(data, self.scene, where="<upload>")
        with self.lock:
            self._stop_run_for("an imported task")
            prov = {p: task.provenance[p] for p in task.provenance if task.taught(p)}
            self.teaching.resume(task.to_state(self.scene), prov)
            self.log.say("Task loaded. " + replies.ready(self.scene, self.teaching.memory_names()))

    def save_autosave(self, path: str | Path) -> None:
        """Write the teaching atomically (``teachin-autosave/1``): a crash loses nothing."""
        write_autosave(path, self.docs.autosaved(), self.scene)

    def load_autosave(self, path: str | Path) -> None:
        """Resume what was taught; :class:`studio.formats.autosave.AutosaveError` if the file is not one."""
        self.resume(read_autosave(path, self.scene))

    def resume(self, saved: Autosaved) -> None:
        """Resume teaching from what an autosave (or a recording's header) kept."""
        memory = usable_memory(saved.memory, self.scene)
        with self.lock:
            self.teaching.completed_tasks = saved.completed_tasks
            self.program.resume(saved.program_steps, saved.pending_moves, saved.list_unconfirmed)
            state = model.from_memory(memory, self.teaching.defaults)
            self.teaching.resume(state, {p: v for p, v in saved.provenance.items() if p in memory})
            if self.program.listed is None:
                self._next_move(Modality.TYPED)  # the task kept was complete: the next move begins
            if saved.interrupted is not None:
                self.log.say(
                    replies.resumed_run(saved.interrupted["step"], saved.interrupted["steps"])
                )
            self.log.changed()

    def _next_move(self, modality: Modality) -> None:
        """A program's next moves, each once the one taught before is complete; what was
        confirmed before in the program is not asked again.

        A loop, not recursion (issue 22): handling a move calls back here when it is taught;
        that inner call returns at once and this loop takes the next move, so 499 moves
        need one stack frame, not 499."""
        if self._taking_moves:
            return
        self._taking_moves = True
        try:
            while True:
                self.program.accept_known()
                u = self.program.next_move()
                if u is None:
                    break
                self.intents.handle(u, modality, None)
        finally:
            self._taking_moves = False
        if self._hover_wanted is not None:  # the arm shows only the last move the loop reached
            self.executor.hover(*self._hover_wanted)
            self._hover_wanted = None

    def _hover(self, param: Param, value: Any) -> None:
        """The arm over a candidate; inside the moves loop only the last one counts (each hover
        plans around every twin, so hovering per move made a list of n moves cost n²)."""
        if self._taking_moves:
            self._hover_wanted = (param, value)
        else:
            self.executor.hover(param, value)

    def _list_answered(self, yes: bool, modality: Modality) -> None:
        u = self.program.answer_list(yes)
        if u is not None:
            self.intents.handle(u, modality, None)
        self.log.changed()

    def _execute(self) -> None:
        self.program.start()
        self.executor.start()

    def _stop_run_for(self, what: str) -> None:
        """An import or a reset while the robot executes stops the run, and says so in the
        transcript every tab shows (it stopped silently: issue 22); else only the arm stops."""
        running = self.executor.execution is not None
        self.executor.stop(RUN_STOPPED.format(what=what) if running else None)

    def _new_task(self) -> None:
        self.teaching.new_task()
        self.executor.outcome = None


def _clean_text(text: Any) -> str:
    """Utterances as text: non-strings, control characters and huge inputs made harmless."""
    if not isinstance(text, str):
        text = "" if text is None else str(text)
    text = "".join(ch if ch.isprintable() else " " for ch in text[:2000])
    return " ".join(text.split())
