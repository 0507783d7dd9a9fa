"""The ``studio run`` script format: one JSON object a line, one event each.

Parsed here, below the engine, because two front ends share it: ``studio run``
plays scripts, and the browser studio's recorder writes the same lines
(:mod:`studio.formats.recording`), so a recording *is* a script. A recording adds
lines that are not events — its header, what the studio observed (robot turns,
states, execution outcomes) and its final outcome; :func:`parse_script`
checks their shape and skips them, so ``studio run RECORDING.jsonl`` plays the
inputs and nothing else.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from studio import jsonio
from studio.pose import Pose, is_number, is_vector

#: Lines that are inputs to the session.
EVENT_KEYS = (
    "say", "speak", "point", "confirm", "guide", "wait", "press", "teach_pose", "import", "mode",
    "label",
)  # fmt: skip
#: Lines a recording adds, skipped on replay: the header, observations, the outcome.
NOTE_KEYS = ("recording", "observed", "robot", "executed", "outcome")
#: Keys an event line may carry besides its event: its time; on a point, what the ray hit; on a
#: speak line, what the recogniser heard (a recording keeps it: words, timings, confidence).
ANNOTATION_KEYS = ("t", "hit", "heard")
PRESS_BUTTONS = ("run", "stop", "reset", "reset_scene", "preview")
TEACH_POSE_LABELS = ("pregrasp", "grasp", "postgrasp", "destination")
LABEL_KEYS = ("participant", "condition")
MAX_T = 3600.0 * 24


class ScriptError(ValueError):
    """A malformed script line: the message names the line number and the problem."""


@dataclass(frozen=True)
class Event:
    line: int
    kind: str
    value: Any
    t: float | None
    #: the twin a pointing ray hit when it was cast (recordings only; replay resolves the ray again)
    hit: str | None = None
    #: a speak line's recognised words (``Heard.to_json``): kept by recordings, replayed as heard
    heard: dict[str, Any] | None = None

    def at(self, t: float) -> Event:
        """This event stamped with session time ``t`` (cheaper than dataclasses.replace)."""
        return Event(self.line, self.kind, self.value, t, self.hit, self.heard)

    def to_json(self) -> dict[str, Any]:
        """The event as a script line (the inverse of :func:`parse_line`)."""
        value = self.value.to_json() if isinstance(self.value, Pose) else self.value
        out: dict[str, Any] = {self.kind: value}
        if self.kind == "point" and self.hit is not None:
            out["hit"] = self.hit
        if self.kind == "speak" and self.heard is not None:
            out["heard"] = self.heard
        if self.t is not None:
            out["t"] = round(self.t, 6)
        return out


def parse_script(text: str) -> list[Event]:
    """Every line checked before anything runs; times must not go backwards; notes skipped."""
    events: list[Event] = []
    last_t, last_line = 0.0, 0
    for n, raw in enumerate(text.splitlines(), start=1):
        if not raw.strip():
            continue
        ev = parse_line(raw, n)
        if ev is None:
            continue
        if ev.t is not None:
            if ev.t < last_t:
                raise ScriptError(
                    f"line {n}: 't' {ev.t:g} is earlier than line {last_line}'s {last_t:g}"
                )
            last_t, last_line = ev.t, n
        events.append(ev)
    return events


def check_ids(events: list[Event], known: tuple[str, ...]) -> None:
    """Pointing at a twin id the scene does not have is a script error, found before running."""
    for ev in events:
        if ev.kind == "point" and isinstance(ev.value, str) and ev.value not in known:
            raise ScriptError(
                f"line {ev.line}: no twin '{ev.value}' in this scene; known: {', '.join(known)}"
            )


def load_line(raw: str, n: int) -> dict[str, Any]:
    """One line as a JSON object, or a :class:`ScriptError` naming the line."""
    try:
        obj = jsonio.loads(raw)
    except jsonio.JsonInputError as exc:
        raise ScriptError(f"line {n}: {exc.describe(with_position=False)}") from None
    if not isinstance(obj, dict):
        raise ScriptError(f'line {n}: must be a JSON object, e.g. {{"say": "pick the cube"}}')
    return obj


def parse_line(raw: str, n: int) -> Event | None:
    """An event line as an :class:`Event`; a recording's note line (header, outcome...) as None."""
    obj = load_line(raw, n)
    notes = [k for k in NOTE_KEYS if k in obj]
    if notes:
        if len(obj) > len(notes) + ("t" in obj) or len(notes) != 1:
            raise ScriptError(f"line {n}: a {notes[0]!r} line carries nothing else but 't'")
        return None
    kinds = [k for k in EVENT_KEYS if k in obj]
    unknown = [k for k in obj if k not in EVENT_KEYS and k not in ANNOTATION_KEYS]
    if unknown:
        raise ScriptError(
            f"line {n}: unknown key {unknown[0]!r} (expected one of {', '.join(EVENT_KEYS)}, and 't')"
        )
    if len(kinds) != 1:
        raise ScriptError(f"line {n}: needs exactly one of {', '.join(EVENT_KEYS)}")
    kind = kinds[0]
    t = obj.get("t")
    if t is not None and (not is_number(t) or t < 0 or t > MAX_T):
        raise ScriptError(f"line {n}: 't' must be a number of seconds from 0 to {MAX_T:g}")
    hit = obj.get("hit")
    if "hit" in obj and (kind != "point" or not (hit is None or isinstance(hit, str))):
        raise ScriptError(f"line {n}: 'hit' belongs on a 'point' line, as a twin id or null")
    heard = obj.get("heard")
    if "heard" in obj and (kind != "speak" or not isinstance(heard, dict)):
        raise ScriptError(f"line {n}: 'heard' belongs on a 'speak' line, as what was recognised")
    value = _check_value(kind, obj[kind], n)
    return Event(n, kind, value, None if t is None else float(t), hit, heard)


