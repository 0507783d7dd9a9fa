"""``teachin-recording/1``: a browser session as a ``studio run`` script, plus what happened.

A recording is a JSON-lines file. Its first line is the header (the format, the
scene's name and content hash, the studio version, the robot back end, the
participant and condition labels, the wall-clock start); then, in session-clock
order, the person's inputs exactly as ``studio run`` reads them (``say``,
``point`` with the twin its ray ``hit``, ``confirm``, ``guide``, ``press``,
``teach_pose``, ``mode``, ``label``, each with its ``t``), interleaved with
*notes* of what the studio observed (``robot`` turns, ``observed`` dialogue
states and taught parameters, ``executed`` outcomes), and, when the session
ends cleanly, an ``outcome`` line. The script parser
(:mod:`studio.formats.script`) skips the notes, so a recording replays as it is.

:class:`Recorder` writes it without holding anybody up: callers hand it a line
(a dict) and return; one writer thread encodes, appends and flushes each line,
so a server killed mid-session leaves every line handed over before the kill
(bar the last few microseconds). A new recording never overwrites an old one.
"""

from __future__ import annotations

import json
import logging
import queue
import re
import threading
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from studio import jsonio, schemas
from studio.formats.script import NOTE_KEYS, Event, ScriptError, load_line, parse_line
from studio.paths import OutsideError, confined_scene

log = logging.getLogger(__name__)

FORMAT = "teachin-recording/1"
SUFFIX = ".jsonl"
#: the largest recording read back: hours of a session are a few megabytes
MAX_RECORDING_BYTES = 64 * 1024 * 1024
#: the longest participant or condition label (the schema's maxLength)
MAX_LABEL = 80


class RecordingError(ValueError):
    """A file that is not a readable recording (the message names the file and line)."""


def header(
    scene_name: str,
    content_hash: str,
    scene_path: str | None,
    studio_version: str,
    robot: str,
    participant: str | None = None,
    condition: str | None = None,
    started: datetime | None = None,
) -> dict[str, Any]:
    """The first line of a recording."""
    return {
        "recording": {
            "format": FORMAT,
            "scene": {"name": scene_name, "content_hash": content_hash, "path": scene_path},
            "studio": studio_version,
            "robot": robot,
            "participant": None if participant is None else participant[:MAX_LABEL],
            "condition": None if condition is None else condition[:MAX_LABEL],
            "started": (started or datetime.now(UTC)).isoformat(timespec="seconds"),
        }
    }


def note(kind: str, value: Any, t: float) -> dict[str, Any]:
    """A line of what the studio observed (skipped on replay)."""
    assert kind in NOTE_KEYS, kind
    return {kind: value, "t": round(t, 6)}


def file_name(started: datetime, scene_name: str, participant: str | None) -> str:
    """``20261216-203000-workbench-P07.jsonl``: sortable by start, readable in a file list."""
    parts = [started.strftime("%Y%m%d-%H%M%S"), scene_name]
    if participant:
        parts.append(participant)
    return "-".join(re.sub(r"[^A-Za-z0-9_.-]+", "_", p) for p in parts) + SUFFIX


class Recorder:
    """Appends lines to one new recording file from a writer thread, flushing each line.

    :meth:`write` only puts the line on a queue (a few microseconds), so the
    studio's input worker and clock never wait for the disk.
    """

    def __init__(self, folder: Path, first_line: dict[str, Any]) -> None:
        folder.mkdir(parents=True, exist_ok=True)
        info = first_line["recording"]
        started = datetime.fromisoformat(info["started"])
        self.path = _new_file(
            folder, file_name(started, info["scene"]["name"], info["participant"])
        )
        self._file = self.path.open("a", encoding="utf-8")
        #: lines, a flush marker (an Event the writer sets), or None (the end)
        self._queue: queue.SimpleQueue[dict[str, Any] | threading.Event | None] = (
            queue.SimpleQueue()
        )
        self._closed = False
        #: why the recording stopped (the disk failed), else None
        self.error: str | None = None
        self._thread = threading.Thread(target=self._work, name="studio-recorder", daemon=True)
        self._thread.start()
        self.write(first_line)

    def write(self, line: dict[str, Any]) -> None:
        """Hand a line over (never blocks); ignored once the recording is closed."""
        if not self._closed:
            self._queue.put(line)

    def event(self, ev: Event) -> None:
        self.write(ev.to_json())

    def flush(self, timeout: float = 5.0) -> bool:
        """Wait until every line handed over so far is in the file (downloads, tests)."""
        if self._closed:
            return True
        done = threading.Event()
        self._queue.put(done)
        return done.wait(timeout)

    def close(self, last_line: dict[str, Any] | None = None) -> None:
        """Write ``last_line`` (the outcome) and close the file; later writes are ignored."""
        if self._closed:
            return
        if last_line is not None:
            self.write(last_line)
        self._closed = True
        self._queue.put(None)
        self._thread.join(timeout=5.0)
        self._file.close()

    def _work(self) -> None:
        """Append what is queued, flushing whenever the queue runs dry (so: per line when idle)."""
        while True:
            item = self._queue.get()
            batch: list[str] = []
            while True:
                if item is None:
                    self._write(batch)
                    return
                if isinstance(item, threading.Event):
                    self._write(batch)
                    batch = []
                    item.set()
                else:
                    batch.append(json.dumps(item, separators=(",", ":"), default=str))
                try:
                    item = self._queue.get_nowait()
                except queue.Empty:
                    break
            self._write(batch)

    def _write(self, lines: list[str]) -> None:
        """Append and flush; a failing disk is logged (once) and never stops the studio."""
        if not lines or self.error is not None:
            return
        try:
            self._file.write("\n".join(lines) + "\n")
            self._file.flush()
        except OSError as exc:
            self.error = f"{self.path}: recording stopped ({exc})"
            log.error(self.error)


