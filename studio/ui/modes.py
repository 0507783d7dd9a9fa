"""The studio's two modes: teach-in (the first paper) and joint action (the second).

One browser page, one switch at the top. Each mode keeps its own state while the
other runs: the teach-in session's clock stops (nothing taught is touched) and
the joint-action model pauses, so switching back resumes exactly where it was.
"""

from __future__ import annotations

from collections.abc import Callable, Coroutine
from pathlib import Path
from typing import TYPE_CHECKING, Any

import viser

if TYPE_CHECKING:
    from studio.engine.session import Session
    from studio.formats.recording import Recorder
    from studio.joint.view import JointActionMode
    from studio.ui.app import StudioApp

TEACH_IN = "Teach-in"
JOINT_ACTION = "Joint action"
MODES = (TEACH_IN, JOINT_ACTION)


class ModeSwitch:
    """One button per mode, the active one marked; :meth:`switch` does the work (tests call it too).

    Two buttons rather than a button group: a group draws every option alike, so
    nothing on the page showed which mode was on.
    """

    def __init__(self, server: viser.ViserServer, teach: StudioApp, joint: JointActionMode) -> None:
        self.teach = teach
        self.joint = joint
        self.mode = TEACH_IN
        self.buttons = {
            mode: server.gui.add_button(mode, order=-1000.0 + i) for i, mode in enumerate(MODES)
        }
        for mode, button in self.buttons.items():
            button.on_click(self._clicked(mode))
        self._mark()

    def _clicked(self, mode: str) -> Callable[[viser.GuiEvent], Coroutine[Any, Any, None]]:
        async def callback(event: viser.GuiEvent) -> None:
            self.switch(mode)

        return callback

    def switch(self, mode: str) -> None:
        if mode not in MODES or mode == self.mode:
            return
        if mode == JOINT_ACTION:
            self.teach.pause()
            self.joint.activate()
        else:
            self.joint.deactivate()
            self.teach.resume()
        self.mode = mode
        self._mark()
        self.teach.switched_mode(mode)

    def _mark(self) -> None:
        """The active mode's button in the brand colour with a check; the other one grey."""
        for mode, button in self.buttons.items():
            active = mode == self.mode
            button.color = None if active else "gray"
            button.icon = viser.Icon.CHECK if active else None


def build_studio(
    session: Session,
    server: viser.ViserServer,
    autosave: Path | None = None,
    urdf: Any = None,  # a yourdfpy.URDF (untyped library)
    recorder: Recorder | None = None,
) -> tuple[StudioApp, JointActionMode, ModeSwitch]:
    """The whole studio on ``server``: the teach-in app, the joint-action mode and the switch.

    ``studio serve`` and the browser tests build it the same way, so the tests
    exercise what people get.
    """
    from studio.joint.view import JointActionMode
    from studio.ui.app import StudioApp

    app = StudioApp(session, server, autosave=autosave, urdf=urdf, recorder=recorder)
    joint = JointActionMode(server, session.scene)
    return app, joint, ModeSwitch(server, app, joint)
