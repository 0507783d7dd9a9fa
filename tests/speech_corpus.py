"""A speech corpus made here: sentences spoken by espeak-ng, with sox noise at a set SNR.

Nothing is downloaded: Debian's espeak-ng speaks each sentence (several voices and
speeds), sox brings it to 16 kHz mono 16-bit and mixes in pink noise scaled to the
signal-to-noise ratio asked for. WAVs are cached by content in the folder given, so a
test session makes each one once. Missing tools fail loudly (:class:`ToolMissing`).
"""

from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
import wave
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SESSIONS = ROOT / "tests" / "data" / "sessions"
NLU = ROOT / "tests" / "data" / "nlu"
#: (espeak-ng voice, words a minute): two accents, two registers, two speeds.
VOICES = (("en-us", 150), ("en-us+f3", 175), ("en-gb", 165), ("en-us+m3", 135))


class ToolMissing(RuntimeError):
    pass


def require_tools() -> None:
    """espeak-ng and sox, or a message that says what to install."""
    missing = [t for t in ("espeak-ng", "sox") if shutil.which(t) is None]
    if missing:
        raise ToolMissing(
            f"the speech tests need {' and '.join(missing)}: apt-get install espeak-ng sox"
        )


def _run(cmd: list[str]) -> None:
    subprocess.run(cmd, check=True, capture_output=True, timeout=60)


def speak(text: str, folder: Path, voice: str = "en-us", wpm: int = 150, snr: float | None = None,
          lead: float = 0.0) -> Path:  # fmt: skip
    """``text`` spoken as a 16 kHz mono WAV (``lead`` seconds of silence first), cached."""
    require_tools()
    key = hashlib.sha1(json.dumps([text, voice, wpm, snr, lead]).encode()).hexdigest()[:16]
    out = folder / f"{key}.wav"
    if out.exists():
        return out
    folder.mkdir(parents=True, exist_ok=True)
    raw, clean = folder / f"{key}.espeak.wav", folder / f"{key}.clean.wav"
    _run(["espeak-ng", "-v", voice, "-s", str(wpm), "-w", str(raw), text])
    _run(
        ["sox", str(raw), "-r", "16000", "-c", "1", "-b", "16", str(clean), "pad", f"{lead:g}", "0"]
    )
    if snr is None:
        clean.replace(out)
    else:
        _noisy(clean, out, snr, key)
    raw.unlink(missing_ok=True)
    clean.unlink(missing_ok=True)
    return out


def samples(path: Path) -> np.ndarray:
    with wave.open(str(path)) as w:
        return np.frombuffer(w.readframes(w.getnframes()), np.int16)


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(x.astype(np.float64) ** 2))) or 1.0


def _noisy(clean: Path, out: Path, snr: float, key: str) -> None:
    """sox's pink noise mixed in at ``snr`` dB below the speech (RMS over the voiced part)."""
    x = samples(clean)
    seconds = len(x) / 16000
    noise = clean.with_suffix(".noise.wav")
    seed = int(key[:6], 16) % 10000
    _run(["sox", "-R", "-n", "-r", "16000", "-c", "1", "-b", "16", str(noise), "synth",
          f"{seconds:.3f}", "pinknoise", "vol", "0.3"])  # fmt: skip
    voiced = x[np.abs(x) > 0.05 * np.abs(x).max()] if x.any() else x
    gain = _rms(voiced) / (_rms(samples(noise)) * 10 ** (snr / 20))
    _run(["sox", "-m", "-v", "1", str(clean), "-v", f"{gain:.6f}", str(noise), str(out)])
    noise.unlink(missing_ok=True)
    del seed


def session_utterances() -> list[tuple[str, str]]:
    """(text, scene) of every 'say' line of every scripted session that is English words."""
    out = []
    for script in sorted(SESSIONS.glob("*.jsonl")):
        spec = json.loads(script.with_suffix("").with_suffix(".expected.json").read_text())
        for line in script.read_text().splitlines():
            said = json.loads(line).get("say") if line.strip() else None
            if isinstance(said, str) and said.strip():
                out.append((said, str(ROOT / spec["scene"])))
    return out


