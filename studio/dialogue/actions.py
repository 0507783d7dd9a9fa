"""Actions the arm has no task for ("open the box", "pour the water", "lift the lid").

The task model is pick-and-place. A clause that asks for something else is not dropped with the
rest of the utterance, nor misread as a move: it is set aside as *refused*, named in the reply
("I can't open things: I only pick things up and put them down."), and the clauses around it are
taught as usual ("open the box and put the duck in it" teaches the duck into the box).
"""

from __future__ import annotations

from collections.abc import Sequence

from studio.dialogue import lexicon as lx
from studio.dialogue.tokens import match_at

#: verb phrases the arm cannot do -> what to call that action in the reply
UNSUPPORTED: dict[tuple[str, ...], str] = {
    tuple(k.split()): v
    for k, v in {
        "open": "open things",
        "close": "close things",
        "shut": "close things",
        "unlock": "unlock things",
        "push": "push things",
        "sweep": "push things",
        "shove": "push things",
        "press": "press buttons",
        "turn on": "switch things on",
        "switch on": "switch things on",
        "turn off": "switch things off",
        "switch off": "switch things off",
        "pour": "pour",
        "empty": "pour",
        "unscrew": "unscrew things",
        "screw": "screw things",
        "wipe": "wipe",
        "clean": "clean",
        "stir": "stir",
        "shake": "shake things",
        "fold": "fold things",
        "cut": "cut things",
        "flip": "turn things over",
        "knock over": "knock things over",
        "lift the lid": "lift lids",
        "lift up the lid": "lift lids",
        "remove the lid": "lift lids",
        "take the lid off": "lift lids",
        "take off the lid": "lift lids",
        "lift the cover": "lift lids",
    }.items()
}
_VERB_PHRASES = tuple(sorted(UNSUPPORTED, key=len, reverse=True))
#: actions a pick-and-place can stand in for when a place is said ("push the block to the right"):
#: taught as a move there, and said so
AS_MOVE = frozenset({"push things"})
_PLACES = frozenset({"to", "towards", "toward", "into", "onto", "in", "on", "left", "right"})
#: words that join clauses; a refused clause runs from its verb to the next of these
_JOINS = lx.phrases("and", "and then", "then", ",", ";", ".", "after that", "first", "and first")
#: "close to the mug": a place, not the verb
_NOT_A_VERB_AFTER = frozenset({"to", "by", "in", "on", "from"})
#: words that may come before a clause's verb ("please open", "could you open", "now open")
_LEADS = frozenset(w for p in lx.FILLERS for w in p) | {"now", "also", "then", "first"}
#: where "it" or nothing after a place word means the thing of the refused clause
_PLACE_WORDS = frozenset({"in", "into", "inside", "on", "onto", "within"})


def take_refused(
    tokens: Sequence[str], known_nouns: frozenset[str] = frozenset()
) -> tuple[list[str], tuple[tuple[str, str], ...]]:
    """The tokens without the clauses the arm cannot do, and those clauses: (what, words).

    ``known_nouns``: the scene's nouns; "lift the lid" is a move when the scene has a lid.
    A pronoun after a place word in the rest ("put the duck in it") becomes the refused
    clause's thing ("in the box").
    """
    rest: list[str] = []
    refused: list[tuple[str, str]] = []
    thing: list[str] = []
    i, clause_start = 0, True
    while i < len(tokens):
        verb = match_at(tokens, i, _VERB_PHRASES) if clause_start else None
        if verb is not None and _is_verb(tokens, i + len(verb), verb, known_nouns):
            end = _clause_end(tokens, i + len(verb))
            words = list(tokens[i:end])
            refused.append((UNSUPPORTED[verb], " ".join(words)))
            if UNSUPPORTED[verb] in AS_MOVE and _PLACES & set(words[len(verb) :]):
                rest += ["move", *words[len(verb) :]]  # taught as a move to the place said
                i, clause_start = end, False
                continue
            thing = [t for t in tokens[i + len(verb) : end] if t not in lx.PARTICLES]
            while rest and rest[-1] in ("and", ",", "then", "first"):
                rest.pop()  # "put the duck in, and open the box": the join goes too
            i = end
            while i < len(tokens) and match_at(tokens, i, _JOINS):
                i += len(match_at(tokens, i, _JOINS) or ())
            clause_start = True
            continue
        rest.append(tokens[i])
        clause_start = match_at(tokens, i, _JOINS) is not None or tokens[i] in _LEADS
        i += 1
    if refused and thing and "lid" not in thing and "cover" not in thing:
        rest = _pronoun_is(rest, thing)
    return rest, tuple(refused)


def _is_verb(
    tokens: Sequence[str], after: int, verb: tuple[str, ...], known_nouns: frozenset[str]
) -> bool:
    if after < len(tokens) and tokens[after] in _NOT_A_VERB_AFTER and len(verb) == 1:
        return False  # "close to the mug", "push in ..." is still read as a move
    lid = [w for w in verb if w in ("lid", "cover")]
    return not (lid and lid[0] in known_nouns)  # a lid the scene has is a thing to move


def _clause_end(tokens: Sequence[str], i: int) -> int:
    while i < len(tokens) and match_at(tokens, i, _JOINS) is None:
        i += 1
    return i


def _pronoun_is(rest: list[str], thing: list[str]) -> list[str]:
    """'put the duck in it' after "open the box": in the box; "put the duck inside": too."""
    out: list[str] = []
    for k, t in enumerate(rest):
        if t == "it" and k > 0 and rest[k - 1] in _PLACE_WORDS:
            out += thing
        else:
            out.append(t)
    if out and out[-1] in _PLACE_WORDS:
        out += thing
    return out


def refusal(refused: Sequence[tuple[str, str]], rest_taught: bool) -> str:
    """The reply naming what cannot be done, and whether the rest is being taught."""
    whats = list(dict.fromkeys(what for what, _ in refused))
    said = " or ".join(whats)
    if rest_taught and set(whats) <= AS_MOVE:
        return f"I can't {said}, so I'll pick it up and put it there instead."
    tail = " I'll teach the rest." if rest_taught else ""
    return f"I can't {said}: I only pick things up and put them down.{tail}"
