"""Audio in: a WAV file or raw samples, checked and brought to 16 kHz mono 16-bit.

The recogniser's acoustic model is 16 kHz. Browsers record at 44.1 or 48 kHz and
``espeak-ng`` writes 22.05 kHz, so audio is resampled here (linear interpolation
after a box low-pass: good enough for speech, no extra dependency). Anything that is
not a readable PCM WAV of reasonable length is an :class:`AudioError` with one line.
"""

from __future__ import annotations

import io
import wave
from pathlib import Path

import numpy as np

RATE = 16000
#: Longest utterance accepted (seconds): a push-to-talk turn, not a lecture.
MAX_SECONDS = 30.0
MAX_BYTES = 8 * 1024 * 1024
#: Audio whose loudest sample stays under this (int16 units, 1 % of full scale, -40 dBFS) is
#: silence: a muted or absent microphone, not speech too quiet to hear.
SILENT_PEAK = 328


class AudioError(ValueError):
    """Audio that cannot be heard: the message is one line, fit to show the person."""


def read_wav(path: str | Path) -> np.ndarray:
    """A WAV file's samples as 16 kHz mono int16."""
    p = Path(path)
    try:
        if p.stat().st_size > MAX_BYTES:
            raise AudioError(f"{p.name}: longer than {MAX_SECONDS:g} s of audio")
        data = p.read_bytes()
    except OSError as exc:
        raise AudioError(f"{p.name}: cannot read ({exc.strerror or exc})") from None
    return wav_samples(data, p.name)


def wav_samples(data: bytes, name: str = "audio") -> np.ndarray:
    """WAV bytes (8/16/32-bit PCM, any rate, any channels) as 16 kHz mono int16."""
    if len(data) > MAX_BYTES:
        raise AudioError(f"{name}: longer than {MAX_SECONDS:g} s of audio")
    try:
        with wave.open(io.BytesIO(data)) as w:
            width, channels, rate = w.getsampwidth(), w.getnchannels(), w.getframerate()
            frames = w.readframes(w.getnframes())
    except (wave.Error, EOFError, ValueError) as exc:
        raise AudioError(f"{name}: not a PCM WAV file ({exc})") from None
    if width not in (1, 2, 4) or channels < 1 or not 8000 <= rate <= 96000:
        raise AudioError(f"{name}: unsupported WAV ({width * 8}-bit, {channels} ch, {rate} Hz)")
    dtype = {1: np.uint8, 2: np.int16, 4: np.int32}[width]
    x = np.frombuffer(frames[: len(frames) // (width * channels) * width * channels], dtype)
    x = x.astype(np.float64)
    if width == 1:
        x = (x - 128.0) * 256.0
    elif width == 4:
        x /= 65536.0
    return to_16k(x.reshape(-1, channels).mean(axis=1), rate, name)


def to_16k(x: np.ndarray, rate: int, name: str = "audio") -> np.ndarray:
    """Mono float samples at ``rate`` as 16 kHz int16 (low-passed, then interpolated)."""
    if not np.all(np.isfinite(x)):
        raise AudioError(f"{name}: the samples are not numbers")
    seconds = len(x) / rate
    if seconds > MAX_SECONDS:
        raise AudioError(f"{name}: {seconds:.0f} s is longer than {MAX_SECONDS:g} s")
    if seconds < 0.1:
        raise AudioError(f"{name}: too short to hold a word ({seconds * 1000:.0f} ms)")
    if rate != RATE:
        k = max(1, round(rate / RATE))
        if k > 1:
            x = np.convolve(x, np.ones(k) / k, mode="same")
        t = np.arange(0, len(x) / rate, 1 / RATE)
        x = np.interp(t, np.arange(len(x)) / rate, x)
    return np.clip(np.round(x), -32768, 32767).astype(np.int16)


def require_sound(samples: np.ndarray, name: str = "audio") -> np.ndarray:
    """The samples, unless they are silence (a push-to-talk with the microphone muted)."""
    if len(samples) == 0 or int(np.max(np.abs(samples.astype(np.int32)))) < SILENT_PEAK:
        raise AudioError(f"{name} is silent (is the microphone muted?)")
    return samples
