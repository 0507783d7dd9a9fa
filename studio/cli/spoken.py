"""Speak lines of a script: each WAV file beside the script decoded before anything runs.

A script's ``{"speak": "FILE.wav"}`` names audio in the script's own folder (never
outside it, symlinks included). Every file is read and recognised up front, so a
missing, unreadable or garbage file is one clear error and exit 2 before the
session starts, like any other bad line. The recogniser (pocketsphinx) is built
only when a script has audio to decode; a line that already carries ``heard`` (a
recording) is replayed as it was heard.
"""

from __future__ import annotations

from pathlib import Path

from studio.formats.script import Event, ScriptError
from studio.scene import Scene
from studio.speech.audio import AudioError, read_wav
from studio.speech.heard import heard_from_json


def hear_events(events: list[Event], folder: Path, scene: Scene) -> list[Event]:
    """The events with every speak line's audio recognised (its ``heard`` filled in)."""
    recogniser = None
    out = []
    for ev in events:
        if ev.kind != "speak":
            out.append(ev)
            continue
        if ev.heard is not None:
            try:
                heard_from_json(ev.heard)
            except ValueError as exc:
                raise ScriptError(f"line {ev.line}: {exc}") from None
            out.append(ev)
            continue
        samples = read_wav(_inside(folder, ev.value, ev.line))
        if recogniser is None:
            from studio.speech.recogniser import recogniser_for  # only scripts with audio load it

            recogniser = recogniser_for(scene)
        heard = recogniser.hear(samples)
        out.append(Event(ev.line, ev.kind, ev.value, ev.t, ev.hit, heard.to_json()))
    return out


def _inside(folder: Path, name: str, line: int) -> Path:
    """The file ``name`` in ``folder``, or a ScriptError if it is elsewhere or absent."""
    base = folder.resolve()
    path = (base / name).resolve()
    if not path.is_relative_to(base):
        raise ScriptError(f"line {line}: 'speak' file {name!r} is outside the script's folder")
    if not path.is_file():
        raise ScriptError(f"line {line}: 'speak' file {name!r} not found beside the script")
    return path


__all__ = ["AudioError", "hear_events"]
