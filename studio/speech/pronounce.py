"""A pronunciation for every word of the scene's language.

Most words are in the CMU dictionary that ships inside the pocketsphinx wheel.
pocketsphinx 5 has no grapheme-to-phoneme model, so a word missing from it
gets, in order: the pronunciations of the dictionary words it is made of
("pregrasp" = pre + grasp, "hexnut" = hex + nut), else a letter-to-sound rule
(:func:`spell_out`), rough but enough for a word that is also in the grammar.
Scene authors add their own with a ``pronunciations`` dictionary
(word -> ARPAbet string) passed to :func:`dictionary`. The dictionary file is
found without importing pocketsphinx (its package folder, located by importlib).
"""

from __future__ import annotations

import functools
import importlib.util
from collections.abc import Iterable, Mapping
from pathlib import Path


class PronunciationError(RuntimeError):
    """The speech model is not installed (pocketsphinx missing)."""


def model_dir() -> Path:
    """pocketsphinx's bundled US-English model (acoustic model, cmudict, general LM)."""
    spec = importlib.util.find_spec("pocketsphinx")
    if spec is None or spec.origin is None:
        raise PronunciationError("speech needs pocketsphinx>=5.0 (pip install pocketsphinx)")
    return Path(spec.origin).parent / "model" / "en-us"


@functools.cache
def cmudict() -> dict[str, tuple[str, ...]]:
    """word -> its pronunciations (ARPAbet, stress-free), as pocketsphinx ships them."""
    out: dict[str, list[str]] = {}
    with open(model_dir() / "cmudict-en-us.dict", encoding="utf-8") as f:
        for line in f:
            word, _, phones = line.strip().partition(" ")
            out.setdefault(word.split("(")[0], []).append(phones.strip())
    return {w: tuple(p) for w, p in out.items()}


#: Letter-to-sound rules for words in no dictionary: longest spelling first.
_RULES = {
    "tion": "SH AH N", "sion": "ZH AH N", "ough": "AO", "ing": "IH NG", "igh": "AY",
    "ch": "CH", "sh": "SH", "th": "TH", "ph": "F", "ck": "K", "ng": "NG", "qu": "K W",
    "ee": "IY", "ea": "IY", "oo": "UW", "ou": "AW", "ow": "OW", "ai": "EY", "ay": "EY",
    "oi": "OY", "oy": "OY", "er": "ER", "ar": "AA R", "or": "AO R", "ir": "ER", "ur": "ER",
    "a": "AE", "b": "B", "c": "K", "d": "D", "e": "EH", "f": "F", "g": "G", "h": "HH",
    "i": "IH", "j": "JH", "k": "K", "l": "L", "m": "M", "n": "N", "o": "AA", "p": "P",
    "r": "R", "s": "S", "t": "T", "u": "AH", "v": "V", "w": "W", "x": "K S", "y": "IY",
    "z": "Z",
}  # fmt: skip


def spell_out(word: str) -> str:
    """A rule-based pronunciation: greedy longest spelling match, a final silent 'e' dropped."""
    w = word.lower()
    if len(w) > 3 and w.endswith("e") and w[-2] not in "aeiou":
        w = w[:-1]
    phones: list[str] = []
    i = 0
    while i < len(w):
        for n in (4, 3, 2, 1):
            if w[i : i + n] in _RULES:
                phones.append(_RULES[w[i : i + n]])
                i += n
                break
        else:
            i += 1  # a character with no sound (an apostrophe, a digit)
    return " ".join(phones)


def compound(word: str, known: Mapping[str, tuple[str, ...]]) -> str | None:
    """The word as two dictionary words (the longest first part that splits it), or None."""
    for cut in range(len(word) - 2, 1, -1):
        head, tail = word[:cut], word[cut:]
        if head in known and tail in known:
            return f"{known[head][0]} {known[tail][0]}"
    return None


def pronunciations(word: str, extra: Mapping[str, str] | None = None) -> tuple[str, ...]:
    """Every way ``word`` is said: the scene's own, the dictionary's, a compound's, a rule's."""
    if extra and word in extra:
        return (extra[word],)
    known = cmudict()
    if word in known:
        return known[word]
    return (compound(word, known) or spell_out(word),)


def dictionary(words: Iterable[str], extra: Mapping[str, str] | None = None) -> str:
    """A pocketsphinx dictionary (its text format) for exactly these words."""
    lines: list[str] = []
    for word in sorted(set(words)):
        for k, phones in enumerate(pronunciations(word, extra)):
            if phones:
                lines.append(f"{word if k == 0 else f'{word}({k + 1})'} {phones}")
    return "\n".join(lines) + "\n"
