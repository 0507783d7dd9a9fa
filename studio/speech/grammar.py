"""The scene's spoken language: a JSGF grammar made from the lexicon and the loaded scene.

pocketsphinx's acoustic model is weak on its own (its general English model heard
"pick up the red cube" as "and you" on synthesised speech here) but accurate when
the language is small, so what a person may say is a grammar: every command,
confirmation and correction phrase of the dialogue's lexicon, and teaching moves
(verb, object, destination, how) over the scene's names, colours, sizes and parts.
An n-gram made from generated sentences was measured first and agreed with typed
frames on 40 % of the corpus against the grammar's 90 %: free word order costs more
than it gains. Speech outside the grammar is forced onto the nearest sentence in it,
which is why the recogniser scores each reading against a phone loop
(:mod:`studio.speech.recogniser`). Nothing here imports pocketsphinx.
"""

from __future__ import annotations

import random
import re
from collections.abc import Iterable
from dataclasses import dataclass
from itertools import chain

from studio.dialogue import lexicon as lx
from studio.dialogue.tokens import tokenize
from studio.dialogue.vocabulary import plurals
from studio.scene import Scene
from studio.speech import ngram

Phrase = tuple[str, ...]

#: Fillers and leads a move may start with (the lexicon's, where they are words).
LEADS = (
    "please", "robot", "hey", "hey robot", "hello robot", "ok", "okay", "so", "now", "and", "then",
    "and then", "well", "alright", "just", "could you", "can you", "would you", "will you",
    "could you please", "can you please", "robot could you", "robot can you", "robot please",
    "i want you to", "i would like you to", "now please", "ok now", "next",
)  # fmt: skip
TAILS = (
    "please", "and go", "then go", "and then go", "and do it", "for me", "for me please", "now",
    "thanks", "thank you", "go", "and run it",
)  # fmt: skip
DETERMINERS = ("the", "a", "this", "that", "my", "your", "an")
HOW_TAILS = ("from above", "from the top", "from the side", "straight down", "from overhead")
#: Sentences sampled from the grammar to count its trigram model from.
SENTENCES = 30000
NUMBER_WORDS = tuple(w for w in lx.NUMBER_WORDS if w.isalpha())


@dataclass(frozen=True)
class SceneGrammar:
    """A JSGF grammar and its words for one scene (rebuilt for every scene)."""

    jsgf: str
    words: frozenset[str]
    rules: dict[str, str]

    def sentences(self, n: int = SENTENCES) -> list[tuple[str, ...]]:
        """``n`` sentences sampled from the grammar (seeded: the same scene, the same sample)."""
        parsed = {name: ngram.parse(body) for name, body in self.rules.items()}
        rng = random.Random(self.jsgf)
        return [tuple(ngram.sample(parsed, "utterance", rng)) for _ in range(n)]

    def arpa(self, n: int = SENTENCES) -> str:
        return ngram.arpa(s for s in self.sentences(n) if s)


def alt(items: Iterable[str | Phrase]) -> str:
    """A JSGF alternation of phrases, each once, in a stable order."""
    texts = sorted({" ".join(p) if isinstance(p, tuple) else p for p in items})
    texts = [t for t in texts if t and all(w.isalpha() for w in t.split())]
    return "(" + " | ".join(texts) + ")" if texts else "<VOID>"


def _scene_rules(scene: Scene) -> dict[str, str]:
    """The rules that come from the scene: its nouns, plurals, colours and parts."""
    nouns: set[str] = set()
    places: set[str] = set()
    colours: set[str] = set(lx.COLOURS)
    for twin in scene.twins:
        colours.update(w for c in twin.colors for w in tokenize(c))
        for noun in twin.nouns:
            words = tokenize(noun)
            if words:
                nouns.update((" ".join(words), " ".join([*words[:-1], plurals(words[-1])[0]])))
        for part in twin.parts:
            places.update(" ".join(tokenize(n)) for n in part.nouns)
    adjectives = colours | set(lx.SIZES) | set(lx.EXTREMES) | set(lx.ORDINALS) | set(lx.SHAPES)
    return {
        "noun": alt(nouns or {"cube"}),
        "part": alt(places) if places else "<noun>",  # no parts: only nouns
        "adj": alt(adjectives),
    }