def _new_file(folder: Path, name: str) -> Path:
    """A path in ``folder`` that no file has yet (``-2``, ``-3``... on a clash), created."""
    stem = name.removesuffix(SUFFIX)
    for i in range(1, 10_000):
        path = folder / (name if i == 1 else f"{stem}-{i}{SUFFIX}")
        try:
            path.open("x").close()
        except FileExistsError:
            continue
        return path
    raise RecordingError(f"{folder}: no free recording file name for {name}")


# ----- reading ---------------------------------------------------------------------


@dataclass
class Recording:
    """A recording read back: its header, its input events and its notes, in file order."""

    path: Path
    info: dict[str, Any]
    events: list[Event] = field(default_factory=list)
    #: every line in order as ``(kind, value, t)``: inputs and notes both
    lines: list[tuple[str, Any, float | None]] = field(default_factory=list)
    outcome: dict[str, Any] | None = None

    @property
    def complete(self) -> bool:
        """Whether the session ended cleanly (an ``outcome`` line), not killed."""
        return self.outcome is not None


def read_recording(path: Path) -> Recording:
    """Parse a recording; a torn last line (a kill mid-write) is dropped, anything else is an error.

    Only a regular file of at most :data:`MAX_RECORDING_BYTES` is read, and every
    line must match ``static/recording.schema.json`` (labels bounded strings, notes
    of the right types), so whatever reads a :class:`Recording` may trust its types.
    """
    try:
        text = jsonio.read_bounded(path, MAX_RECORDING_BYTES)
    except jsonio.InputFileError as exc:
        raise RecordingError(str(exc)) from None
    raw_lines = text.splitlines()
    if raw_lines and not text.endswith("\n"):
        raw_lines = raw_lines[:-1]  # torn by a kill: every complete line before it stands
    try:
        return _parse(Path(path), raw_lines)
    except ScriptError as exc:
        raise RecordingError(f"{path}: {exc}") from None


def _parse(path: Path, raw_lines: list[str]) -> Recording:
    first = load_line(raw_lines[0], 1) if raw_lines else {}
    info = first.get("recording")
    if not isinstance(info, dict) or info.get("format") != FORMAT:
        raise ScriptError(f"line 1: not a {FORMAT} header")
    _check_line(first, 1)
    rec = Recording(path, info)
    for n, raw in enumerate(raw_lines[1:], start=2):
        if not raw.strip():
            continue
        _check_line(load_line(raw, n), n)
        ev = parse_line(raw, n)
        if ev is not None:
            rec.events.append(ev)
            rec.lines.append((ev.kind, ev.value, ev.t))
            continue
        obj = load_line(raw, n)
        kind = next(k for k in NOTE_KEYS if k in obj)
        rec.lines.append((kind, obj[kind], obj.get("t")))
        if kind == "outcome":
            rec.outcome = obj[kind]
    return rec


def _check_line(obj: Any, n: int) -> None:
    """One line against the recording schema: a wrong type is a clear error, not a crash later."""
    problem = schemas.first_problem(schemas.validator("recording"), obj)
    if problem is not None:
        raise ScriptError(f"line {n}: {schemas.dotted(problem.path)}: {problem.reason}")


def script_header(text: str) -> dict[str, Any] | None:
    """The recording header of a script's text, if its first line is one (``studio run``)."""
    first = next((line for line in text.splitlines() if line.strip()), "")
    try:
        obj = json.loads(first)
    except json.JSONDecodeError:
        return None
    info = obj.get("recording") if isinstance(obj, dict) else None
    return info if isinstance(info, dict) else None


def scene_reference(info: dict[str, Any] | None) -> str | None:
    """The scene a recording replays in, confined (:func:`studio.paths.confined_scene`):
    the shipped scene its file or name is; any other file must be given with ``--scene``.

    Raises :class:`RecordingError` for a header whose scene is not one of those.
    """
    if info is None:
        return None
    scene = info.get("scene")
    if not isinstance(scene, dict):
        raise RecordingError("the recording's header: field 'scene' must be an object")
    path, name = scene.get("path"), scene.get("name")
    for reference in (path, name):
        if isinstance(reference, str) and reference:
            try:
                return str(confined_scene(reference))
            except OutsideError:
                continue
    shown = path if isinstance(path, str) and path else name
    raise RecordingError(
        f"the recording's header: scene {str(shown)[:80]!r} is not a shipped scene; "
        "give its file with --scene"
    )
