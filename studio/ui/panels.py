"""The studio's control panels: Teach (command, dialogue, Confirm, guiding), Task, Files.

Two halves, kept apart on purpose:

- :func:`panel_model` reads a session (under its lock) into a :class:`PanelModel`
  of plain strings and numbers: all formatting, testable without a server;
- :class:`Panels` owns the viser handles and shows a model, sending a handle
  update only when its text changed.

The panels hold no dialogue logic: their buttons are wired by
:class:`studio.ui.app.StudioApp` to calls into the session.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import viser
from viser.theme import TitlebarConfig

from studio.formats.recording import MAX_LABEL
from studio.markup import text as shown
from studio.ui import page_script, talk

if TYPE_CHECKING:
    from studio.engine.session import Session
    from studio.scene import Scene

LOG_TURNS = 8
TEACH_POSE_LABELS = ("pregrasp", "grasp", "postgrasp", "destination")
PARAM_ROWS = (
    ("object", "O"), ("pregrasp", "Pre"), ("grasp", "G"), ("force", "F"),
    ("postgrasp", "Post"), ("destination", "D"), ("release", "R"),
)  # fmt: skip
BRAND_RGB = (214, 60, 100)


@dataclass(frozen=True)
class PanelModel:
    """What the panels show, as text: built from the session, shown by :class:`Panels`."""

    status: str
    log: str
    confirm_visible: bool
    confirm: str
    task: str
    model: str
    progress: float | None
    has_task: bool


def panel_model(session: Session) -> PanelModel:
    """Read everything the panels show from the session (call it holding ``session.lock``)."""
    state = session.dialogue_state
    progress = session.progress
    return PanelModel(
        status=status_markdown(state, session.prompt, session.execution_outcome),
        log=log_markdown(session.transcript),
        confirm_visible=state == "Confirm" or session.asking_heard,
        # "Did you say ...?" is about the words: no candidates under it
        confirm=confirm_markdown(
            session.prompt, [] if session.asking_heard else session.choices, session.scene
        ),
        task=task_markdown(
            session.docs.values_json(),
            session.docs.provenance_json(),
            session.docs.params_json(),
            session.docs.model_state_json()["awaiting"],
        )
        + program_markdown(session.docs.program_lines()),
        model=model_markdown(session.docs.model_state_json(), state),
        progress=progress,
        has_task=session.docs.export_task_json() is not None,
    )


def status_markdown(state: str, prompt: str, outcome: dict | None) -> str:
    """The dialogue state and the robot's prompt, the state said once ("Done · the red cube
    is in the box.", not "Done · Done: ...")."""
    line = f"**{shown(state)}** · {shown(prompt.removeprefix(f'{state}: '))}"
    if outcome and state in ("Done", "Request"):
        status, message = shown(outcome.get("status", "?")), shown(outcome.get("message", ""))
        line += f"\n\nLast run: *{status}* {message}"
    return line


def log_markdown(transcript: list) -> str:
    """The last turns, newest last, person and robot told apart."""
    if not transcript:
        return "*No turns yet. Type a command, or point at something in the scene.*"
    lines = []
    for turn in transcript[-LOG_TURNS:]:
        who = "**You**" if turn.who == "user" else "**Robot**"
        lines.append(f"{who}: {shown(turn.text)}")
    return "  \n".join(lines)


def confirm_markdown(prompt: str, choices: list[str], scene: Scene | None) -> str:
    if not choices:
        return f"**{shown(prompt)}**"
    names = [_twin_label(scene, c) for c in choices]
    ranked = "\n".join(
        f"{i}. {n}{'  ← this one?' if i == 1 else ''}" for i, n in enumerate(names, 1)
    )
    return f"**{shown(prompt)}**\n\nCandidates, best first:\n\n{ranked}"


def program_markdown(lines: list[str]) -> str:
    """A program of several moves, in order, under the task being taught (nothing for one task)."""
    if not lines:
        return ""
    steps = "\n".join(f"{n}. {shown(line)}" for n, line in enumerate(lines, 1))
    return f"\n\n**Program** ({len(lines)} steps)\n\n{steps}"


