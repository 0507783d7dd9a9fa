"""Recording sessions for the tests: a real StudioApp (no browser) with a real recorder.

Each scripted session drives the app's handles as a person would (the same
callbacks a browser fires), advances the session clock by hand, and closes the
app so the recording gets its outcome line. ``comparable`` strips what differs
between two runs of the same task (wall-clock times), so a replay can be
compared with the recording's outcome.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import viser
from cells import new_session

from studio import __version__
from studio.formats.recording import Recorder, header
from studio.pose import DOWN_WXYZ, Pose
from studio.scene import Scene
from studio.ui.app import StudioApp
from studio.ui.view import camera_start

SENTENCE = "robot, could you pick this and place it inside the box"


class RecordedStudio:
    """An app on a kinematic session recording into ``folder``; call the verbs, then close()."""

    def __init__(
        self,
        scene: Scene,
        folder: Path,
        urdf: Any,
        participant: str,
        condition: str,
        backend: str = "kinematic",
        jitter: bool = False,
        resume: Path | None = None,
    ) -> None:
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
        self.session = new_session(scene, backend)
        if resume is not None:  # as studio serve --autosave FILE does
            self.session.load_autosave(resume)
        #: clock ticks of uneven length, as the studio's wall-paced clock thread makes them
        self._ticks = np.random.default_rng(7) if jitter else None
        first = header(
            scene.name,
            scene.content_hash,
            str(scene.path),
            __version__,
            backend,
            participant,
            condition,
        )
        if resume is not None:
            first["recording"]["resumed"] = self.session.docs.autosaved().to_json(scene)
        self.app = StudioApp(self.session, self.server, urdf=urdf, recorder=Recorder(folder, first))
        assert self.app.recording is not None
        self.path = self.app.recording.path
        #: what the person did, counted by the driver itself (the report must find the same)
        self.did: Counter[str] = Counter()
        self.first_input_t: float | None = None
        self.execute_t: float | None = None
        self._asked: str | None = None

    def _did(self, *what: str) -> None:
        """Count an input (before it is played) and what the session made of it (after)."""
        if self.first_input_t is None:
            self.first_input_t = self.session.clock
        self.did.update(what)

    def _watch(self) -> None:
        s = self.session
        if s.dialogue_state == "Execute" and self.execute_t is None:
            self.execute_t = s.clock
        asked = s.highlighted if s.dialogue_state == "Confirm" else None
        if asked is not None and asked != self._asked:
            self.did["confirm_questions"] += 1
        self._asked = asked

    def wait(self, seconds: float) -> None:
        """Time passes as the studio's clock thread would let it (60 Hz ticks, observed)."""
        end = self.session.clock + seconds
        while self.session.clock < end - 1e-9:
            dt = 1 / 60 if self._ticks is None else float(self._ticks.uniform(0.008, 0.03))
            with self.session.lock:
                self.session.advance(min(dt, end - self.session.clock))
                self.app.recording.observe()
            self._watch()

    def say(self, text: str, *kinds: str) -> None:
        self._did("typed", "turns", *kinds)
        self.app.panels.command.value = text
        self.app.panels.send.value = True
        self.app.settle()
        self._watch()

    def point(self, twin_id: str) -> None:
        eye, _ = camera_start(self.session.scene)
        target = np.asarray(self.session.scene.twin(twin_id).position)
        self._did("pointing")
        self.app.point_ray(eye, target - np.asarray(eye))
        self.app.settle()
        self._watch()

    def answer(self, yes: bool) -> None:
        self._did("buttons", "turns", *(() if yes else ("rejections",)))
        (self.app.panels.yes if yes else self.app.panels.no).value = True
        self.app.settle()
        self._watch()

    def yes_until_execute(self, limit: int = 4) -> int:
        n = 0
        while self.session.dialogue_state == "Confirm" and n < limit:
            self.wait(1.0)
            self.answer(True)
            n += 1
        return n

    def guide(self, position: tuple[float, float, float]) -> None:
        """One drag of the gizmo (two guide events in one stroke)."""
        self._did("guiding")
        self.app.guide(Pose(position, DOWN_WXYZ), "update")
        self.app.guide(Pose(position, DOWN_WXYZ), "end")
        self.app.settle()
        self._watch()

    def teach_pose(self, label: str) -> None:
        self._did("buttons")
        self.app.panels.teach_pose.value = label
        self.app.settle()
        self._watch()

    def run(self, until_done: bool = True) -> None:
        self._did("buttons")
        self.app.panels.run.value = True
        self.app.settle()
        for _ in range(60):
            if not until_done or self.session.execution_outcome is not None:
                break
            self.wait(1.0)

    def close(self) -> Path:
        self.app.close()
        self.server.stop()
        self.session.cell.close()
        return self.path


def comparable(task: dict[str, Any] | None) -> Any:
    """A task document without wall-clock times (they differ between a run and its replay)."""
    if isinstance(task, dict):
        return {k: comparable(v) for k, v in task.items() if k not in ("time", "created")}
    if isinstance(task, list):
        return [comparable(v) for v in task]
    if isinstance(task, float):
        return round(task, 4)
    return task


# ----- the scripted study sessions: (name, participant, condition, script) ------------------


def typed_only(r: RecordedStudio) -> None:
    r.wait(2.0)
    r.say("pick the red cube and put it in the box")
    r.yes_until_execute()
    r.wait(1.5)
    r.say("go")
    r.wait(30.0)


def point_and_say(r: RecordedStudio) -> None:
    r.wait(1.0)
    r.say(SENTENCE)
    r.point("red_cube")
    r.yes_until_execute()
    r.wait(1.0)
    r.run()


def rejection_first(r: RecordedStudio) -> None:
    r.wait(1.0)
    r.say("pick the cube")
    r.wait(1.0)
    r.answer(False)
    r.yes_until_execute()
    r.say("put it in the box")
    r.yes_until_execute()
    r.run()


def nonsense_then_typed(r: RecordedStudio) -> None:
    r.say("flibber the wobble", "errors_not_understood")
    r.wait(2.0)
    r.say("pick the blue cube and put it in the box")
    r.yes_until_execute()
    r.run()


def guided_pregrasp(r: RecordedStudio) -> None:
    r.say("pick the red cube and put it in the box")
    r.yes_until_execute()
    r.guide((0.55, -0.18, 0.25))
    r.wait(1.0)
    r.teach_pose("pregrasp")
    r.wait(1.0)
    r.run()


SCRIPTS = {
    "typed_only": typed_only,
    "point_and_say": point_and_say,
    "rejection_first": rejection_first,
    "nonsense_then_typed": nonsense_then_typed,
    "guided_pregrasp": guided_pregrasp,
}
