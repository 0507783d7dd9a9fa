"""Several moves in one utterance: where one pick-and-place ends and the next begins.

"put the red cube in the box and the blue cube in the tray", "..., then the blue one in the
tray", "put both the cube and the ball in the box", "put all the cubes in the box", "do the
same with the blue cube". The task model stays one task; a program is an ordered list of
them, and this module only cuts the words into one token list per move, each read by the
ordinary grammar. A move starts only where a *new* object is named: "pick it up and put it in
the box" and "take the cup, then put it on the tray" stay one task.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from studio.dialogue import lexicon as lx
from studio.dialogue.noun_phrases import NounPhraseReader
from studio.dialogue.tokens import match_at
from studio.dialogue.vocabulary import plurals

#: Words that end one move and begin the next ("then" alone is a filler inside one move).
SEQUENCE = lx.phrases(
    "then", "and then", "after that", "and after that", "afterwards", "and afterwards", "next",
    "and next", "and finally", "finally", "after which",
)  # fmt: skip
#: "do the same with the blue cube": the move before, with another object.
SAME = lx.phrases(
    "do the same with", "do the same for", "the same with", "the same for", "same with",
    "same for", "same thing with", "do the same thing with", "and the same with",
    "and the same for", "likewise with", "same goes for", "and also", "also",
)  # fmt: skip
#: Quantifiers that expand over the scene ("all the cubes", "every cube", "each ball").
ALL = lx.phrases("all the", "all of the", "all", "every", "each", "each of the", "all those")
#: Counts before a plural noun ("the two cubes", "both cups", "three balls"): how many things.
COUNTS: dict[str, int] = {
    "both": 2,
    **{w: int(n) for w, n in lx.NUMBER_WORDS.items() if 2 <= n <= 12 and n == int(n)},
}
_DEFINITE = frozenset({"the", "these", "those", "all", "my", "your"})
_VERBS = lx.PICK_VERBS | lx.PLACE_VERBS | lx.GIVE_VERBS
_COORDINATORS = frozenset({"and", ",", "plus"})


class MoveSplitter:
    """Cuts one utterance's tokens into moves, with the scene's noun phrases."""

    def __init__(self, reader: NounPhraseReader) -> None:
        self.reader = reader
        nouns = {n.split()[-1] for t in reader.vocabulary.scene.twins for n in t.nouns}
        self._plural_nouns = frozenset(p for n in nouns for p in plurals(n))

    def counted(self, tokens: Sequence[str]) -> Count | None:
        """A number before a plural noun: "the two cubes", "both cubes", "three cups", "two of
        the balls" (the first), with whether it is definite ("the two cubes" means two known
        ones; "two cubes" any two)."""
        for i, t in enumerate(tokens):
            n = COUNTS.get(t) or (int(t) if t.isdigit() and 2 <= int(t) <= 12 else None)
            if n is None:
                continue
            j = i + 1
            partitive = j < len(tokens) and tokens[j] == "of"
            j += 1 if partitive else 0
            j += 1 if j < len(tokens) and tokens[j] == "the" else 0
            found = self.reader.read(tokens, j, relations=False) if j < len(tokens) else None
            if found is None or not any(w in self._plural_nouns for w in tokens[j : found[1]]):
                continue
            if t == "both" and tokens[found[1] : found[1] + 1] in (["and"], [","]):
                continue  # "both the cube and the ball": a coordination, not a count
            definite = t == "both" or (i > 0 and tokens[i - 1] in _DEFINITE)
            return Count(i, j, n, definite and not (partitive and t != "both"))
        return None

    def split(self, tokens: Sequence[str]) -> list[tuple[list[str], bool]]:
        """Token lists, one per move, each with whether it is "the same with" the move before."""
        pieces = self._sequence(list(tokens))
        moves: list[tuple[list[str], bool]] = []
        for piece, same in pieces:
            for part in self._coordinated(piece):
                moves.append((part, same))
                same = False
        return _with_verbs(moves)

    # ----- "then", "and", "do the same with" --------------------------------------------------
    def _sequence(self, tokens: list[str]) -> list[tuple[list[str], bool]]:
        out: list[tuple[list[str], bool]] = [([], False)]
        i = 0
        while i < len(tokens):
            mark = match_at(tokens, i, SAME) if i > 0 else None
            if mark and self._new_object_at(tokens, i + len(mark), verb_ok=False):
                out.append(([], True))
                i += len(mark)
                continue
            mark = match_at(tokens, i, SEQUENCE)
            mark = mark or (
                (tokens[i],)
                if tokens[i] in _COORDINATORS and _has_goal(out[-1][0]) and i > 0
                else None
            )
            start = i + (len(mark) if mark else 0)
            while start < len(tokens) and tokens[start] == ",":
                start += 1
            if mark and out[-1][0] and self._new_object_at(tokens, start, verb_ok=True):
                out.append(([], False))
                i = start
                continue
            out[-1][0].append(tokens[i])
            i += 1
        return [(p, s) for p, s in out if any(t not in (",", ".") for t in p)]

    def _new_object_at(self, tokens: Sequence[str], i: int, verb_ok: bool) -> bool:
        """Whether a move with a new (not pronoun) object starts at ``i``: "the blue cube in the
        tray", "put the blue one in the tray"."""
        if i < len(tokens) and verb_ok and tokens[i] in _VERBS:
            i += 1
            while i < len(tokens) and tokens[i] in lx.PARTICLES:
                i += 1
        if i < len(tokens) and tokens[i] == "both":
            i += 1
        if i < len(tokens) and match_at(tokens, i, ALL):
            i += len(match_at(tokens, i, ALL) or ())
        if i >= len(tokens):
            return False
        found = self.reader.read(tokens, i, relations=False)
        return found is not None and not found[0].bare and not found[0].unknown_head

    # ----- "both A and B", "A and B" ------------------------------------------------------------
    def _coordinated(self, piece: list[str]) -> list[list[str]]:
        """'put (both) the cube and the ball in the box' -> one piece per object."""
        v = next((k for k, t in enumerate(piece) if t in _VERBS), None)
        if v is None:  # "the red cube and the blue cube" (answering "which two?")
            v = -1
        k = v + 1
        while k < len(piece) and piece[k] in lx.PARTICLES:
            k += 1
        head = piece[:k]
        if k < len(piece) and piece[k] == "both":
            k += 1
        objects: list[list[str]] = []
        while k < len(piece):
            found = self.reader.read(piece, k)
            if found is None or found[0].bare:
                break
            objects.append(piece[k : found[1]])
            k = found[1]
            if k < len(piece) and piece[k] in _COORDINATORS:
                k += 1
                if k < len(piece) and piece[k] == "and":
                    k += 1
                continue
            break
        if len(objects) < 2:
            return [piece]
        tail = piece[k:]
        return [head + obj + tail for obj in objects]


