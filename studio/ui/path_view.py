"""The previewed plan in the 3D view: a line along the TCP's path and a translucent ghost arm
stepping through it, shown before anything moves ("show me", the Preview button).

Pure drawing: the plan itself is :mod:`studio.execution.preview`'s, read from the session's snapshot.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser
from viser.extras import ViserUrdf

from studio.execution.preview import Preview
from studio.scene import Scene

LINE_COLOR = (0.1, 0.55, 1.0)
GHOST_COLOR = (0.35, 0.65, 1.0, 0.35)
#: Recorded samples the ghost advances per streamer tick (2x the robot's speed at 30 Hz).
STEPS_PER_TICK = 3


class PreviewView:
    """Draws one :class:`Preview` at a time; hides it once the session drops it (Run used it)."""

    def __init__(self, server: viser.ViserServer, scene: Scene, urdf: Any = None) -> None:
        self.server = server
        self.scene = scene
        self._urdf = urdf
        self._shown: Preview | None = None
        self._line: viser.LineSegmentsHandle | None = None
        self._ghost: ViserUrdf | None = None
        self._frame: viser.FrameHandle | None = None
        self._step = 0

    @property
    def line(self) -> viser.LineSegmentsHandle | None:
        """The TCP line while a preview is shown (tests look for it)."""
        return self._line

    def show(self, preview: Preview | None) -> None:
        """Once per streamer tick: draw a new preview, step the ghost, or clear."""
        if preview is not self._shown:
            self._clear()
            if preview is not None and len(preview.tcp) > 1:
                self._draw(preview)
            self._shown = preview
        if self._shown is not None and self._ghost is not None and self._shown.joints:
            joints = self._shown.joints
            self._step = (self._step + STEPS_PER_TICK) % len(joints)
            self._ghost.update_cfg(np.array([*joints[self._step], 0.045]))

    def _draw(self, preview: Preview) -> None:
        pts = np.asarray(preview.tcp, dtype=float)
        segments = np.stack([pts[:-1], pts[1:]], axis=1)
        self._line = self.server.scene.add_line_segments(
            "/preview/tcp", segments, LINE_COLOR, thickness=4.0, thickness_units="screen"
        )
        if self._ghost is None:
            self._ghost = self._add_ghost()
        assert self._frame is not None
        self._frame.visible = True
        self._step = 0

    def _add_ghost(self) -> ViserUrdf:
        if self._urdf is None:
            from studio.ur10.model import load_yourdfpy

            self._urdf = load_yourdfpy()
        base = self.scene.robot_base
        self._frame = self.server.scene.add_frame(
            "/preview/ghost", show_axes=False, position=base.position, wxyz=base.wxyz
        )
        return ViserUrdf(
            self.server,
            self._urdf,
            root_node_name="/preview/ghost",
            mesh_color_override=GHOST_COLOR,
        )

    def _clear(self) -> None:
        if self._line is not None:
            self._line.remove()
            self._line = None
        if self._frame is not None:
            self._frame.visible = False
