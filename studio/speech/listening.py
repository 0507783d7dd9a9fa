"""Spoken turns: when a reading is acted on, asked back, or said back as not understood.

Nothing moves on a guess. A reading the recogniser is unsure of is confirmed in
words first ("Did you say 'pick up the red cube'?"), and one the dialogue cannot
understand is said back as heard, so that the person knows what went wrong. The
pointing words of a reading are placed in time here too: each is fused with the
gesture made nearest the moment it was said (the paper's fusion, and how Oviatt's
integration windows are defined), where typed words only have the moment they arrived.
"""

from __future__ import annotations

from studio.dialogue.fusion import Gesture
from studio.dialogue.language import Understanding
from studio.speech.heard import Heard

#: A reading less sure than this (its least sure word's posterior) is asked back. Measured on
#: the bench corpus: at 0.7 no confident misreading at 20 or 10 dB (one in 82 clean, none in 91);
#: at 0.5, two at 20 dB.
CONFIDENT = 0.7


class Listening:
    """The reading waiting for a yes or a no, if one is."""

    def __init__(self, confident: float = CONFIDENT) -> None:
        self.confident = confident
        self.pending: Heard | None = None
        #: the gesture(s) fused with the pending reading's pointing words, taken when it was heard
        self.gesture: Gesture | None = None

    def judge(self, heard: Heard, u: Understanding) -> str | None:
        """None when ``heard`` may be acted on; else what to say back (a doubtful one is kept)."""
        self.pending, self.gesture = None, None
        if not heard.words:
            return "I didn't catch that. Could you say it again?"
        if u.intent == "unknown":
            return f"I didn't catch that; I heard '{heard.text}'. Could you say it again?"
        if heard.confidence < self.confident:
            self.pending = heard
            return f"Did you say '{heard.text}'?"
        return None

    def take(self) -> Heard | None:
        """The doubtful reading, now answered (taken off)."""
        heard, self.pending, self.gesture = self.pending, None, None
        return heard


def pointing_times(u: Understanding, heard: Heard, end: float) -> list[float]:
    """When each deictic reference of ``u`` was said, on the session clock (the audio ended at
    ``end``, or ``heard.late`` before it): the object's pointing word first, then the
    destination's."""
    end -= heard.late
    start = end - heard.duration
    said = [start + t for t in heard.deictic_times()]
    obj = u.object is not None and u.object.deictic
    dest = u.destination is not None and u.destination.deictic
    if not said:
        return [end]
    if obj and dest and len(said) >= 2:
        return [said[0], said[-1]]
    return [said[0]] if obj or not dest else [said[-1]]
