"""Spoken input end to end: audio made here by espeak-ng and sox, recognised by pocketsphinx.

The WAVs are synthesised at test time (nothing is downloaded) and cached for the test
session. espeak-ng or sox missing is a failure that says what to install, never a skip.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import pytest
from speech_corpus import ROOT, ToolMissing, require_tools, speak

from studio.scene import load_scene
from studio.speech.audio import read_wav
from studio.speech.grammar import scene_language
from studio.speech.listening import CONFIDENT
from studio.speech.pronounce import cmudict, compound, pronunciations

pytestmark = pytest.mark.speech
VOICE = ("en-us", 130)


@pytest.fixture(scope="session")
def wavs(tmp_path_factory):
    try:
        require_tools()
    except ToolMissing as exc:
        pytest.fail(str(exc))
    return tmp_path_factory.mktemp("speech")


@pytest.fixture(scope="module")
def recogniser():
    from studio.speech.recogniser import Recogniser

    return Recogniser(load_scene("workbench"))


def studio(*args, timeout=300):
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *args], capture_output=True, text=True, timeout=timeout
    )


@pytest.mark.parametrize("scene", ["workbench", "kitchen", "office", "shelves", "workshop"])
def test_every_word_of_the_scene_has_a_pronunciation(scene):
    words = scene_language(load_scene(scene)).words
    assert all(pronunciations(w)[0] for w in words)
    assert {"cube", "box", "this", "there"} <= words or scene != "workbench"


def test_a_word_missing_from_the_dictionary_is_said_as_its_parts():
    assert "pregrasp" not in cmudict()
    assert compound("pregrasp", cmudict()) == f"{cmudict()['pre'][0]} {cmudict()['grasp'][0]}"
    assert pronunciations("zorbix")[0]  # the letter rule: something, not nothing


def test_typed_parse_never_loads_the_recogniser():
    code = (
        "import sys; from studio.cli import main\n"
        "main(['parse', 'pick the red cube'])\n"
        "assert 'pocketsphinx' not in sys.modules, 'typed parse imported pocketsphinx'"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr


def test_parse_audio_prints_the_frame_and_the_words_heard(wavs):
    wav = speak("no the red cube", wavs, *VOICE, lead=0.3)
    out = studio("parse", "--audio", str(wav), "--scene", "workbench")
    assert out.returncode == 0, out.stderr
    frame = json.loads(out.stdout)
    assert frame["heard"]["text"] == "no the red cube"
    assert frame["intent"] == "reject" and frame["params"]["object"] == "red_cube"
    words = frame["heard"]["words"]
    assert [w["w"] for w in words] == ["no", "the", "red", "cube"]
    assert all(0 <= w["start"] < w["end"] <= frame["heard"]["duration"] + 0.05 for w in words)


@pytest.mark.parametrize(
    "name, content, message",
    [
        ("../outside.wav", None, "inside the script's folder"),
        ("absent.wav", None, "not found beside the script"),
        ("garbage.wav", b"RIFF\x00\x00junk" * 10, "not a PCM WAV file"),
        ("/etc/passwd.wav", None, "inside the script's folder"),
    ],
)
def test_bad_audio_in_a_script_is_one_line_and_exit_2(tmp_path, name, content, message):
    if content is not None:
        (tmp_path / name).write_bytes(content)
    script = tmp_path / "s.jsonl"
    script.write_text(json.dumps({"speak": name}) + "\n")
    out = studio("run", str(script))
    assert out.returncode == 2
    assert message in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr


def test_a_recognised_turn_keeps_words_timings_and_confidence(recogniser, wavs):
    heard = recogniser.hear(read_wav(speak("go", wavs, *VOICE, lead=0.3)))
    assert heard.text == "go" and heard.confidence >= CONFIDENT
    assert 0.2 < heard.words[0].start < heard.words[0].end <= heard.duration + 0.05


def _spoken_script(folder, recogniser, wavs):
    """The paper's sentence with pointing at the blue cube timed on "this" (a 1 s pause
    first), then the correction "no the red cube", the two confirmations, then "go"."""
    lines = []
    for k, text in enumerate(
        ("robot could you pick this and place it inside the box", "no the red cube", "go")
    ):
        wav = speak(text, wavs, *VOICE, lead=0.3)
        shutil.copy(wav, folder / f"{k}.wav")
        heard = recogniser.hear(read_wav(wav))
        if k == 0:  # the words are placed in time from the recogniser's own timings
            this = next(w for w in heard.words if w.text == "this")
            lines.append({"point": "blue_cube", "t": round(1.0 + (this.start + this.end) / 2, 3)})
            lines.append({"speak": f"{k}.wav", "t": round(1.0 + heard.duration, 3)})
        else:
            lines.append({"speak": f"{k}.wav"})
        if heard.confidence < CONFIDENT:  # "Did you say ...?"
            lines.append({"confirm": True})
        if k == 1:
            lines += [{"confirm": True}, {"confirm": True}]
    return lines


def test_a_session_spoken_from_wav_files_teaches_and_runs_as_its_typed_twin(
    tmp_path, recogniser, wavs
):
    lines = _spoken_script(tmp_path, recogniser, wavs)
    (tmp_path / "spoken.jsonl").write_text("".join(json.dumps(x) + "\n" for x in lines))
    typed = [
        {"point": "blue_cube"},
        {"say": "robot could you pick this and place it inside the box", "t": 1.5},
        {"say": "no the red cube"},
        {"confirm": True},
        {"confirm": True},
        {"say": "go"},
    ]
    (tmp_path / "typed.jsonl").write_text("".join(json.dumps(x) + "\n" for x in typed))
    results = []
    for name in ("spoken", "typed"):
        out = studio("run", str(tmp_path / f"{name}.jsonl"), "--robot", "kinematic")
        assert out.returncode == 0, (name, out.stderr, out.stdout[-2000:])
        results.append(json.loads(out.stdout))
    spoken, typed_result = results
    for key in ("state", "params"):
        assert spoken[key] == typed_result[key]
    assert spoken["params"]["object"] == "red_cube" and spoken["params"]["destination"] == "box"
    heard = [t for t in spoken["transcript"] if t.get("spoken")]
    assert len(heard) == 3 and heard[0]["spoken"]["words"][4]["w"] == "this"


@pytest.mark.parametrize(
    "heard",
    [
        {"words": "pick"},
        {"words": [{"w": "pick", "start": -1, "end": 0.3, "conf": 0.9}]},
        {"words": [{"w": "<script>", "start": 0, "end": 0.3, "conf": 0.9}]},
        {"words": [], "duration": 1e400},
    ],
)
def test_a_recorded_heard_that_is_malformed_is_one_line_and_exit_2(tmp_path, heard):
    script = tmp_path / "r.jsonl"
    script.write_text(json.dumps({"speak": "x.wav", "heard": heard}) + "\n")
    out = studio("run", str(script))
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert "heard" in out.stderr or "'words'" in out.stderr or "number" in out.stderr


def test_a_recorded_spoken_turn_replays_as_heard_without_its_audio(tmp_path):
    heard = {
        "text": "pick the red cube",
        "confidence": 0.9,
        "duration": 1.2,
        "words": [
            {"w": w, "start": 0.2 * i, "end": 0.2 * i + 0.2, "conf": 0.9}
            for i, w in enumerate(["pick", "the", "red", "cube"])
        ],
    }
    script = tmp_path / "r.jsonl"
    script.write_text(json.dumps({"speak": "gone.wav", "heard": heard}) + "\n")
    out = studio("run", str(script), "--robot", "kinematic")
    assert out.returncode == 3, out.stderr  # taught in part: unfinished, not an error
    result = json.loads(out.stdout)
    assert result["state"] == "Confirm"
    assert result["transcript"][0]["spoken"]["words"][2]["w"] == "red"
    assert result["transcript"][1]["text"] == "Do you mean the red cube?"


def test_the_recogniser_is_rebuilt_when_the_scene_changes(tmp_path):
    from studio.speech.recogniser import recogniser_for

    data = json.loads((ROOT / "scenes" / "workbench.json").read_text())
    first = recogniser_for(load_scene("workbench"))
    assert recogniser_for(load_scene("workbench")) is first
    assert "gizmo" not in first.language.words
    data["twins"][0]["name"] = "gizmo"
    (tmp_path / "edited.json").write_text(json.dumps(data))
    edited = recogniser_for(load_scene(tmp_path / "edited.json"))
    assert edited is not first and "gizmo" in edited.language.words