def nlu_sample(every: int) -> list[tuple[str, str]]:
    """Every ``every``-th line of each NLU set, as (text, scene)."""
    out = []
    for path in sorted(NLU.glob("*.jsonl")):
        rows = [json.loads(x) for x in path.read_text().splitlines() if x.strip()]
        out.extend((r["text"], str(ROOT / r["scene"])) for r in rows[::every])
    return out


def voiced(items: list[tuple[str, str]]) -> Iterator[tuple[str, str, str, int]]:
    """Each item with a voice and speed, taking turns through :data:`VOICES`."""
    for k, (text, scene) in enumerate(items):
        voice, wpm = VOICES[k % len(VOICES)]
        yield text, scene, voice, wpm


def word_errors(ref: list[str], hyp: list[str]) -> int:
    """Levenshtein distance over words (substitutions, insertions, deletions)."""
    row = list(range(len(hyp) + 1))
    for i, r in enumerate(ref, 1):
        prev, row[0] = row[0], i
        for j, h in enumerate(hyp, 1):
            prev, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, prev + (r != h))
    return row[-1]


def _acts_otherwise(spoken: dict[str, Any], typed: dict[str, Any]) -> bool:
    """Whether acting on the spoken frame would do something the typed one would not: another
    intent, or a parameter set to another value. A parameter the spoken frame leaves out is
    not a wrong move: the dialogue asks for it (Request), as it would of a typed sentence."""
    if spoken["intent"] != typed["intent"]:
        return True
    said, meant = spoken.get("params") or {}, typed.get("params") or {}
    return any(v is not None and v != meant.get(k) for k, v in said.items())


def measure(items: list[tuple[str, str]], snr: float | None, folder: Path) -> dict[str, Any]:
    """Speak each in-vocabulary item, recognise it, and compare its frame with the typed one.

    A frame that differs is a *question* when the studio would ask (the reading is doubtful,
    not understood, or only leaves out what the dialogue then requests) and a *wrong move*
    when acting on it would do something else (another intent, or a parameter set to another
    value); ``at_once`` counts the
    frames that agree and are acted on without "Did you say ...?" first."""
    import time

    from studio.cli.parse import program_frame
    from studio.dialogue.language import LanguageModel
    from studio.dialogue.tokens import tokenize
    from studio.scene import load_scene
    from studio.speech.audio import read_wav
    from studio.speech.listening import CONFIDENT
    from studio.speech.recogniser import Recogniser

    models: dict[str, tuple[Recogniser, LanguageModel]] = {}
    n = same = at_once = asked = wrong = errors = words = 0
    wrong_lines: list[str] = []
    decode = audio = 0.0
    for text, scene, voice, wpm in voiced(items):
        if scene not in models:
            loaded = load_scene(scene)
            models[scene] = (Recogniser(loaded), LanguageModel(loaded))
        rec, lm = models[scene]
        ref = [t for t in tokenize(text) if t[:1].isalpha()]
        if not ref or any(t not in rec.language.words for t in ref):
            continue  # a typo, a digit or another language: not something one can say
        x = read_wav(speak(text, folder, voice, wpm, snr, lead=0.3))
        t0 = time.perf_counter()
        heard = rec.hear(x)
        decode += time.perf_counter() - t0
        audio += heard.duration
        typed = program_frame(lm.understand_moves(text), lm)
        spoken = program_frame(lm.understand_moves(heard.text), lm)
        n += 1
        errors += word_errors(ref, heard.text.split())
        words += len(ref)
        doubtful = heard.confidence < CONFIDENT or spoken["intent"] == "unknown"
        if spoken == typed:
            same += 1
            at_once += not doubtful
        elif (
            heard.confidence < CONFIDENT
            or spoken["intent"] == "unknown"
            or not _acts_otherwise(spoken, typed)
        ):
            asked += 1  # doubtful, not understood, or only missing what the dialogue then asks
        else:
            wrong += 1
            wrong_lines.append(f"{text!r} heard as {heard.text!r} ({heard.confidence:.2f})")
    return {
        "n": n, "agree": same / max(n, 1), "at_once": at_once / max(n, 1), "asked": asked / max(n, 1),
        "wrong": wrong / max(n, 1), "wer": errors / max(words, 1), "rtf": decode / max(audio, 1e-9), "wrong_lines": wrong_lines,
    }  # fmt: skip
