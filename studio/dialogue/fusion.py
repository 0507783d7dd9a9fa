"""Fusion in time: deictic words wait for the pointing gesture nearest them.

The paper fuses speech and pointing by time stamp. An utterance with "this" or
"there" and no gesture yet is *held* for ``window.after`` seconds; a gesture
without words waits ``window.before`` seconds for words that refer to it, and
past that answers whatever the robot is asking (the paper's modality
independence). This module only keeps and matches the two queues; what a fused
input means is the dialogue's business.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from studio.dialogue.language import Understanding
from studio.formats.taskfile import Modality
from studio.world.pointing import PointingResult


@dataclass(frozen=True)
class FusionWindow:
    """How far before and after an utterance a pointing gesture still belongs to it (seconds)."""

    before: float = 3.0
    after: float = 3.0


@dataclass(frozen=True)
class Gesture:
    """A resolved pointing gesture and when it was made (session clock)."""

    t: float
    result: PointingResult
    #: with two pointing words ("put this there"): the gesture made on the second, the destination
    then: Gesture | None = None


@dataclass(frozen=True)
class HeldUtterance:
    """Words with a deictic reference, waiting for a pointing gesture inside the window."""

    t: float
    understanding: Understanding
    modality: Modality


@dataclass
class Expired:
    """What the window let go of: words to handle alone, gestures to take as answers."""

    utterances: list[HeldUtterance] = field(default_factory=list)
    gestures: list[Gesture] = field(default_factory=list)


class Fusion:
    """The two queues, matched by time."""

    def __init__(self, window: FusionWindow | None = None) -> None:
        self.window = window or FusionWindow()
        self._gestures: list[Gesture] = []
        self._held: list[HeldUtterance] = []

    def gesture_near(self, t: float, consume: bool = True) -> Gesture | None:
        """The gesture nearest ``t`` within the window (taken off the queue unless ``consume`` is False)."""
        w = self.window
        near = [g for g in self._gestures if t - w.before <= g.t <= t + w.after]
        if not near:
            return None
        g = min(near, key=lambda g: abs(g.t - t))
        if consume:
            self._gestures.remove(g)
        return g

    def gestures_for(self, times: list[float]) -> list[Gesture | None]:
        """For each pointing word's time, in order, the gesture nearest it inside the window;
        each gesture fuses with one word only."""
        return [self.gesture_near(t) for t in times]

    def hold(self, utterance: HeldUtterance) -> None:
        self._held.append(utterance)

    def add_gesture(self, gesture: Gesture) -> None:
        self._gestures.append(gesture)

    def take_held(self, t: float) -> HeldUtterance | None:
        """The latest words still waiting at ``t`` for a gesture, taken off the queue."""
        waiting = [h for h in self._held if t - h.t <= self.window.after]
        if not waiting:
            return None
        h = waiting[-1]
        self._held.remove(h)
        return h

    def expire(self, now: float) -> Expired:
        """Take off both queues what waited longer than the window allows."""
        out = Expired(
            [h for h in self._held if now - h.t > self.window.after],
            [g for g in self._gestures if now - g.t > self.window.before],
        )
        self._held = [h for h in self._held if h not in out.utterances]
        self._gestures = [g for g in self._gestures if g not in out.gestures]
        return out

    def clear(self) -> None:
        self._held.clear()
        self._gestures.clear()


def needs_pointing(u: Understanding) -> bool:
    """Whether the words point ("this", "there") at something other than the person."""
    deictic = any(
        r is not None and r.deictic and not r.candidates[:1] == ("person",)
        for r in (u.object, u.destination)
    )
    return deictic and u.intent in ("teach", "reject")
