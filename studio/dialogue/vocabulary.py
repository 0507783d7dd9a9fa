"""The words of one scene: what its twins are called, their colours, and typo repair.

Built once per :class:`~studio.scene.Scene` (so a turn pays only look-ups): every name and
synonym of every twin becomes a noun phrase (multi-word ones too, plus plurals, a
joined spelling and each distinctive word on its own at a lower score, so "the remote"
finds a "remote control"). Typos are repaired with rapidfuzz against this scene's
words and the fixed lexicon, conservatively: only tokens the grammar does not know,
only within one edit (two for long words), and not at all when most of the utterance
is unknown (another language should stay unknown, not be "corrected" into commands).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from itertools import chain

from rapidfuzz import process
from rapidfuzz.distance import OSA

from studio.dialogue import lexicon as lx
from studio.dialogue.relations import REGISTRY
from studio.dialogue.tokens import tokenize
from studio.scene import Scene

#: A word that is only part of a multi-word name fits less well than the whole name.
PARTIAL_NOUN = 0.8
JOINED_NOUN = 0.95


def plurals(word: str) -> tuple[str, ...]:
    """English plurals good enough for object names: cube->cubes, box->boxes, battery->batteries."""
    if word.endswith(("s", "x", "z", "ch", "sh")):
        return (word + "es",)
    if word.endswith("y") and len(word) > 2 and word[-2] not in "aeiou":
        return (word[:-1] + "ies",)
    if word.endswith("f"):
        return (word + "s", word[:-1] + "ves")
    return (word + "s",)


def colour_words(colour: str | None) -> frozenset[str]:
    """A twin's colour as the words a person may use for it ('gray' and 'grey' alike)."""
    if not colour:
        return frozenset()
    words = set(tokenize(colour))
    words |= {lx.COLOUR_ALIASES.get(w, w) for w in words}
    return frozenset(words)


class Vocabulary:
    """Scene nouns and colours, and the set of words the grammar understands."""

    def __init__(self, scene: Scene, extra_words: frozenset[str] = frozenset()) -> None:
        self.scene = scene
        self.nouns: dict[tuple[str, ...], dict[str, float]] = {}
        for twin in scene.twins:
            for noun in twin.nouns:
                self._add_noun(twin.id, tuple(tokenize(noun)))
        self.max_noun_len = max((len(p) for p in self.nouns), default=1)
        #: part nouns -> {(twin id, part id)}: "lower drawer" -> {("desk", "lower_drawer")}
        self.parts: dict[tuple[str, ...], set[tuple[str, str]]] = {}
        heads: dict[tuple[str, ...], set[tuple[str, str]]] = {}
        for twin in scene.twins:
            for part in twin.parts:
                for noun in part.nouns:
                    words = tuple(tokenize(noun))
                    for form in (words, words[:-1] + plurals(words[-1])[:1]):
                        self.parts.setdefault(form, set()).add((twin.id, part.id))
                    if len(words) > 1:  # "the drawer": one of the drawers
                        heads.setdefault(words[-1:], set()).add((twin.id, part.id))
        for form, pairs in heads.items():
            self.parts.setdefault(form, pairs)  # a part named just "end" wins over "near end"
        self.colours = {
            t.id: frozenset(chain.from_iterable(colour_words(c) for c in t.colors))
            for t in scene.twins
        }
        scene_colours = frozenset(chain.from_iterable(self.colours.values()))
        self.colour_vocabulary = lx.COLOURS | scene_colours
        noun_words = frozenset(chain.from_iterable(self.nouns)) | frozenset(
            chain.from_iterable(self.parts)
        )
        self.targets = _ordered(noun_words, scene_colours, _lexicon_content_words())
        self.known = (
            frozenset(self.targets)
            | lx.FUNCTION_WORDS
            | _lexicon_all_words()
            | lx.COLOURS
            | extra_words
        )
        self._corrections: dict[str, str] = {}

    def _add_noun(self, twin_id: str, words: tuple[str, ...]) -> None:
        if not words:
            return
        self._put(words, twin_id, 1.0)
        for plural in plurals(words[-1]):
            self._put(words[:-1] + (plural,), twin_id, 1.0)
        if len(words) > 1:
            self._put(("".join(words),), twin_id, JOINED_NOUN)
            for w in words:
                if len(w) >= 3 and w not in lx.COLOURS and w not in lx.FUNCTION_WORDS:
                    for form in (w, *plurals(w)):
                        self._put((form,), twin_id, PARTIAL_NOUN)

    def _put(self, phrase: tuple[str, ...], twin_id: str, score: float) -> None:
        fits = self.nouns.setdefault(phrase, {})
        fits[twin_id] = max(score, fits.get(twin_id, 0.0))

    def noun_at(self, tokens: Sequence[str], i: int) -> tuple[int, dict[str, float]] | None:
        """The longest scene noun starting at token ``i``: (its length, {twin id: fit})."""
        for n in range(min(self.max_noun_len, len(tokens) - i), 0, -1):
            fits = self.nouns.get(tuple(tokens[i : i + n]))
            if fits:
                return n, fits
        return None

    def part_at(self, tokens: Sequence[str], i: int) -> tuple[int, set[tuple[str, str]]] | None:
        """The longest declared part noun at token ``i``: (its length, {(twin id, part id)})."""
        for n in range(min(4, len(tokens) - i), 0, -1):
            found = self.parts.get(tuple(tokens[i : i + n]))
            if found:
                return n, found
        return None

    def english(self, word: str) -> bool:
        """A word of this scene, of the grammar or of everyday English: never "repaired"."""
        return word in self.known or word in lx.ENGLISH

    def is_noun(self, word: str) -> bool:
        return (word,) in self.nouns

    def repair(self, tokens: list[str]) -> list[str]:
        """Tokens with typos repaired, or unchanged when the text does not look like English."""
        words = [t for t in tokens if t[:1].isalpha()]
        unknown = [t for t in words if not self.english(t)]
        if not unknown or (len(words) > 2 and len(unknown) * 2 > len(words)):
            return tokens
        return [self.correct(t) if t in unknown and t not in lx.FOREIGN else t for t in tokens]

    def foreign(self, tokens: list[str]) -> bool:
        """Mostly words no English command or this scene uses: another language, or noise."""
        words = [t for t in tokens if t[:1].isalpha()]
        unknown = sum(1 for t in words if not self.english(t))
        marked = any(t in lx.FOREIGN and not self.english(t) for t in words)
        # three unknown words of five are another language; with a word of one ("hola",
        # "prends l'orange") so is a short utterance, while "apple bitte" is still English
        return (len(words) >= 3 or marked) and unknown * 2 > len(words)

    def correct(self, token: str) -> str:
        """The nearest known word within a small edit distance, else the token itself."""
        if token in self._corrections:
            return self._corrections[token]
        fixed = token
        if len(token) >= 3 and token.isalpha():
            limit = 2 if len(token) >= 8 else 1
            found = process.extractOne(token, self.targets, scorer=OSA.distance, score_cutoff=limit)
            if found is not None and (len(token) >= 5 or found[0][0] == token[0]):
                fixed = found[0]
        if len(self._corrections) < 10_000:
            self._corrections[token] = fixed
        return fixed