def _lexicon_rules() -> dict[str, str]:
    """The scene-independent rules: verbs, prepositions, commands, yes and no."""
    commands = list(chain.from_iterable(lx.COMMANDS.values()))
    return {
        "lead": alt(LEADS),
        "tail": alt(TAILS),
        "det": alt(DETERMINERS),
        "pick": alt(lx.PICK_VERBS | lx.GIVE_VERBS),
        "place": alt(lx.PLACE_VERBS | lx.DROP_VERBS | lx.RELEASE_VERBS | lx.PLACING_VERBS),
        "prep": alt(lx.DEST_PREPS),
        "source": alt(lx.SOURCE_PREPS),
        "relation": alt(p for p, _ in lx.RELATIONS),
        "deixis": alt(lx.PLACE_DEIXIS),
        "person": alt(lx.PERSON_WORDS),
        "command": alt([*commands, *lx.HELP_CUES, *lx.STATUS_CUES]),
        "yes": alt([*lx.CONFIRM, *lx.WEAK_CONFIRM]),
        "no": alt(lx.REJECT),
        "gentle": alt(lx.GENTLE | lx.FIRM | lx.CAREFUL),
        "number": alt(NUMBER_WORDS),
        "unit": alt(w for w in chain(lx.LENGTH_UNITS, lx.FORCE_UNITS) if len(w) > 2),
        "approach": alt([*chain.from_iterable(lx.APPROACHES.values()), *HOW_TAILS]),
        "pose": alt(chain.from_iterable(lx.POSE_LABELS.values())),
        "poselead": alt(lx.POSE_LEADS),
        "quantity": alt(("both", "all the", "all", "the two", "two", "three", "both the", "all of the")),
    }


#: The moves, over the rules above (JSGF bodies). pocketsphinx copies a rule into every place
#: it is used, so each big rule (a noun phrase, a destination) is referred to only a few times:
#: nested once more, the search graph had a million arcs and decoded slower than real time.
MOVES = {
    "np": "[<det>] [<adj>] (<noun> | <part> [of <det> <noun>] | one) [<relation> <det> [<adj>] <noun>]",
    "thing": "<np> | this [one] | that [one] | it | them | these | those | <quantity> [<adj>] <noun>",
    "it": "it | this | that | them | this one | that one",
    "where": "(<prep> | <relation> | under) <np> | [<prep>] (<deixis> | <person>)",
    "how": "<gentle> | with <number> <unit> | <approach> | <number> <unit> [up]",
    "verb": "<pick> [up] | <place> [down] | <pick> me | lift",
    "second": "(and | then) [<gentle>] (<place> [<it>] [down] <where> | <thing> <where>)",
    "teach": "<verb> <thing> [up | down] [<source> <np>] [<where>] [<how>] [<second>] [<how>]"
    " | <where> [<how>] | <thing> [goes | belongs] [<where>] | <how> | <pick> <it> up [<second>]",
    "answer": "<yes> [<yes>] | <no> [<no>] | not <thing>",
}


UTTERANCE = (
    "[<lead>] (<answer> [<teach>] | <teach> | <command> | <lead>) [<tail>] | <poselead> <pose>"
)


def scene_grammar(scene: Scene) -> SceneGrammar:
    """The grammar of what may be said in ``scene``, and every word it uses."""
    rules = {**_lexicon_rules(), **_scene_rules(scene), **MOVES}
    rules["utterance"] = UTTERANCE
    lines = ["#JSGF V1.0;", "grammar scene;", f"public <utterance> = {UTTERANCE};"]
    lines += [f"<{name}> = {body};" for name, body in rules.items() if name != "utterance"]
    text = "\n".join(lines) + "\n"
    words = {w for body in rules.values() for w in re.findall(r"[a-z]+", re.sub(r"<\w+>", " ", body))}
    return SceneGrammar(text, frozenset(words), rules)