@dataclass(frozen=True)
class Count:
    """A said count: the count word's index, where its noun phrase starts, the number, and
    whether it is definite ("the two cubes": known ones; "two cubes": any two)."""

    at: int
    phrase: int
    n: int
    definite: bool

    def without(self, tokens: Sequence[str]) -> list[str]:
        """The move's words without the count, with a determiner: "put the cubes in the box"."""
        head = list(tokens[: self.at])
        if head and head[-1] in _DEFINITE:
            head.pop()
        return [*head, "the", *tokens[self.phrase :]]


def _has_goal(tokens: Sequence[str]) -> bool:
    """Whether a move already says where its object goes ("... in the box")."""
    return any(
        match_at(tokens, i, lx.DEST_PREPS) and tokens[i + 1 : i + 2] != ["between"]
        for i in range(len(tokens))
    )  # "the cube in between the mug and the box" says which cube, not where it goes


def _with_verbs(moves: list[tuple[list[str], bool]]) -> list[tuple[list[str], bool]]:
    """A move said without its verb ("and the blue cube in the tray") takes the verb before."""
    verb: list[str] = []
    out = []
    for tokens, same in moves:
        own = next((t for t in tokens if t in _VERBS), None)
        if own is not None:
            verb = [own]
        elif verb and not same:
            tokens = verb + tokens
        out.append((tokens, same))
    return out


def quantified(tokens: Sequence[str]) -> bool:
    """Whether the move's object is every thing of a kind ("all the cubes", "each ball")."""
    return any(match_at(tokens, i, ALL) for i in range(len(tokens)))