def _check_value(kind: str, v: Any, n: int) -> Any:
    if kind == "say" and not isinstance(v, str):
        raise ScriptError(f"line {n}: 'say' must be a string")
    if kind == "speak":
        return _check_audio_name(v, n)
    if kind == "confirm" and not isinstance(v, bool):
        raise ScriptError(f"line {n}: 'confirm' must be true or false")
    if kind == "wait" and (not is_number(v) or v < 0 or v > 3600):
        raise ScriptError(f"line {n}: 'wait' must be a number of seconds from 0 to 3600")
    if kind == "press" and v not in PRESS_BUTTONS:
        raise ScriptError(f"line {n}: 'press' must be one of {', '.join(PRESS_BUTTONS)}")
    if kind == "teach_pose" and v not in TEACH_POSE_LABELS:
        raise ScriptError(f"line {n}: 'teach_pose' must be one of {', '.join(TEACH_POSE_LABELS)}")
    if kind == "import" and not isinstance(v, str):
        raise ScriptError(f"line {n}: 'import' must be the uploaded task file's text")
    if kind == "mode" and not (isinstance(v, str) and v):
        raise ScriptError(f"line {n}: 'mode' must be the name of a mode")
    if kind == "label":
        return _check_label(v, n)
    if kind == "point":
        return _check_point(v, n)
    if kind == "guide":
        try:
            return Pose.from_json(v)
        except ValueError as exc:
            raise ScriptError(f"line {n}: 'guide' {exc}") from None
    return v


def _check_audio_name(v: Any, n: int) -> str:
    """A WAV file's name relative to the script's folder, never outside it."""
    if not isinstance(v, str) or not v.lower().endswith(".wav") or len(v) > 500:
        raise ScriptError(f"line {n}: 'speak' must be the name of a .wav file beside the script")
    parts = v.replace("\\", "/").split("/")
    if v.startswith(("/", "~")) or ":" in v or ".." in parts or "\0" in v:
        raise ScriptError(f"line {n}: 'speak' file {v!r} must be inside the script's folder")
    return v


def _check_label(v: Any, n: int) -> dict[str, str]:
    if (
        isinstance(v, dict)
        and v
        and set(v) <= set(LABEL_KEYS)
        and all(isinstance(x, str) for x in v.values())
    ):
        return v
    raise ScriptError(
        f'line {n}: \'label\' must be {{"participant": TEXT}} and/or {{"condition": TEXT}}'
    )


def _check_point(v: Any, n: int) -> Any:
    if isinstance(v, str) and v:
        return v
    if isinstance(v, dict) and set(v) == {"at"} and is_vector(v["at"], 3):
        return v
    if (
        isinstance(v, dict)
        and set(v) == {"origin", "direction"}
        and is_vector(v["origin"], 3)
        and is_vector(v["direction"], 3)
    ):
        if sum(c * c for c in v["direction"]) < 1e-12:
            raise ScriptError(f"line {n}: 'point' direction must not be zero")
        return v
    raise ScriptError(
        f'line {n}: \'point\' must be a twin id, {{"at": [x,y,z]}} or {{"origin": [x,y,z], "direction": [x,y,z]}}'
    )