def _ordered(*groups: Iterable[str]) -> tuple[str, ...]:
    """Correction targets, scene words first (they win ties), each once, at least 3 letters."""
    seen: dict[str, None] = {}
    for group in groups:
        for w in sorted(group):
            if len(w) >= 3 and w.isalpha():
                seen.setdefault(w, None)
    return tuple(seen)


def _lexicon_content_words() -> frozenset[str]:
    """Lexicon words worth repairing a typo into (verbs, adverbs, units, adjectives)."""
    return frozenset(
        chain(
            lx.PICK_VERBS,
            lx.PLACE_VERBS,
            lx.GIVE_VERBS,
            lx.GENTLE,
            lx.FIRM,
            lx.SIZES,
            lx.SHAPES,
            REGISTRY.extremes,
            lx.ORDINALS,
            lx.LENGTH_UNITS,
            lx.FORCE_UNITS,
            lx.FORCE_WORDS,
            lx.LIFT_WORDS,
            lx.GENERIC_HEADS,
            (
                "above",
                "between",
                "side",
                "inside",
                "into",
                "onto",
                "please",
                "there",
                "here",
                "undo",
                "reset",
                "help",
                "status",
                "stop",
                "yes",
                "yeah",
                "correct",
                "wrong",
                "exactly",
                "execute",
                "proceed",
                "forget",
                "newtons",
                "gently",
                "carefully",
                "the",
                "this",
                "that",
                "then",
                "drop",
                "place",
                "pregrasp",
                "postgrasp",
                "grasp",
                "destination",
            ),
        )
    )


def _lexicon_all_words() -> frozenset[str]:
    """Every word of every lexicon phrase: understood as is, never corrected."""
    groups: list[Iterable[tuple[str, ...]]] = [
        lx.FILLERS,
        lx.CONFIRM,
        lx.WEAK_CONFIRM,
        lx.REJECT,
        lx.DEST_PREPS,
        lx.SOURCE_PREPS,
        lx.PLACE_DEIXIS,
        lx.PERSON_WORDS,
        lx.ROBOT_WORDS,
        lx.POSE_LEADS,
        *lx.COMMANDS.values(),
        *lx.APPROACHES.values(),
        *lx.POSE_LABELS.values(),
        (p for p, _ in REGISTRY.relations),
        (p for p, _ in REGISTRY.positions),
        REGISTRY.phrases_of(2),
    ]
    words = set(chain.from_iterable(chain.from_iterable(groups)))
    words |= (
        set(lx.NUMBER_WORDS) | lx.DETERMINERS | lx.OBJECT_PRONOUNS | lx.PARTICLES | lx.NEGATIONS
    )
    words |= lx.SUBJECT_VERBS | lx.CRUSH_WORDS | lx.TOO | lx.INTENSIFIERS | set(lx.LEADING_COMMANDS)
    words |= _lexicon_content_words() | REGISTRY.words()
    return frozenset(words)
