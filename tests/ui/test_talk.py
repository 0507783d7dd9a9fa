"""Push-to-talk's studio side without a browser: what a bad recording gets, and what it leaves.

The upload reaches :meth:`studio.ui.talk.SpokenTurns.audio` as the page's Talk frame would
send it (viser's upload button on the page's own websocket). Audio that cannot be heard is
one line of the transcript, and nothing else moves: not the task, not the prompt, not the
question waiting for its answer. No audio here is decoded (each is refused before).
"""

from __future__ import annotations

import io
import wave

import numpy as np
import pytest
from conftest_browser import running_studio

from studio.speech.heard import Heard, Word
from studio.ui.talk import FRAME, MIME


def wav_bytes(samples: np.ndarray, rate: int = 16000) -> bytes:
    out = io.BytesIO()
    with wave.open(out, "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(samples.astype(np.int16).tobytes())
    return out.getvalue()


@pytest.fixture(scope="module")
def studio():
    with running_studio() as running:
        yield running


@pytest.mark.parametrize(
    "content, reason",
    [
        (b"", "the recording: not a PCM WAV file"),
        (b"<script>alert(1)</script>" * 40, "the recording: not a PCM WAV file"),
        (wav_bytes(np.zeros(16000 * 31)), "the recording: 31 s is longer than 30 s"),
        (wav_bytes(np.full(400, 9000)), "the recording: too short to hold a word (25 ms)"),
        (wav_bytes(np.zeros(16000 * 2)), "the recording is silent (is the microphone muted?)"),
    ],
    ids=["empty", "not-a-wav", "too-long", "too-short", "silent"],
)
def test_a_recording_that_cannot_be_heard_is_one_line_and_changes_nothing(studio, content, reason):
    app, s = studio.app, studio.session
    with s.lock:  # a doubtful reading waits for its yes: a bad recording must not drop it
        s.hear(Heard((Word("go", 0.1, 0.4, 0.3),), 0.3, 0.5))
        before = (s.docs.params_json(), s.prompt, s.dialogue_state, s.asking_heard)
        turns = len(s.transcript)
    app.talk.audio(content)
    assert app.talk.join()
    app.settle()
    with s.lock:
        new = [(t.who, t.text) for t in s.transcript[turns:]]
        assert new[0][1].startswith(f"I didn't catch that: {reason}"), new
        assert new == [("robot", new[0][1])] and "\n" not in new[0][1]
        assert (s.docs.params_json(), s.prompt, s.dialogue_state, s.asking_heard) == before
    assert app.panels.command.value == ""


def test_the_talk_frame_carries_no_data_and_finds_its_upload_button():
    """The frame's script is static text; it looks for the upload button by its MIME type."""
    assert 'allow="microphone"' in FRAME and f"accept=&quot;{MIME}&quot;" in FRAME
