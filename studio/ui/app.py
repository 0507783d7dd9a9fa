"""``StudioApp``: the browser studio wired to one :class:`studio.engine.session.Session`.

Data flows one way. Browser events (typing, clicks, Yes/No, drags, uploads) are
*forwarded* into an ordered input queue; one worker thread feeds them to the
session under its lock, so inputs from several browsers arrive in the order they
happened. Two more threads run time: the *clock* advances the session at 60 Hz,
paced to the wall clock, and the *streamer* takes a snapshot of the session and
pushes to the browsers only what changed (robot joints, twin poses, panels,
notifications, ghosts) and autosaves the taught task after every change.

No callback here decides anything about the dialogue or the task: that is the
session's job.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Coroutine
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

from studio.execution.preview import Preview
from studio.formats.recording import Recorder
from studio.formats.script import Event
from studio.pose import Pose
from studio.robot import RobotState
from studio.ui.autosaving import Autosave
from studio.ui.files import FileTransfers
from studio.ui.gizmo import GuidedArmGizmo
from studio.ui.inputs import InputQueue
from studio.ui.panels import PanelModel, Panels, panel_model
from studio.ui.path_view import PreviewView
from studio.ui.pointing_beam import PointingBeam, ray_target
from studio.ui.recorder import SessionRecorder
from studio.ui.talk import SpokenTurns
from studio.ui.view import CellView

if TYPE_CHECKING:
    from studio.engine.session import Session

log = logging.getLogger(__name__)

CLOCK_HZ = 60.0
STREAM_HZ = 40.0
#: A stalled loop (a busy machine) never makes the simulation jump more than this.
MAX_STEP_S = 0.1
#: While only the progress changes (an execution), the panels refresh at most this often.
PANEL_HZ = 5.0
#: Twins move only under physics; read all their poses this often, or every tick while one is held.
TWIN_POLL_HZ = 10.0


@dataclass
class Snapshot:
    """Everything the browsers show, read from the session in one go under its lock."""

    revision: int
    robot: RobotState
    twins: dict[str, Pose] | None
    highlighted: str | None
    taught: dict[str, Pose] | None = None
    panels: PanelModel | None = None
    preview: Preview | None = None
    new_robot_turns: list[str] = field(default_factory=list)


@dataclass
class StreamStats:
    """Counters for the bench: how often poses were actually pushed."""

    ticks: int = 0
    robot_updates: int = 0
    twin_updates: int = 0
    panel_updates: int = 0
    update_times: deque[float] = field(default_factory=lambda: deque(maxlen=4096))


class StudioApp:
    """The studio: 3D view, pointing beam, gizmo and panels over one session."""

    def __init__(
        self,
        session: Session,
        server: viser.ViserServer,
        autosave: Path | None = None,
        urdf: Any = None,  # a yourdfpy.URDF (untyped library)
        recorder: Recorder | None = None,
    ) -> None:
        self.session = session
        #: every input and what the session did, as a teachin-recording/1 file
        self.recording = SessionRecorder(session, recorder) if recorder else None
        self.server = server
        scene = session.scene
        with session.lock:
            robot = session.robot_state()
            self._twins = session.twin_poses()
        self.view = CellView(server, scene, urdf)
        self.beam = PointingBeam(server, scene)
        self.panels = Panels(server, f"Teach-in Studio · {scene.name}")
        self.gizmo = GuidedArmGizmo(server, robot.tcp, self.guide)
        self.preview_view = PreviewView(server, scene, urdf)
        self.autosave = Autosave(autosave, session, self._autosave_problem) if autosave else None
        #: set by the input worker: the streamer publishes at once instead of at its next tick,
        #: so a reply reaches the browsers up to one stream period sooner
        self._wake = threading.Event()
        self.inputs = InputQueue(session.lock, on_done=self._wake.set)
        self.talk = SpokenTurns(session, self.inputs.put, self._apply, self._show_heard)
        self.files = FileTransfers(
            session, server, self.panels, self.inputs.put, self._apply, self.recording
        )
        self.stats = StreamStats()
        self._published_revision: int | None = None
        self._panels_at = 0.0
        self._twins_at = 0.0
        self._notified_turns = len(session.transcript)
        self._stop = threading.Event()
        self._paused = threading.Event()
        self._last_clock = time.monotonic()
        self._threads: list[threading.Thread] = []
        self._wire()
        self.panels.show_recording(None if self.recording is None else str(self.recording.path))
        self.publish()

    # ----- wiring: callbacks only forward -----------------------------------
    def _wire(self) -> None:
        p = self.panels
        forward = self._forward
        p.send.on_click(forward(lambda e: self.send_command()))
        p.command_form.on_submit(forward(lambda e: self.send_command()))
        p.yes.on_click(forward(lambda e: self.submit("confirm", True)))
        p.no.on_click(forward(lambda e: self.submit("confirm", False)))
        p.run.on_click(forward(lambda e: self.submit("press", "run")))
        p.preview.on_click(forward(lambda e: self.submit("press", "preview")))
        p.stop.on_click(forward(lambda e: self.submit("press", "stop")))
        p.reset.on_click(forward(lambda e: self.submit("press", "reset")))
        p.reset_scene.on_click(forward(lambda e: self.submit("press", "reset_scene")))
        p.download_recording.on_click(forward(lambda e: self.files.download_recording(e.client)))
        p.labels_form.on_submit(forward(lambda e: self.submit_labels()))
        p.save_labels.on_click(forward(lambda e: self.submit_labels()))
        p.teach_pose.on_click(forward(lambda e: self.teach_pose(e.target.value)))
        p.export_task.on_click(forward(lambda e: self.files.download(e.client, "task")))
        p.export_chart.on_click(forward(lambda e: self.files.download(e.client, "statechart")))
        p.export_urscript.on_click(forward(lambda e: self.files.download(e.client, "urscript")))
        p.import_task.on_upload(
            forward(lambda e: self.files.import_file(e.client, e.target.value.content))
        )
        p.talk_upload.on_upload(forward(lambda e: self.talk.audio(e.target.value.content)))
        # viser 1.1 types scene.on_click for plain callbacks only, though it awaits coroutine
        # functions on its event loop (which keeps clicks in order).
        self.server.scene.on_click()(self._on_scene_click)  # type: ignore[arg-type]

    @staticmethod
    def _forward(action: Callable[[Any], object]) -> Callable[[Any], Coroutine[Any, Any, None]]:
        """An ``async`` callback: viser runs those in order on its event loop (plain ones in a pool)."""

        async def callback(event: Any) -> None:
            action(event)

        return callback

    async def _on_scene_click(self, event: viser.SceneClickEvent) -> None:
        self.point_ray(event.ray_origin, event.ray_direction)

    # ----- inputs -------------------------------------------------------------
    def send_command(self) -> None:
        """The Command box's text goes to the session; the box is cleared for the next one."""
        text = self.panels.command.value
        if not text.strip():
            return
        # viser 1.1 puts a helper between the getter and setter of _GuiInputHandle.value,
        # so mypy sees a read-only property; the setter exists.
        self.panels.command.value = ""  # type: ignore[misc]
        self.submit("say", text)

    def _show_heard(self, text: str) -> None:
        """The words of a spoken turn in the Command box, to be corrected by typing."""
        self.panels.command.value = text  # type: ignore[misc]  # (see send_command)

    def teach_pose(self, label: str) -> None:
        self.submit("teach_pose", label)

    def switched_mode(self, mode: str) -> None:
        """The page switched mode: nothing for the session, a line for the recording."""
        self.submit("mode", mode)

    def submit_labels(self) -> None:
        """The participant and condition typed in the Study panel go into the recording."""
        labels = self.panels.labels()
        if labels:
            self.submit("label", labels)
            self.panels.say_study("Labels recorded: {}", labels)

    def submit(self, kind: str, value: Any, hit: str | None = None) -> None:
        """An input for the session, queued; the worker stamps it with the session clock."""
        ev = Event(0, kind, value, None, hit)
        self.inputs.put(lambda: self._apply(ev))

    def _apply(self, ev: Event) -> str | None:
        """The input boundary (input worker, under the lock): record the event, then play it."""
        stamped = ev.at(self.session.clock)
        if self.recording is not None:
            self.recording.input(stamped)
        failed = self.session.apply(stamped)
        if self.recording is not None:
            self.recording.observe()
        return failed

    def point_ray(self, origin: Any, direction: Any) -> np.ndarray | None:
        """Show the beam where the ray hits and give the session the ray (it resolves the target)."""
        o, d = np.asarray(origin, float), np.asarray(direction, float)
        hit, twin = ray_target(o, d, self.session.scene, self._twins)
        if hit is not None:
            self.beam.show(hit)
        self.submit("point", {"origin": o.tolist(), "direction": d.tolist()}, twin)
        return hit

    def guide(self, pose: Pose, phase: str) -> None:
        """The gizmo moved: the session runs the IK (the arm follows or says it cannot)."""
        if phase == "start":
            return
        self.submit("guide", pose)

    def _autosave_problem(self, message: str) -> None:
        """Said once per failure, on stderr and to every browser."""
        log.warning(message)
        self.files.tell(None, "Autosave", message, "red")

    # ----- output -------------------------------------------------------------
    def snapshot(self) -> Snapshot:
        """Read the session once, under its lock; panels and ghosts only when it changed."""
        s = self.session
        with s.lock:
            robot = s.robot_state()
            snap = Snapshot(s.revision, robot, self._poll_twins(robot), s.highlighted)
            snap.preview = s.plan_preview
            if self._panels_due(snap.revision, len(s.transcript)):
                snap.taught = s.docs.taught_poses()
                snap.panels = panel_model(s)
                turns = s.transcript[self._notified_turns :]
                snap.new_robot_turns = [t.text for t in turns if t.who == "robot"]
                self._notified_turns = len(s.transcript)
                if self.autosave is not None:
                    self.autosave.maybe_save(s)
            elif self.autosave is not None and self.autosave.pending:
                self.autosave.maybe_save(s)
        return snap

    def _poll_twins(self, robot: RobotState) -> dict[str, Pose] | None:
        """Twin poses when due: reading every one each tick costs more than streaming the arm."""
        now = time.monotonic()
        if robot.held is None and now - self._twins_at < 1.0 / TWIN_POLL_HZ:
            return None
        self._twins_at = now
        return self.session.twin_poses()

    def _panels_due(self, revision: int, turns: int) -> bool:
        """Changed, and either someone spoke (show it now) or the last refresh is old enough."""
        if revision == self._published_revision:
            return False
        return turns != self._notified_turns or time.monotonic() - self._panels_at >= 1.0 / PANEL_HZ

    def publish(self) -> Snapshot | None:
        """One streamer tick: push what changed since the last one to every browser."""
        if self._paused.is_set():
            return None
        snap = self.snapshot()
        st = self.stats
        st.ticks += 1
        if self.view.show_robot(snap.robot):
            st.robot_updates += 1
            st.update_times.append(time.monotonic())
        if snap.twins is not None:
            self._twins = snap.twins
            st.twin_updates += self.view.show_twins(snap.twins)
        self.gizmo.follow(snap.robot.tcp)
        self.preview_view.show(snap.preview)
        self.view.highlight(snap.highlighted)
        self.beam.tick()
        if snap.panels is not None:
            self._show_changes(snap)
        return snap

    def _show_changes(self, snap: Snapshot) -> None:
        assert snap.panels is not None
        self.panels.show(snap.panels)
        self.view.show_taught(snap.taught or {})
        self.stats.panel_updates += 1
        for text in snap.new_robot_turns:
            self.files.tell(None, "Robot", text, "blue")
        self._published_revision = snap.revision
        self._panels_at = time.monotonic()

    # ----- threads ------------------------------------------------------------
    def start(self) -> None:
        """Start the clock and the streamer (the input worker runs from construction)."""
        self._threads = [
            threading.Thread(
                target=self._loop,
                args=(CLOCK_HZ, self._tick_clock),
                name="studio-clock",
                daemon=True,
            ),
            threading.Thread(
                target=self._loop,
                args=(STREAM_HZ, self.publish, self._wake),
                name="studio-stream",
                daemon=True,
            ),
        ]
        self._last_clock = time.monotonic()
        for t in self._threads:
            t.start()

    def pause(self) -> None:
        """Another mode takes the screen: hide the cell, stop the session's clock (state kept)."""
        self._paused.set()
        self.view.set_visible(False)
        self.gizmo.handle.visible = False
        self.beam.clear()
        self.panels.set_visible(False)

    def resume(self) -> None:
        """Back to teach-in: show everything and let the session's time run again."""
        self.view.set_visible(True)
        self.gizmo.handle.visible = True
        self.panels.set_visible(True)
        self._last_clock = time.monotonic()  # the paused time does not count
        self._paused.clear()

    @property
    def paused(self) -> bool:
        return self._paused.is_set()

    def _tick_clock(self) -> None:
        now = time.monotonic()
        dt = min(MAX_STEP_S, now - self._last_clock)
        self._last_clock = now
        if self._paused.is_set():
            return
        if dt > 0:
            with self.session.lock:
                self.session.advance(dt)
                if self.recording is not None:
                    self.recording.observe()

    def _loop(
        self, hz: float, tick: Callable[[], Any], wake: threading.Event | None = None
    ) -> None:
        period = 1.0 / hz
        next_at = time.monotonic()
        while not self._stop.is_set():
            try:
                tick()
            except Exception:  # noqa: BLE001 - keep the studio alive; the log says what broke
                log.error("%s failed:\n%s", threading.current_thread().name, traceback.format_exc())
            next_at += period
            delay = next_at - time.monotonic()
            if delay < 0:
                next_at = time.monotonic()  # fell behind: skip, never build a backlog
            if wake is None:
                self._stop.wait(max(0.0, delay))
            elif wake.wait(max(0.0, delay)):
                wake.clear()

    def settle(self) -> Snapshot | None:
        """Let queued inputs reach the session, then publish (tests drive the app this way).

        Callbacks are coroutines scheduled on viser's event loop, so first wait for
        the loop to run everything scheduled before this call.
        """
        asyncio.run_coroutine_threadsafe(asyncio.sleep(0), self.server.get_event_loop()).result(
            timeout=5
        )
        self.inputs.join()
        return self.publish()

    def close(self) -> None:
        self._stop.set()
        for t in self._threads:
            t.join(timeout=2.0)
        self.inputs.join()
        self.inputs.close()
        self.talk.close()
        if self.recording is not None:
            self.recording.close()
