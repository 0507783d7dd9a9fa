"""The studio's side of a recording: inputs as script events, and what the session did.

:class:`studio.ui.app.StudioApp` hands every input to :meth:`SessionRecorder.input`
(stamped with the session clock, just before the session gets it) and calls
:meth:`SessionRecorder.observe` after each input and each clock tick, under the
session's lock. Observing is cheap when nothing changed (one revision compare);
the lines go to :class:`studio.formats.recording.Recorder`, whose own thread writes them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from studio.formats.recording import Recorder, note
from studio.formats.script import Event

if TYPE_CHECKING:
    from studio.engine.session import Session


class SessionRecorder:
    """Turns one session's inputs and changes into recording lines."""

    def __init__(self, session: Session, recorder: Recorder) -> None:
        self.session = session
        self.recorder = recorder
        self._revision: int | None = None
        self._turns = len(session.transcript)
        self._observed: dict[str, Any] | None = None
        self._outcome = session.execution_outcome

    @property
    def path(self) -> Any:
        return self.recorder.path

    def input(self, ev: Event) -> None:
        self.recorder.event(ev)

    def observe(self) -> None:
        """Note new robot turns, a changed dialogue state or taught task, a new execution outcome."""
        s = self.session
        if s.revision == self._revision:
            return
        self._revision = s.revision
        for turn in s.transcript[self._turns :]:
            if turn.who == "robot":
                self.recorder.write(note("robot", turn.text, turn.t))
        self._turns = len(s.transcript)
        observed = {
            "state": s.dialogue_state,
            "executing": s.execution is not None,
            "candidate": s.highlighted,
            "params": s.docs.params_json(),
        }
        if observed != self._observed:
            self.recorder.write(note("observed", observed, s.clock))
            self._observed = observed
        outcome = s.execution_outcome
        if outcome is not None and outcome is not self._outcome:
            self.recorder.write(note("executed", outcome, s.clock))
        self._outcome = outcome

    def close(self) -> None:
        """The session ended cleanly: its outcome (the ``studio run`` result without the turns)."""
        s = self.session
        with s.lock:
            self.observe()
            result = s.docs.result_json()
            result.pop("transcript")
            last = note("outcome", result, s.clock)
        self.recorder.close(last)