def task_markdown(
    values: dict[str, Any],
    provenance: dict[str, Any],
    taught: dict[str, Any] | None = None,
    awaiting: list[str] | tuple[str, ...] = (),
) -> str:
    """The seven parameters of the paper: the value the task would use, and who taught it
    (``default`` for a value derived from the object's descriptor, nobody having taught it).
    An Object or Destination said but not yet confirmed (``awaiting``) is not taught yet: it
    reads "to confirm", not the modality and time of the input it rode along with."""
    taught = values if taught is None else taught
    rows = ["| | parameter | value | taught by |", "|---|---|---|---|"]
    for name, symbol in PARAM_ROWS:
        value = values.get(name)
        modality = (provenance.get(name) or {}).get("modality", "")
        if name in awaiting:
            modality = "to confirm"
        elif value is not None and not modality:
            modality = "default" if taught.get(name) is None or name not in provenance else ""
        rows.append(f"| {symbol} | {name} | {_short(value)} | {modality or '—'} |")
    return "\n".join(rows)


def model_markdown(model_state: dict[str, Any], dialogue_state: str) -> str:
    memory = shown(", ".join(str(m) for m in model_state.get("memory") or [])) or "∅"
    awaiting = shown(", ".join(str(m) for m in model_state.get("awaiting") or []))
    return (
        f"S_a (arm): **{shown(model_state.get('arm', '?'))}** · "
        f"S_g (gripper): **{shown(model_state.get('gripper', '?'))}**  \n"
        f"S_m (memory): {memory}{f' · to confirm: {awaiting}' if awaiting else ''}  \n"
        f"Dialogue: **{shown(dialogue_state)}** · phase {shown(model_state.get('phase', '?'))}"
    )


def _short(value: Any) -> str:
    """A parameter value in a table cell: poses as rounded positions, none as a dash."""
    if value is None:
        return "—"
    if isinstance(value, dict) and "position" in value:
        return "(" + ", ".join(f"{v:.3f}" for v in value["position"]) + ")"
    if isinstance(value, dict):
        inner = value.get("twin") or value.get("id") or value.get("on")
        return shown(inner) if inner else shown(value, 40)
    if isinstance(value, float):
        return f"{value:g}"
    return shown(value)


def _twin_label(scene: Scene | None, twin_id: str) -> str:
    if scene is not None and scene.has(twin_id):
        t = scene.twin(twin_id)
        return shown(f"{t.color + ' ' if t.color else ''}{t.name} ({twin_id})")
    return shown(twin_id)


