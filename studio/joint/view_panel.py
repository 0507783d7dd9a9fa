"""The joint-action mode's GUI folder: status, counters, reset, and the live uPlot charts.

It only displays what it is given; the one button hands its click to a callable the
mode supplies, so no decision is taken in a UI callback.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import viser
import viser.uplot as uplot

from studio.joint.task import JointState
from studio.joint.view_cell import PlotHistory
from studio.markup import text as shown

TITLE_SUFFIX = "behavioral dynamics"
_COUNTS = """\
| | robot | person |
|---|---:|---:|
| pick-ups | {robot_pickups} | {coactor_pickups} |
| passes | {robot_passes} | {coactor_passes} |

**Cycles:** {cycles}"""


def _chart(
    server: viser.ViserServer,
    title: str,
    labels: tuple[str, str],
    colors: tuple[str, str],
    y_range: tuple[float, float] | None = None,
) -> viser.GuiUplotHandle:
    empty = tuple(np.zeros(2) for _ in range(3))
    series = (
        uplot.Series(label="t (s)"),
        *(
            uplot.Series(label=lab, stroke=col, width=2)
            for lab, col in zip(labels, colors, strict=True)
        ),
    )
    y_scale = uplot.Scale(auto=True) if y_range is None else uplot.Scale(range=y_range)
    scales = {"x": uplot.Scale(time=False, auto=True), "y": y_scale}
    return server.gui.add_uplot(
        empty, series, title=title, scales=scales, aspect=1.6, legend=uplot.Legend(show=True)
    )


class JointPanel:
    """A GUI folder (``label``) built where the caller's GUI context is (a tab, say)."""

    def __init__(
        self, server: viser.ViserServer, on_reset: Callable[[], None], label: str = "Joint action"
    ) -> None:
        #: the page's title while this mode is on (the teach-in title is hidden then)
        self.title = server.gui.add_markdown(f"## {shown(label)} · {TITLE_SUFFIX}")
        self.folder = server.gui.add_folder(label)
        with self.folder:
            self.status = server.gui.add_markdown("")
            self.counts = server.gui.add_markdown("")
            self.reset_button = server.gui.add_button("Reset the task")
            self.selection_plot = _chart(
                server,
                "Action selection (robot)",
                ("x1 pick up", "x2 place myself"),
                ("#2a9d4b", "#d2322a"),
            )  # auto-scaled: a strong affordance drives x past any fixed range (|x| ~ |alpha|^(1/3))
            self.heading_plot = _chart(
                server,
                "Heading (robot, rad; 0 = towards you)",
                ("phi", "theta_g"),
                ("#1f5fbf", "#999999"),
            )
        self.reset_button.on_click(lambda _event: on_reset())
        self._shown: dict[str, str] = {}

    @property
    def visible(self) -> bool:
        return self.folder.visible

    @visible.setter
    def visible(self, value: bool) -> None:
        self.title.visible = value
        self.folder.visible = value

    def show(
        self, state: JointState, counts: dict[str, int], history: PlotHistory, reach_note: str
    ) -> None:
        """Refresh texts (only when they changed: each change is a websocket message) and plots."""
        self._set_text(self.status, _status_text(state, reach_note))
        self._set_text(self.counts, _COUNTS.format(**counts))
        t, x1, x2, phi, theta = history.columns()
        self.selection_plot.data = (t, x1, x2)
        self.heading_plot.data = (t, phi, theta)

    def _set_text(self, handle: viser.GuiMarkdownHandle, text: str) -> None:
        key = str(id(handle))
        if self._shown.get(key) != text:
            handle.content = text
            self._shown[key] = text


def _status_text(state: JointState, reach_note: str) -> str:
    holder = {"robot": "the robot", "coactor": "you", None: "nobody"}[state.holder]
    line = f"t = {state.time:5.1f} s · phase **{shown(state.phase)}** · held by {holder}"
    hint = "Drag the hand (the skin-coloured ball) over the table: grab the green disc, "
    hint += "bring it to the red one, or leave it on the grey spot in the middle to pass it."
    return "\n\n".join(part for part in (line, shown(reach_note), shown(hint)) if part)
