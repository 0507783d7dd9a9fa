"""Script and recording events as engine calls: what ``studio run`` and a replay feed a session.

A line of a script (``{"say": ...}``, ``{"point": ...}``, ``{"press": "run"}``, ...) is
the same call the browser's input makes; this is the one place that maps one to the other.
"""

from __future__ import annotations

from typing import Any, Protocol

from studio.formats.script import Event
from studio.formats.taskfile import TaskFileError
from studio.pose import Pose
from studio.speech.heard import Heard, heard_from_json


class Driven(Protocol):
    """What a script drives: the engine's inputs (:class:`studio.engine.session.Session`)."""

    def import_task_text(self, text: str) -> None: ...
    def guide(self, pose: Pose) -> str | None: ...
    def say(self, text: Any, modality: str = "typed") -> None: ...
    def hear(self, heard: Heard) -> None: ...
    def point(self, target: Any) -> None: ...
    def confirm(self, yes: bool) -> None: ...
    def advance(self, seconds: float) -> None: ...
    def teach_current_pose(self, label: str) -> None: ...
    def run_task(self) -> None: ...
    def stop(self) -> None: ...
    def reset(self) -> None: ...
    def reset_scene(self) -> None: ...
    def show_plan(self) -> None: ...


def apply(session: Driven, ev: Event) -> str | None:
    """One script (or recording) event: the same call the browser's input makes.

    Returns why it changed nothing, for the inputs that can fail that way (a
    task file that does not load, a pose out of reach). ``mode`` and ``label``
    lines only annotate a recording (the page switched mode, a participant
    label was typed): they change nothing here.
    """
    kind, v = ev.kind, ev.value
    if kind == "import":
        try:
            session.import_task_text(v)
        except TaskFileError as exc:
            return str(exc)
    elif kind == "guide":
        return session.guide(v)
    elif kind == "say":
        session.say(v)
    elif kind == "speak":
        try:
            session.hear(heard_from_json(ev.heard))
        except ValueError as exc:
            return f"{v}: {exc}"
    elif kind == "point":
        session.point(v)
    elif kind == "confirm":
        session.confirm(v)
    elif kind == "wait":
        session.advance(float(v))
    elif kind == "teach_pose":
        session.teach_current_pose(v)
    elif kind == "press":
        {
            "run": session.run_task,
            "stop": session.stop,
            "reset": session.reset,
            "reset_scene": session.reset_scene,
            "preview": session.show_plan,
        }[v]()
    return None
