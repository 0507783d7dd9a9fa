"""The scene's spoken language: its words, sentences made from them, and a trigram model.

pocketsphinx's acoustic model is weak on its own (its general English model heard
"pick up the red cube" as "and you" on speech synthesised here), so what it listens
for is a language model of the words a person can use in this scene: sentences
generated from the dialogue's lexicon (its verbs, prepositions, confirmations,
commands) and the loaded scene's names, colours and parts, counted as a backoff
trigram, with every scene and lexicon word also a unigram so that an order never
generated can still be heard. Regenerated for each scene (:func:`scene_language`).

Measured here, and rejected: a JSGF grammar of the same moves (pocketsphinx copies a
rule into every place it is used: 300 000 arcs, slower than real time) and sentences
sampled evenly from that grammar (16 % frame agreement, against 40 % for these).
Nothing here imports pocketsphinx.
"""

from __future__ import annotations

import random
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from itertools import chain

from studio.dialogue import lexicon as lx
from studio.dialogue.relations import REGISTRY
from studio.dialogue.tokens import tokenize
from studio.dialogue.vocabulary import plurals
from studio.scene import Scene
from studio.speech.ngram import arpa

#: Sentences generated per scene: enough for every name to meet every verb and preposition.
SENTENCES = 6000


@dataclass(frozen=True)
class SceneLanguage:
    """The words of one scene's spoken language and the sentences its model is counted from."""

    words: frozenset[str]
    sentences: tuple[tuple[str, ...], ...]

    def arpa(self) -> str:
        """The trigram model in ARPA text form (what pocketsphinx's ``lm`` option reads)."""
        return arpa(self.sentences, self.words)


def _words(p: Iterable[tuple[str, ...]]) -> list[str]:
    return [" ".join(x) for x in p]


def _lexicon_words() -> set[str]:
    """Every single word of the lexicon's phrases and word lists."""
    groups: list[Iterable[tuple[str, ...]]] = [
        lx.FILLERS, lx.CONFIRM, lx.WEAK_CONFIRM, lx.REJECT, lx.DEST_PREPS, lx.SOURCE_PREPS,
        lx.PLACE_DEIXIS, lx.PERSON_WORDS, lx.ROBOT_WORDS, lx.POSE_LEADS, lx.HELP_CUES,
        lx.STATUS_CUES, *lx.COMMANDS.values(), *lx.APPROACHES.values(), *lx.POSE_LABELS.values(),
        (p for p, _ in REGISTRY.relations), (p for p, _ in REGISTRY.positions),
    ]  # fmt: skip
    words = set(chain.from_iterable(chain.from_iterable(groups)))
    words |= set(lx.NUMBER_WORDS) | lx.DETERMINERS | lx.OBJECT_PRONOUNS | lx.PARTICLES
    words |= lx.PICK_VERBS | lx.PLACE_VERBS | lx.GIVE_VERBS | lx.DROP_VERBS | lx.RELEASE_VERBS
    words |= lx.GENTLE | lx.FIRM | lx.CAREFUL | lx.COLOURS | lx.FUNCTION_WORDS | lx.NEGATIONS
    words |= set(lx.LENGTH_UNITS) | lx.FORCE_UNITS | lx.FORCE_WORDS | lx.LIFT_WORDS
    words |= set(lx.SIZES) | set(lx.SHAPES) | set(REGISTRY.extremes) | set(lx.ORDINALS)
    words |= REGISTRY.words() | REGISTRY.part_words | set(REGISTRY.sides)
    return {w for w in words if w.isalpha()}


class _Phrases:
    """The scene's noun phrases, by role, as text."""

    def __init__(self, scene: Scene) -> None:
        self.objects: list[str] = []
        self.places: list[str] = []
        for twin in scene.twins:
            colours = [w for c in twin.colors for w in tokenize(c)]
            for noun in twin.nouns:
                n = " ".join(tokenize(noun))
                forms = [n, *(f"{c} {n}" for c in colours)]
                (self.objects if twin.graspable else self.places).extend(forms)
            owner = " ".join(tokenize(twin.name))
            for part in twin.parts:
                for noun in part.nouns:
                    p = " ".join(tokenize(noun))
                    self.places.extend((p, f"{p} of the {owner}"))
        self.objects = self.objects or ["cube"]
        self.places = self.places or ["table"]
        heads = [tokenize(t.name) for t in scene.twins if t.graspable]
        self.plurals = [" ".join([*w[:-1], plurals(w[-1])[0]]) for w in heads if w] or ["cubes"]


