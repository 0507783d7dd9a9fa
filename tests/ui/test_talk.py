"""Push-to-talk's studio side without a browser: what a bad recording gets, and what it leaves.

The upload reaches :meth:`studio.ui.talk.SpokenTurns.audio` as the page's Talk frame would
send it (viser's upload button on the page's own websocket). Audio that cannot be heard is
one line of the transcript, and nothing else moves: not the task, not the prompt, not the
question waiting for its answer. No audio here is decoded (each is refused before).
"""

from __future__ import annotations

import io
import json
import subprocess
import sys
import wave

import numpy as np
import pytest
from conftest_browser import running_studio
from speech_corpus import require_tools, speak

from studio import __version__
from studio.formats.recording import Recorder, header, read_recording
from studio.scene import load_scene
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


@pytest.mark.speech
def test_a_recording_is_heard_as_a_speak_line_shown_in_the_box_and_replays_as_heard(tmp_path):
    """Real audio (espeak-ng) decoded off the viser thread: the words go to the Command box,
    the session's recording keeps them (with how late they were heard), and ``studio run``
    of that recording reaches the same state without the audio."""
    require_tools()
    wav = speak("no the red cube", tmp_path, "en-us", 130, lead=0.3)
    scene = load_scene()
    first = header(scene.name, scene.content_hash, str(scene.path), __version__, "kinematic")
    recorder = Recorder(tmp_path / "recordings", first)
    with running_studio(recorder=recorder) as running:
        app, s = running.app, running.session
        app.talk.audio(wav.read_bytes())
        assert app.talk.join()
        app.settle()
        with s.lock:
            turn = next(t for t in s.transcript if t.spoken)
            state = s.dialogue_state
        assert turn.text == "no the red cube" and turn.spoken["late"] > 0
        assert app.panels.command.value == turn.text
    (line,) = [e for e in read_recording(recorder.path).events if e.kind == "speak"]
    assert line.heard is not None and line.heard["text"] == turn.text
    out = subprocess.run(
        [sys.executable, "-m", "studio.cli", "run", str(recorder.path)],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert out.returncode in (0, 3), out.stderr  # 3: taught in part, as here
    assert json.loads(out.stdout)["state"] == state
