"""What the recogniser heard: words with their times and confidences, and the n-best.

Pure data, so that the engine, recordings and reports can carry speech without
importing the recogniser. Times are seconds from the start of the audio.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from studio.pose import is_number

#: Words that point: each is fused with the gesture made nearest the moment it was said.
DEICTIC_WORDS = ("this", "that", "there", "here", "these", "those")


@dataclass(frozen=True)
class Word:
    text: str
    start: float
    end: float
    confidence: float

    def to_json(self) -> dict[str, Any]:
        return {
            "w": self.text,
            "start": round(self.start, 3),
            "end": round(self.end, 3),
            "conf": round(self.confidence, 3),
        }


@dataclass(frozen=True)
class Heard:
    """One utterance as recognised: the best reading, its words, and the readings behind it."""

    words: tuple[Word, ...]
    confidence: float  # of the whole reading, 0..1
    duration: float  # of the audio, seconds
    nbest: tuple[tuple[str, float], ...] = ()  # (text, confidence), best first
    #: seconds between the end of the audio and the turn: the browser studio decodes a
    #: recording after it stopped (a script's speak line is heard as its audio ends: 0)
    late: float = 0.0

    @property
    def text(self) -> str:
        return " ".join(w.text for w in self.words)

    def deictic_times(self) -> list[float]:
        """When each pointing word was said (its middle), in order."""
        return [(w.start + w.end) / 2 for w in self.words if w.text in DEICTIC_WORDS]

    def to_json(self) -> dict[str, Any]:
        return {
            "text": self.text,
            "confidence": round(self.confidence, 3),
            "duration": round(self.duration, 3),
            "words": [w.to_json() for w in self.words],
            "nbest": [{"text": t, "conf": round(c, 3)} for t, c in self.nbest],
        } | ({"late": round(self.late, 3)} if self.late > 0 else {})


def heard_from_json(data: Any) -> Heard:
    """A recording's ``heard`` back as :class:`Heard`; a ValueError says what is wrong."""
    if not isinstance(data, dict) or not isinstance(data.get("words"), list):
        raise ValueError("'heard' must be an object with a 'words' list")
    words = []
    for w in data["words"][:200]:
        if not (isinstance(w, dict) and isinstance(w.get("w"), str) and w["w"].isalpha()):
            raise ValueError("each heard word needs 'w' (letters), 'start', 'end' and 'conf'")
        start, end, conf = (
            _seconds(w.get(k), f"heard word {w['w']!r}: {k!r}") for k in ("start", "end", "conf")
        )
        words.append(Word(w["w"].lower()[:40], start, end, min(1.0, conf)))
    conf = _seconds(data.get("confidence", 0.0), "'confidence'")
    duration = _seconds(data.get("duration", 0.0), "'duration'")
    late = _seconds(data.get("late", 0.0), "'late'")
    return Heard(tuple(words), min(1.0, conf), duration, late=late)


def _seconds(x: Any, what: str) -> float:
    """A number from 0 to an hour (times and confidences alike), or a ValueError naming it."""
    if not is_number(x) or not 0 <= x <= 3600:
        raise ValueError(f"{what} must be a number from 0 to 3600")
    return float(x)
