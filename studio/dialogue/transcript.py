"""What was said, in order, and a revision counter front ends watch for changes."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Turn:
    t: float
    who: str
    text: str
    #: a spoken turn: what the recogniser heard (words, timings, confidence)
    spoken: dict[str, Any] | None = None

    def to_json(self) -> dict[str, Any]:
        out = {"t": round(self.t, 3), "who": self.who, "text": self.text}
        if self.spoken is not None:
            out["spoken"] = self.spoken
        return out


class Transcript:
    """The turns of the dialogue and the robot's latest prompt, on the session's clock."""

    def __init__(self, clock: Callable[[], float], prompt: str) -> None:
        self._clock = clock
        self.turns: list[Turn] = []
        self.prompt = prompt
        #: bumped on every change a front end may want to show
        self.revision = 0

    def say(self, text: str) -> None:
        """The robot speaks: a turn, and the prompt the page shows."""
        self.log("robot", text)
        self.prompt = text

    def log(self, who: str, text: str, spoken: dict[str, Any] | None = None) -> None:
        self.turns.append(Turn(self._clock(), who, text, spoken))
        self.revision += 1

    def changed(self) -> None:
        self.revision += 1
