"""docs/ui.md names every control the page has (each button, box and group, in backticks)."""

from __future__ import annotations

import viser

from studio.paths import ROOT
from studio.ui.modes import MODES
from studio.ui.panels import Panels

UI_DOC = (ROOT / "docs" / "ui.md").read_text(encoding="utf-8")


def test_every_control_is_in_docs_ui():
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        panels = Panels(server, "Teach-in Studio")
        labels = {
            handle.label
            for handle in vars(panels).values()
            if isinstance(getattr(handle, "label", None), str) and handle.label
        }
    finally:
        server.stop()
    assert {"Preview", "Export URScript", "Reset scene", "Start over"} <= labels
    missing = sorted(
        label  # a control in backticks, a folder as a row of the table of what is on the page
        for label in labels | set(MODES)
        if f"`{label}`" not in UI_DOC and f"| {label} |" not in UI_DOC
    )
    assert not missing, f"docs/ui.md does not name {missing}"
