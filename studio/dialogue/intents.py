"""What each kind of utterance does: the dialogue's intents as a table.

An :class:`studio.dialogue.language.Understanding` carries an intent (teach,
confirm, reject, execute, stop, undo, reset, status, help); :class:`Intents`
looks up its handler and runs it. Teaching intents go through the pure
parameter builder and then :class:`studio.dialogue.teaching.Teaching`; the ones
that touch execution call the engine's callbacks, so this layer knows no robot.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from studio.dialogue import replies
from studio.dialogue.actions import refusal
from studio.dialogue.fusion import Gesture
from studio.dialogue.language import Understanding
from studio.dialogue.params import Built, ParameterBuilder
from studio.dialogue.program_teaching import ProgramTeaching
from studio.dialogue.teaching import Teaching
from studio.dialogue.transcript import Transcript
from studio.formats.taskfile import Modality
from studio.pose import Pose
from studio.task import model
from studio.task.model import Param

Handler = Callable[[Understanding, Modality, Gesture | None], None]


@dataclass(frozen=True)
class EngineActions:
    """What the intents may ask of the engine beyond teaching."""

    start: Callable[[], None]  # execute the taught task
    stop: Callable[[str | None], None]  # stop, saying the message if any
    reset: Callable[[], None]  # start over
    executing: Callable[[], bool]
    new_task: Callable[[], None]  # the last one is done: begin the next
    tcp: Callable[[], Pose]  # where the arm's TCP is now
    next_move: Callable[[Modality], None]  # a program's next move, once this one is taught
    preview: Callable[[], None]  # plan the task and show it, moving nothing


class Intents:
    """Dispatches an understood utterance to its handler."""

    def __init__(
        self,
        teaching: Teaching,
        builder: ParameterBuilder,
        log: Transcript,
        engine: EngineActions,
        program: ProgramTeaching,
    ) -> None:
        self.teaching, self.builder, self.log, self.engine = teaching, builder, log, engine
        self.program = program
        self._table: dict[str, Handler] = {
            "confirm": self._confirm,
            "reject": self._reject,
            "teach": self._teach,
            "execute": lambda u, m, g: engine.start(),
            "preview": lambda u, m, g: engine.preview(),
            "stop": lambda u, m, g: engine.stop("Stopped."),
            "undo": lambda u, m, g: self._undo(),
            "reset": lambda u, m, g: engine.reset(),
            "status": lambda u, m, g: log.say(teaching.status_text()),
            "help": lambda u, m, g: log.say(replies.HELP),
        }

    def handle(self, u: Understanding, modality: Modality, gesture: Gesture | None) -> None:
        state = self.teaching.state
        if state.phase is model.Phase.DONE:
            if u.intent in ("teach", "reject") and (u.object or u.destination):
                self.engine.new_task()
            elif u.intent == "execute":
                self.log.say("That task is done. Tell me the next one, or say 'start over'.")
                self.log.changed()
                return
        self._table.get(u.intent, self._not_understood)(u, modality, gesture)
        if u.execute and u.intent != "execute" and model.ready(self.teaching.state):
            self.engine.start()
        self.engine.next_move(modality)
        self.log.changed()

    def resolve_anaphora(self, u: Understanding) -> Understanding:
        """'it' refers to the object already being taught; only without one is it deixis."""
        ref, state = u.object, self.teaching.state
        if ref is None or not ref.anaphoric:
            return u
        if Param.O in state.memory or state.candidate is not None:
            return replace(u, object=None)
        return u

    def _build(self, u: Understanding, gesture: Gesture | None, modality: Modality) -> Built:
        built = self.builder.build(u, gesture, modality, self.teaching.state, self.engine.tcp)
        for text in built.replies:
            self.log.say(text)
        return built

    def _confirm(self, u: Understanding, modality: Modality, gesture: Gesture | None) -> None:
        built = self._build(u, gesture, modality)
        self.teaching.answer(True, modality, built.params or None, built.modalities)

    def _reject(self, u: Understanding, modality: Modality, gesture: Gesture | None) -> None:
        built = self._build(u, gesture, modality)
        candidate = self.teaching.state.candidate
        if candidate is None and not built.params:
            self.log.say("There's nothing for me to undo a choice about right now.")
        elif candidate is None:
            self.teaching.give(built.params, built.modalities, modality)
        else:
            self.teaching.answer(False, modality, built.params, built.modalities)

    def _teach(self, u: Understanding, modality: Modality, gesture: Gesture | None) -> None:
        same = self.program.same_as_before() if u.same else {}  # "do the same with X"
        built = self._build(u, gesture, modality)
        for p, v in same.items():
            built.params.setdefault(p, v)
            built.modalities.setdefault(p, modality)
        if built.params:
            self.teaching.give(built.params, built.modalities, modality)
        elif built.explained:
            pass  # the reason was already said
        elif u.object is not None or u.destination is not None:
            self.log.say(self.teaching.ungroundable_text(u))
        else:
            self.log.say(replies.not_understood(u.text))

    def _not_understood(
        self, u: Understanding, modality: Modality, gesture: Gesture | None
    ) -> None:
        if u.refused:  # "pour the water": named, not "I didn't understand"
            self.log.say(refusal(u.refused, rest_taught=False))
            return
        self.log.say(replies.not_understood(u.text))

    def _undo(self) -> None:
        if self.engine.executing():
            self.log.say("I'm executing; say stop first.")
            return
        self.teaching.undo()