class Panels:
    """The viser GUI: handles grouped in folders Teach / Task / Files."""

    def __init__(self, server: viser.ViserServer, title: str) -> None:
        gui = server.gui
        gui.configure_theme(
            titlebar_content=TitlebarConfig(buttons=(), image=None),
            control_width="large",
            show_share_button=False,
            brand_color=BRAND_RGB,
        )
        self.header = gui.add_markdown(f"## {shown(title)}")
        self.status = gui.add_markdown("")
        self._build_run(gui)
        self._build_teach(gui)
        self._build_task(gui)
        self._build_study(gui)
        self._build_files(gui)
        # keeps the newest prompt in view and closes viser's software-WebGL notice once
        self.page_script = gui.add_html(page_script.FRAME)
        self._shown: dict[str, Any] = {}

    def _build_teach(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Teach") as self.teach_folder:
            with gui.add_form(None) as self.command_form:
                self.command = gui.add_text(
                    "Command",
                    "",
                    hint="e.g. robot, could you pick this and place it inside the box",
                )
                self.send = gui.add_button("Send", icon=viser.Icon.SEND)
            # push-to-talk: the frame records, the hidden upload button carries the WAV
            self.talk = gui.add_html(talk.FRAME)
            self.talk_upload = gui.add_upload_button(
                "Talk audio", mime_type=talk.MIME, visible=False
            )
            with gui.add_folder("Confirm", visible=False) as self.confirm_folder:
                self.confirm_text = gui.add_markdown("")
                self.yes = gui.add_button("Yes", color="green", icon=viser.Icon.CHECK)
                self.no = gui.add_button("No", color="red", icon=viser.Icon.X)
            self.log = gui.add_markdown("")
            self.teach_pose = gui.add_button_group(
                "Teach current pose as", options=TEACH_POSE_LABELS
            )

    def _build_run(self, gui: viser.GuiApi) -> None:
        """Run and Stop right under the status, above the fold of a 1280×800 screen."""
        self.progress = gui.add_progress_bar(0.0, visible=False, animated=True)
        self.run = gui.add_button("Run task", color="green", icon=viser.Icon.PLAYER_PLAY)
        self.stop = gui.add_button("Stop", color="red", icon=viser.Icon.PLAYER_STOP)
        self.preview = gui.add_button("Preview", icon=viser.Icon.EYE)

    def _build_task(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Task") as self.task_folder:
            self.task = gui.add_markdown("")
            self.model = gui.add_markdown("")

    def _build_study(self, gui: viser.GuiApi) -> None:
        """Participant and condition labels for the recording, and the recording itself."""
        with gui.add_folder("Study", expand_by_default=False) as self.study_folder:
            with gui.add_form(None) as self.labels_form:
                self.participant = gui.add_text("Participant", "", hint="e.g. P07")
                self.condition = gui.add_text("Condition", "", hint="e.g. speech+pointing")
                self.save_labels = gui.add_button("Save labels", icon=viser.Icon.TAG)
            self.download_recording = gui.add_button(
                "Download recording", icon=viser.Icon.FILE_DOWNLOAD
            )
            self.study_status = gui.add_markdown("")

    def _build_files(self, gui: viser.GuiApi) -> None:
        with gui.add_folder("Files", expand_by_default=False) as self.files_folder:
            self.export_task = gui.add_button("Export task", icon=viser.Icon.DOWNLOAD)
            self.export_chart = gui.add_button("Export state chart", icon=viser.Icon.CHART_DOTS)
            self.export_urscript = gui.add_button("Export URScript", icon=viser.Icon.ROBOT)
            self.import_task = gui.add_upload_button(
                "Import task", icon=viser.Icon.UPLOAD, mime_type="application/json"
            )
            self.files_status = gui.add_markdown("")
            self.reset = gui.add_button("Start over", icon=viser.Icon.REFRESH)
            self.reset_scene = gui.add_button("Reset scene", icon=viser.Icon.RESTORE)

    def set_visible(self, visible: bool) -> None:
        """Show or hide the teach-in panels (the joint-action mode has its own)."""
        for handle in (
            self.header, self.status, self.run, self.stop, self.teach_folder,
            self.task_folder, self.study_folder, self.files_folder,
        ):  # fmt: skip
            handle.visible = visible
        if not visible:
            self.progress.visible = False
        else:
            self._shown.pop("progress", None)  # the next show() puts it back if due

    def show(self, m: PanelModel) -> None:
        """Update the handles whose content changed."""
        self._set("status", self.status, m.status)
        self._set("log", self.log, m.log)
        self._set("confirm", self.confirm_text, m.confirm)
        self._set("task", self.task, m.task)
        self._set("model", self.model, m.model)
        if self._shown.get("confirm_visible") != m.confirm_visible:
            self.confirm_folder.visible = m.confirm_visible
            self._shown["confirm_visible"] = m.confirm_visible
        self._show_progress(m.progress)
        if self._shown.get("has_task") != m.has_task:
            for button in (self.export_task, self.export_chart, self.export_urscript):
                button.disabled = not m.has_task
            self._shown["has_task"] = m.has_task

    def _show_progress(self, progress: float | None) -> None:
        value = None if progress is None else round(100.0 * max(0.0, min(1.0, progress)), 1)
        if self._shown.get("progress", "unset") == value:
            return
        self.progress.visible = value is not None
        if value is not None:
            # viser 1.1 puts a helper between the getter and setter of _GuiInputHandle.value,
            # so mypy sees a read-only property; the setter exists.
            self.progress.value = value  # type: ignore[misc]
        self._shown["progress"] = value

    def _set(self, key: str, handle: Any, content: str) -> None:
        if self._shown.get(key) != content:
            handle.content = content
            self._shown[key] = content

    def labels(self) -> dict[str, str]:
        """The participant and condition typed in the Study folder (empty ones left out)."""
        typed = {"participant": self.participant.value, "condition": self.condition.value}
        return {k: v.strip()[:MAX_LABEL] for k, v in typed.items() if v.strip()}

    def say_study(self, line: str, *data: Any) -> None:
        """A line under the Study folder's buttons (labels saved, recording downloaded):
        ``line`` is the studio's own markdown, each ``{}`` in it filled with one of ``data``
        shown literally."""
        self._set("study_status", self.study_status, line.format(*map(shown, data)))

    def show_recording(self, path: str | None) -> None:
        """Where this session is being recorded (or that it is not)."""
        if path:
            self.say_study("Recording to *{}*.", path)
        else:
            self.say_study("Not recording (--no-record).")

    def say_files(self, line: str, *data: Any) -> None:
        """A line under the file buttons (import errors, what was exported), filled as
        :meth:`say_study` fills its line."""
        self._set("files_status", self.files_status, line.format(*map(shown, data)))
