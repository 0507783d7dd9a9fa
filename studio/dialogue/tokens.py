"""Turning raw text into the tokens the grammar reads: safe on any input, bounded in time.

Typed or spoken text may be empty, enormous, in another script, full of emoji or
control characters. Normalising here once (NFKC, lower case, contractions expanded,
at most :data:`MAX_TOKENS` tokens) keeps every later stage simple and fast.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Sequence

from studio.dialogue.lexicon import Phrase
from studio.jsonio import MAX_MAGNITUDE

#: A command longer than this is not a command; the rest is ignored (keeps 10 kB inputs fast).
MAX_TOKENS = 80
#: Characters read at most before tokenising (a token is rarely longer than 20).
MAX_CHARS = MAX_TOKENS * 24

_TOKEN = re.compile(
    r"(?:(?<![\w.,])[-\u2212])?\d+(?:,\d{3}(?![\d,.]))*(?:[.,]\d+)?(?:e[-+]?\d+)?"
    r"(?:st|nd|rd|th)?|[^\W\d_]+(?:'[^\W\d_]+)?|[,.;!?]"
)
#: "1,000" and "12,500,000": commas between groups of three digits (but "0,3" is 0.3).
_THOUSANDS = re.compile(r"^-?[1-9]\d{0,2}(?:,\d{3})+(?:\.\d+)?(?:e[-+]?\d+)?$")
_APOSTROPHES = str.maketrans({"\u2019": "'", "\u2018": "'", "`": "'", "\u00b4": "'"})
_IS_AFTER = frozenset("that it what there here where who he she this".split())
_SUFFIXES = {"re": "are", "m": "am", "ll": "will", "d": "would", "ve": "have"}
#: Contractions typed without their apostrophe ("thats it", "dont drop it").
_BARE_CONTRACTIONS = {
    "thats": ("that", "is"),
    "whats": ("what", "is"),
    "dont": ("do", "not"),
    "doesnt": ("does", "not"),
    "didnt": ("did", "not"),
    "cant": ("can", "not"),
    "im": ("i", "am"),
    "isnt": ("is", "not"),
    "wheres": ("where", "is"),
    "heres": ("here", "is"),
    "theres": ("there", "is"),
    "youre": ("you", "are"),
    "ive": ("i", "have"),
    "wasnt": ("was", "not"),
    "arent": ("are", "not"),
}
#: Chat shorthand, read as the words it stands for ("can u grab it", "gimme the cup").
_SHORTHAND = {
    "u": ("you",),
    "ur": ("your",),
    "gimme": ("give", "me"),
    "lemme": ("let", "me"),
    "wanna": ("want", "to"),
    "gonna": ("going", "to"),
    "gotta": ("have", "to"),
    "pliz": ("please",),
    "tho": ("though",),
    "thru": ("through",),
    "nxt": ("next",),
    "abt": ("about",),
    "w": ("with",),
}
_BARE = {**_BARE_CONTRACTIONS, **_SHORTHAND}
_NEGATED = {"can't": ("can", "not"), "won't": ("will", "not"), "shan't": ("shall", "not")}


def tokenize(text: str) -> list[str]:
    """Lower-case word, number and punctuation tokens; contractions expanded; hyphens split."""
    if not isinstance(text, str):
        return []
    clean = unicodedata.normalize("NFKC", text[:MAX_CHARS]).translate(_APOSTROPHES).lower()
    out: list[str] = []
    for match in _TOKEN.finditer(clean):
        out.extend(_expand(match.group()))
        if len(out) >= MAX_TOKENS:
            break
    return _sided(out[:MAX_TOKENS])


def _sided(tokens: list[str]) -> list[str]:
    """'the left-hand tray', 'the right hand side': a side, not a hand (a hand stays one at the
    end of a phrase: "in my left hand")."""
    out: list[str] = []
    for k, t in enumerate(tokens):
        side = k > 0 and tokens[k - 1] in ("left", "right") and t == "hand"
        if side and k + 1 < len(tokens) and tokens[k + 1].isalpha():
            continue
        out.append(t)
    return out


def _expand(token: str) -> tuple[str, ...]:
    """'that's' -> ('that', 'is'); "don't" -> ('do', 'not'); "robot's" -> ('robot',)."""
    if "'" not in token:
        return _BARE.get(token, (token,))
    if token in _NEGATED:
        return _NEGATED[token]
    base, suffix = token.split("'", 1)
    if suffix == "t" and base.endswith("n"):
        return (base[:-1], "not")
    if suffix == "s":
        return (base, "is") if base in _IS_AFTER else ((base, "us") if base == "let" else (base,))
    if suffix in _SUFFIXES:
        return (base, _SUFFIXES[suffix])
    return (base + suffix,)


