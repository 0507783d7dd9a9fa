"""Push-to-talk in a real browser: Chromium's fake microphone plays a WAV made here by espeak-ng.

Chromium is launched with ``--use-fake-device-for-media-stream
--use-fake-ui-for-media-stream --use-file-for-fake-audio-capture=FILE.wav``: the page's
``getUserMedia`` gets the file (looped, from its start) and no permission prompt. The Talk
button in the panel records it, the studio decodes it with pocketsphinx, and the session
hears it exactly as a script's speak line. Two tests only: each launches its own Chromium
(the fake file is a launch flag) and software rendering is slow on this machine.
"""

from __future__ import annotations

import subprocess
import time
import wave
from pathlib import Path

import pytest
from cells import new_session
from conftest_browser import (
    chromium,
    click_twin,
    command_box,
    fake_microphone,
    open_studio,
    running_studio,
    screenshot,
    wait_until,
)
from speech_corpus import ToolMissing, require_tools, speak

from studio.scene import load_scene

pytestmark = [pytest.mark.browser, pytest.mark.speech, pytest.mark.timeout(300)]

SENTENCE = "robot could you pick this and place it inside the box"
VOICE = ("en-us", 130)
#: seconds of silence after the sentence: the fake microphone loops the file, and the Talk
#: button is released in this tail, a second after the sentence, before it starts again (a
#: busy page can take seconds to take the click)
TAIL = 6.0


@pytest.fixture(scope="module")
def voice(tmp_path_factory) -> Path:
    try:
        require_tools()
    except ToolMissing as exc:
        pytest.fail(str(exc))
    return tmp_path_factory.mktemp("talk")


def with_tail(wav: Path) -> tuple[Path, float]:
    """The WAV followed by :data:`TAIL` seconds of silence, and its length in seconds."""
    out = wav.with_name(f"{wav.stem}-tail.wav")
    subprocess.run(["sox", str(wav), str(out), "pad", "0", str(TAIL)], check=True, timeout=60)
    with wave.open(str(out)) as w:
        return out, w.getnframes() / w.getframerate()


def talk(page, seconds: float, during=None) -> None:
    """Press Talk, let ``seconds`` pass (doing ``during`` at its time), press it again."""
    button = page.frame_locator('iframe[data-studio="talk"]').get_by_role("button")
    button.click()
    pressed = time.monotonic()
    if during is not None:
        at, action = during
        time.sleep(max(0.0, pressed + at - time.monotonic()))
        action()
    time.sleep(max(0.0, pressed + seconds - time.monotonic()))
    button.click()


def answer_yes(page, s) -> None:
    """Yes to every question ("Did you say ...?" and the Confirm prompts), as a person would."""
    for _ in range(6):
        if not (s.dialogue_state == "Confirm" or s.asking_heard):
            return
        n = len(s.transcript)
        page.get_by_role("button", name="Yes").click()
        wait_until(lambda n=n: len(s.transcript) >= n + 2, 20, "the Yes and the robot's reply")
        time.sleep(0.3)  # the panel shows the next question


def typed_twin() -> dict:
    """The same session typed into the engine: its taught parameters."""
    s = new_session(load_scene())
    try:
        s.point("red_cube")
        s.say(SENTENCE)
        for _ in range(6):
            if s.dialogue_state != "Confirm":
                break
            s.confirm(True)
        s.say("go")
        return s.docs.params_json()
    finally:
        s.cell.close()


def test_the_papers_sentence_spoken_with_a_click_on_this_teaches_as_its_typed_twin(voice):
    wav, seconds = with_tail(speak(SENTENCE, voice, *VOICE, lead=0.3))
    with running_studio() as studio, chromium(fake_microphone(wav)) as ctx:
        page, client = open_studio(ctx, studio)
        s = studio.session
        # "this" is said about 1.7 s in: the click on the red cube is made while it is said
        point = (1.7, lambda: click_twin(page, client, s, "red_cube"))
        talk(page, seconds - TAIL + 1.0, during=point)
        turn = wait_until(lambda: next((t for t in s.transcript if t.spoken), None), 90, "speech")
        heard = turn.spoken
        assert "this" in heard["text"].split() and heard["late"] > 0, heard
        wait_until(lambda: command_box(page).input_value() == heard["text"], 20, "the words shown")
        screenshot(page, "talk-heard")
        answer_yes(page, s)
        command_box(page).fill("go")  # the box held the words heard; typed over
        page.get_by_role("button", name="Send").click()
        wait_until(lambda: s.execution is not None or s.execution_outcome, 30, "the run")
        assert s.docs.params_json() == typed_twin()
        assert s.docs.params_json()["object"] == "red_cube"


def test_a_silent_microphone_is_not_heard_and_changes_nothing(voice):
    silence = voice / "silence.wav"
    subprocess.run(
        ["sox", "-n", "-r", "16000", "-c", "1", "-b", "16", str(silence), "trim", "0", "3"],
        check=True,
        timeout=60,
    )
    with running_studio() as studio, chromium(fake_microphone(silence)) as ctx:
        page, _ = open_studio(ctx, studio)
        s = studio.session
        before = (s.docs.params_json(), s.prompt, s.dialogue_state)
        talk(page, 1.5)
        reply = wait_until(
            lambda: next((t.text for t in s.transcript if "catch" in t.text), None), 60, "a reply"
        )
        assert reply == "I didn't catch that: the recording is silent (is the microphone muted?)."
        page.get_by_text("I didn't catch that").first.wait_for(timeout=20_000)
        assert (s.docs.params_json(), s.prompt, s.dialogue_state) == before
        assert command_box(page).input_value() == ""
