"""pocketsphinx, decoding against the loaded scene's language model.

The only module that imports pocketsphinx, and only when a recogniser is made, so
``studio parse`` without ``--audio`` (and the whole typed studio) never loads it.
One :class:`Recogniser` per scene: its model and dictionary are written to a
private temporary folder when it is built (about a second; the decoder reads them
and the folder is removed), and decoding an utterance then takes a fraction of its length.
"""

from __future__ import annotations

import tempfile
import threading
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from studio.scene import Scene
from studio.speech.audio import RATE
from studio.speech.grammar import SceneLanguage, scene_language
from studio.speech.heard import Heard, Word
from studio.speech.pronounce import dictionary, model_dir

#: pocketsphinx frames are 10 ms.
FRAME = 0.01
NBEST = 5
#: Silence put before and after the audio (seconds); word times are given without it.
PAD = 0.3
#: Standard deviation of the noise floor added (int16 units: about 50 dB below full scale).
DITHER = 100.0


class Recogniser:
    """Speech to :class:`Heard`, in one scene's language."""

    def __init__(self, scene: Scene, pronunciations: Mapping[str, str] | None = None) -> None:
        self.scene = scene
        self.language: SceneLanguage = scene_language(scene)
        self._lock = threading.Lock()
        with tempfile.TemporaryDirectory(prefix="studio-speech-") as name:
            folder = Path(name)  # read once by the decoder, then gone
            (folder / "scene.arpa").write_text(self.language.arpa(), encoding="utf-8")
            (folder / "scene.dict").write_text(
                dictionary(self.language.words, pronunciations), encoding="utf-8"
            )
            self._decoder = _decoder(folder)

    def hear(self, samples: np.ndarray) -> Heard:
        """16 kHz mono int16 samples as what was heard (an empty reading if nothing was)."""
        duration = len(samples) / RATE
        with self._lock:
            d = self._decoder
            d.start_utt()
            d.process_raw(_padded(samples).tobytes(), False, True)
            d.end_utt()
            hyp = d.hyp()
            if hyp is None or not hyp.hypstr.strip():
                return Heard((), 0.0, duration)
            logmath = d.get_logmath()
            d.get_lattice()  # the word posteriors seg() reports come from the lattice
            nbest = _nbest(d)
            words = tuple(_words(d.seg(), logmath))
        confidence = min((w.confidence for w in words), default=0.0)
        return Heard(words, confidence, duration, nbest)


def _padded(samples: np.ndarray) -> np.ndarray:
    """The samples between two short silences, with a faint noise floor: a word that starts at
    sample 0 is otherwise lost (the decoder's noise floor and cepstral mean need a moment of
    background first), and digital silence (synthesised speech, a muted microphone) throws
    off the feature normalisation: measured here, clean espeak-ng speech was understood less
    often than the same speech at 20 dB SNR, until this dither."""
    pad = np.zeros(int(PAD * RATE))
    x = np.concatenate([pad, np.asarray(samples, dtype=np.float64), pad])
    x += np.random.default_rng(0).normal(0.0, DITHER, len(x))
    return np.clip(np.round(x), -32768, 32767).astype(np.int16)


def _decoder(folder: Path) -> Any:
    from pocketsphinx import Config, Decoder  # only here: a typed studio never loads it

    config = Config(
        hmm=str(model_dir() / "en-us"),
        lm=str(folder / "scene.arpa"),
        dict=str(folder / "scene.dict"),
        loglevel="FATAL",
    )
    return Decoder(config)


def _words(segments: Any, logmath: Any) -> list[Word]:
    out = []
    for s in segments:
        if s.word.startswith("<") or s.word.startswith("[") or s.word == "<sil>":
            continue
        text = s.word.split("(")[0]
        conf = min(1.0, max(0.0, float(s.prob)))  # a posterior already, not a log
        start, end = s.start_frame * FRAME - PAD, (s.end_frame + 1) * FRAME - PAD
        out.append(Word(text, max(0.0, start), max(0.0, end), conf))
    return out


def _nbest(d: Any) -> tuple[tuple[str, float], ...]:
    """Distinct readings, best first, each with its share of the n-best's probability (the
    bindings give each hypothesis's score as a probability already)."""
    seen: dict[str, float] = {}
    for i, nb in enumerate(d.nbest()):
        if i >= NBEST * 3 or len(seen) >= NBEST or nb is None:
            break
        text = " ".join(w for w in nb.hypstr.split() if not w.startswith("<"))
        seen.setdefault(text, max(0.0, float(nb.score)))
    total = sum(seen.values())
    return tuple((t, p / total if total > 0 else 0.0) for t, p in seen.items())


_BUILT: dict[str, Recogniser] = {}
_BUILT_LOCK = threading.Lock()
#: Recognisers kept at once (a studio switching between a few scenes builds each once).
KEEP = 4


def recogniser_for(scene: Scene) -> Recogniser:
    """The recogniser of ``scene``, built on first use and again whenever the scene's content
    changes (keyed by its content hash: an edited scene file gets a new language)."""
    key = scene.content_hash
    with _BUILT_LOCK:
        if key not in _BUILT:
            if len(_BUILT) >= KEEP:
                _BUILT.pop(next(iter(_BUILT)))
            _BUILT[key] = Recogniser(scene)
        return _BUILT[key]
