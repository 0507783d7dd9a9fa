"""The Files panel's transfers: export downloads, the recording's download, and task import.

Each export is read from the session under its lock and sent to the browser that asked;
a program a real arm must not run is refused, saying why. An import is one input of the
ordered queue, validated by the session: a bad file changes nothing and says why.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import TYPE_CHECKING, Literal

import viser

from studio.formats.script import Event
from studio.ui.panels import Panels
from studio.ui.recorder import SessionRecorder

if TYPE_CHECKING:
    from studio.engine.session import Session

#: The file each export downloads as, after the scene's name.
EXPORT_NAMES = {"task": "task.json", "statechart": "statechart.json", "urscript": "task.script"}
NOTIFY_SECONDS = 6.0
NotifyColor = Literal["red", "yellow", "blue"]


class FileTransfers:
    """What the Files and Study panels' buttons send and receive, for one studio."""

    def __init__(
        self,
        session: Session,
        server: viser.ViserServer,
        panels: Panels,
        put: Callable[[Callable[[], object]], None],
        apply: Callable[[Event], str | None],
        recording: SessionRecorder | None,
    ) -> None:
        self.session, self.server, self.panels = session, server, panels
        #: queues an input for the session (the studio's ordered input queue)
        self.put = put
        self.apply, self.recording = apply, recording

    def download(self, client: viser.ClientHandle | None, kind: str) -> bytes | None:
        """Export the taught task, its state chart or its URScript program as a file download
        in the browser that asked; a program a real arm must not run is refused, saying why."""
        from studio.urscript.segments import ProgramError

        try:
            data = self.export_bytes(kind)
        except ProgramError as exc:
            self.panels.say_files("**URScript not exported**: {}", exc)
            self.tell(client, "URScript not exported", str(exc), "red")
            return None
        if data is None:
            self.tell(
                client,
                "Nothing to export yet",
                "Teach an object and a destination first.",
                "yellow",
            )
            return None
        name = f"{self.session.scene.name}-{EXPORT_NAMES[kind]}"
        if client is not None:
            client.send_file_download(name, data, save_immediately=True)
        self.panels.say_files("Exported *{}* ({} bytes).", name, len(data))
        return data

    def download_recording(self, client: viser.ClientHandle | None) -> bytes | None:
        """The recording so far (every line handed to the writer is flushed first)."""
        if self.recording is None:
            self.tell(
                client, "Not recording", "This studio was started with --no-record.", "yellow"
            )
            return None
        self.recording.recorder.flush()
        path = self.recording.path
        data = path.read_bytes()
        if client is not None:
            client.send_file_download(path.name, data, save_immediately=True)
        self.panels.say_study("Downloaded *{}* ({} bytes).", path.name, len(data))
        return data

    def export_bytes(self, kind: str) -> bytes | None:
        if kind == "urscript":
            return self._urscript_bytes()
        with self.session.lock:
            doc = (
                self.session.docs.export_task_json()
                if kind == "task"
                else self.session.docs.export_statechart_json()
            )
        return None if doc is None else (json.dumps(doc, indent=2) + "\n").encode()

    def _urscript_bytes(self) -> bytes | None:
        """The taught task as a URScript program (the defaults of ``studio export``)."""
        from studio import __version__
        from studio.urscript.emit import ExportOptions
        from studio.urscript.export import export_urscript

        with self.session.lock:
            task = self.session.docs.taught_task()
        if task is None:
            return None
        scene = self.session.scene
        text = export_urscript(
            task,
            scene,
            ExportOptions(),
            f"{scene.name}-task.json",
            __version__,
            ideal_cell=self.session.ghost_cell,
        )
        return text.encode()

    def import_file(self, client: viser.ClientHandle | None, content: bytes) -> None:
        """An uploaded task file, validated by the session; a bad one changes nothing and says why."""
        self.put(lambda: self._import(client, content))

    def _import(self, client: viser.ClientHandle | None, content: bytes) -> None:
        text = content.decode("utf-8", errors="replace")
        failed = self.apply(Event(0, "import", text, None))
        if failed is not None:
            self.panels.say_files("**Import failed**, nothing changed: {}", failed)
            self.tell(client, "Import failed", failed, "red")
            return
        self.panels.say_files("Task imported.")

    def tell(
        self, client: viser.ClientHandle | None, title: str, body: str, color: NotifyColor
    ) -> None:
        targets = [client] if client is not None else list(self.server.get_clients().values())
        for c in targets:
            c.add_notification(title, body, auto_close_seconds=NOTIFY_SECONDS, color=color)