def scene_language(scene: Scene, n: int = SENTENCES) -> SceneLanguage:
    """The words and the generated sentences of ``scene`` (deterministic: seeded by its name)."""
    rng = random.Random(scene.name)
    ph = _Phrases(scene)
    sentences = [tuple(s.split()) for s in _fixed_sentences()]
    sentences += [tuple(_sentence(rng, ph).split()) for _ in range(n)]
    words = _lexicon_words() | {w for s in sentences for w in s}
    return SceneLanguage(frozenset(w for w in words if w.isalpha()), tuple(sentences))


def _fixed_sentences() -> Iterator[str]:
    """Every command, confirmation and rejection phrase of the lexicon, said alone."""
    for group in (lx.CONFIRM, lx.WEAK_CONFIRM, lx.REJECT, lx.HELP_CUES, lx.STATUS_CUES,
                  *lx.COMMANDS.values()):  # fmt: skip
        yield from _words(group)
    for label in lx.POSE_LABELS.values():
        for lead in _words(lx.POSE_LEADS[:4]):
            yield from (f"{lead} {p}" for p in _words(label))


def _pick(rng: random.Random, items: Iterable[str]) -> str:
    seq = sorted(items) if isinstance(items, (set, frozenset)) else list(items)
    return seq[rng.randrange(len(seq))]


def _sentence(rng: random.Random, ph: _Phrases) -> str:
    """One made-up command: a filler, a verb, an object, a destination, how."""
    det = _pick(rng, ("the", "the", "the", "this", "that", "a"))
    obj = _pick(rng, (f"{det} {_pick(rng, ph.objects)}", "this", "that", "this one", "it"))
    dest = _destination(rng, ph)
    lead = _pick(rng, ("", "", "", *_words(lx.FILLERS[:40])))
    kind = rng.randrange(9)
    if kind <= 2:
        verb = _pick(rng, lx.PICK_VERBS)
        up = _pick(rng, ("", "up")) if verb == "pick" else ""
        body = f"{verb} {up} {obj}"
        if rng.random() < 0.6:
            body += f" and {_pick(rng, lx.PLACE_VERBS)} it {dest}"
    elif kind <= 4:
        body = f"{_pick(rng, lx.PLACE_VERBS)} {obj} {dest}"
    elif kind == 5:
        thing = _pick(rng, ph.objects)
        body = _pick(rng, (f"{_pick(rng, ('put', 'place'))} it {dest}", dest, f"no {dest}",
                           f"not that one the {thing}", f"no the {thing}", f"the {thing}"))  # fmt: skip
    elif kind == 6:
        body = f"{_pick(rng, lx.GIVE_VERBS)} me {obj}"
    elif kind == 7:
        body = _how(rng, obj)
    else:
        many = _pick(rng, ("both", "all the", "the two"))
        body = f"{_pick(rng, ('put', 'place'))} {many} {_pick(rng, ph.plurals)} {dest}"
    tail = _pick(rng, ("", "", "", "", "and go", "gently", "please", "then go", "carefully"))
    return " ".join(f"{lead} {body} {tail}".split())


def _destination(rng: random.Random, ph: _Phrases) -> str:
    prep = _pick(rng, ("in", "into", "on", "onto", "inside", "in", "on", "to", "next to", "under"))
    kind = rng.randrange(6)
    if kind == 0:
        return _pick(rng, ("there", "here", "over there", "in there", "to me", "in my hand"))
    if kind == 1:
        rel = _pick(rng, _words(p for p, _ in REGISTRY.relations))
        return f"{rel} the {_pick(rng, ph.objects + ph.places)}"
    return f"{prep} the {_pick(rng, ph.places)}"


def _how(rng: random.Random, obj: str) -> str:
    n = _pick(rng, [w for w in lx.NUMBER_WORDS if w.isalpha()][:25])
    return _pick(rng, (
        f"grip it with {n} newtons", f"hold {obj} {_pick(rng, lx.GENTLE | lx.FIRM)}",
        f"lift it {n} centimeters", "drop it", "place it gently",
        f"grab {obj} {_pick(rng, _words(lx.APPROACHES['above']))}",
        f"pick {obj} from the side", f"squeeze it {_pick(rng, ('gently', 'hard', 'firmly'))}",
    ))  # fmt: skip
