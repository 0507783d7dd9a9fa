"""The executor's news in words: what the engine hands the executor to speak through.

The executor imports no dialogue (the layers forbid it); it tells a
:class:`~studio.execution.executor.Narrator` what happened, and this one words it with the
dialogue's replies and puts it in the session's transcript.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from studio.dialogue import replies

if TYPE_CHECKING:
    from studio.dialogue.teaching import Teaching
    from studio.dialogue.transcript import Transcript
    from studio.scene import Scene

#: what an import or reset during an execution says, before its own reply
RUN_STOPPED = "Stopped: {what} came while the robot was executing (from this tab or another)."


class Narration:
    """The executor's news, worded by the dialogue and put in the session's transcript."""

    def __init__(self, scene: Scene, log: Transcript, teaching: Teaching) -> None:
        self._scene, self._log, self._teaching = scene, log, teaching

    def say(self, text: str) -> None:
        self._log.say(text)

    def changed(self) -> None:
        self._log.changed()

    def describe(self, twin: str) -> str:
        return replies.describe(self._scene, twin)

    def next_question(self) -> str:
        return self._teaching.next_question()

    def recovered(self, effects: tuple[Any, ...]) -> None:
        self._teaching.react(effects)