def number(token: str) -> float | None:
    """A digit token as a float ('0,3' is 0.3 as many people type it), else None."""
    if not token.lstrip("-\u2212")[:1].isdigit():
        return None
    digits = re.sub(r"(st|nd|rd|th)$", "", token).replace("\u2212", "-")
    if _THOUSANDS.match(digits):
        digits = digits.replace(",", "")  # "1,000 N" is a thousand
    try:
        value = float(digits.replace(",", "."))
    except ValueError:
        return None
    # "1 followed by 400 zeros" is infinity as a float: keep it a (huge) finite number, so
    # the slot that reads it can bound it and say so, and no output JSON holds Infinity.
    return max(-MAX_MAGNITUDE, min(value, MAX_MAGNITUDE))


def match_at(tokens: Sequence[str], i: int, options: Sequence[Phrase]) -> Phrase | None:
    """The first (longest, as :func:`lexicon.phrases` sorts them) phrase that starts at ``i``.

    A tuple of phrases is indexed once by first word (the lexicon's lists are module tuples), so
    a look-up tries only the phrases that can start there; a list is scanned."""
    index = _index(options) if isinstance(options, tuple) else None
    if index is not None:
        if i >= len(tokens):
            return None
        options = index.get(tokens[i], ())
    for phrase in options:
        if tuple(tokens[i : i + len(phrase)]) == phrase:
            return phrase
    return None


_INDEXES: dict[int, tuple[Sequence[Phrase], dict[str, tuple[Phrase, ...]] | None]] = {}


def _index(options: Sequence[Phrase]) -> dict[str, tuple[Phrase, ...]] | None:
    """The phrases by first word, in their order (None when a phrase is empty: it fits anywhere)."""
    found = _INDEXES.get(id(options))
    if found is not None and found[0] is options:
        return found[1]
    if len(_INDEXES) > 4096:  # tuples built on the fly: do not keep them all alive
        _INDEXES.clear()
    index: dict[str, list[Phrase]] | None = {}
    for phrase in options:
        if not phrase:
            index = None
            break
        index.setdefault(phrase[0], []).append(phrase)  # type: ignore[union-attr]
    frozen = None if index is None else {k: tuple(v) for k, v in index.items()}
    _INDEXES[id(options)] = (options, frozen)
    return frozen


def remove_phrases(
    tokens: Sequence[str],
    options: Sequence[Phrase],
    keep: frozenset[str] = frozenset(),
    protected: Sequence[Phrase] = (),
) -> list[str]:
    """Drop every occurrence of the phrases (greedy, left to right); words in ``keep`` survive,
    and so do the ``protected`` phrases whole ("nearest the robot" keeps its "robot")."""
    out: list[str] = []
    i = 0
    while i < len(tokens):
        kept = match_at(tokens, i, protected) if protected else None
        if kept is not None:
            out.extend(kept)
            i += len(kept)
            continue
        phrase = match_at(tokens, i, options)
        if phrase is not None and not (len(phrase) == 1 and phrase[0] in keep):
            i += len(phrase)
        else:
            out.append(tokens[i])
            i += 1
    return out
