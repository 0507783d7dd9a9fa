"""What the recogniser heard: words with their times and confidences, and the n-best.

Pure data, so that the engine, recordings and reports can carry speech without
importing the recogniser. Times are seconds from the start of the audio.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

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
        }
