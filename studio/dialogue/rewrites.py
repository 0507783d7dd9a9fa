"""Rewrites of how people order a command into the order the grammar reads, each a small
token-to-token step before the roles are read, and each with the words it is for:

- "slide the blue block to the right": to the right of the blue block (a place beside itself);
- "stack the small box on the big box and move both to the shelf": two moves, the second
  carrying the stack by its bottom thing;
- "in the cabinet grasp the blue block": the blue block in the cabinet (where it is, not a goal);
- "go towards the pink block and lift it": lift the pink block.
"""

from __future__ import annotations

from studio.dialogue import lexicon as lx
from studio.dialogue.noun_phrases import NounPhraseReader
from studio.dialogue.tokens import match_at

_VERBS = lx.PICK_VERBS | lx.PLACE_VERBS | lx.GIVE_VERBS


#: what a move after a stack calls the stack ("and move both to the shelf")
_STACK = lx.phrases(
    "both", "them", "them both", "both of them", "the stack", "the pile", "the tower", "the two",
    "the two of them", "it all", "the lot",
)  # fmt: skip
_ONTO = lx.phrases("on", "onto", "on top of", "atop", "upon")
_THEN = lx.phrases("and", "then", "and then", ",", ", then", ", and then")


def carried_stack(tokens: list[str], reader: NounPhraseReader) -> tuple[list[str], str | None]:
    """'stack the small box on the big box and move both to the shelf' is two moves: the small
    box onto the big one, then the big box (carrying the small one) to the shelf. Returns the
    tokens with "both" as the bottom thing, and the words of the thing carried on top."""
    v = next((k for k, t in enumerate(tokens) if t in lx.PLACE_VERBS), None)
    top = (
        reader.read(tokens, v + 1, relations=False)
        if v is not None and v + 1 < len(tokens)
        else None
    )
    if v is None or top is None or top[0].bare:
        return tokens, None
    onto = match_at(tokens, top[1], _ONTO)
    bottom = reader.read(tokens, top[1] + len(onto), relations=False) if onto else None
    if onto is None or bottom is None or bottom[0].bare:
        return tokens, None
    join = match_at(tokens, bottom[1], _THEN)
    k = bottom[1] + len(join or ())
    if join is None or k >= len(tokens) or tokens[k] not in _VERBS:
        return tokens, None
    stack = match_at(tokens, k + 1, _STACK)
    if stack is None:
        return tokens, None
    said_bottom = tokens[top[1] + len(onto) : bottom[1]]
    rest = tokens[k + 1 + len(stack) :]
    return [*tokens[: k + 1], *said_bottom, *rest], " ".join(tokens[v + 1 : top[1]])


_DIRECTIONS = {"left": "left", "right": "right"}
_TOWARDS = lx.phrases(
    "to the", "towards the", "toward the", "to", "towards", "toward", "over to the"
)


def directed_move(tokens: list[str], reader: NounPhraseReader) -> list[str]:
    """'slide the blue block to the right', 'move right the red block': a place beside the object
    itself, that side of where it stands ("... to the right of the blue block"). Only after a
    placing verb and with no other place said; "move the cube on the left" still says which."""
    v = next((k for k, t in enumerate(tokens) if t in lx.PLACE_VERBS), None)
    if v is None:
        return tokens
    k = v + 1
    while k < len(tokens) and tokens[k] in lx.PARTICLES:
        k += 1
    if k < len(tokens) and tokens[k] in _DIRECTIONS:  # "slide right the red block"
        found = reader.read(tokens, k + 1, relations=False)
        if found is None or found[0].bare or found[1] != len(tokens):
            return tokens
        np = tokens[k + 1 : found[1]]
        return [*tokens[:k], *np, "to", "the", tokens[k], "of", *np]
    found = reader.read(tokens, k, relations=False) if k < len(tokens) else None
    if found is None or found[0].bare:
        return tokens
    towards = match_at(tokens, found[1], _TOWARDS)
    at = found[1] + len(towards or ())
    if towards is None or at + 1 != len(tokens) or tokens[at] not in _DIRECTIONS:
        return tokens
    np = tokens[k : found[1]]
    return [*tokens[: found[1]], "to", "the", tokens[at], "of", *np]


_APPROACH = lx.phrases("go towards", "go toward", "go to", "move towards", "move toward",
                       "reach for", "reach towards", "go over to", "head to", "head towards")  # fmt: skip
_LOCATING = frozenset({"in", "inside", "on", "from", "at", "within"})


def located_first(tokens: list[str], reader: NounPhraseReader) -> list[str]:
    """'in the cabinet grasp the blue block' -> 'grasp the blue block in the cabinet'; 'go towards
    the pink block in the drawer and lift it' -> 'lift the pink block in the drawer'."""
    approach = match_at(tokens, 0, _APPROACH)
    if approach is not None:
        found = reader.read(tokens, len(approach), contained=True)
        k = found[1] if found is not None and not found[0].bare else -1
        if 0 < k < len(tokens) - 2 and tokens[k] == "and" and tokens[k + 1] in lx.PICK_VERBS:
            rest = [t for t in tokens[k + 2 :] if t not in ("it", "them")]
            return [tokens[k + 1], *rest, *tokens[len(approach) : k]]
        return tokens
    if not tokens or tokens[0] not in _LOCATING:
        return tokens
    found = reader.read(tokens, 1, contained=True)
    k = found[1] if found is not None and not found[0].bare else -1
    while 0 < k < len(tokens) and tokens[k] == ",":
        k += 1
    if k <= 0 or k >= len(tokens) or tokens[k] not in lx.PICK_VERBS:
        return tokens
    if any(t in lx.PLACE_VERBS or t in lx.GIVE_VERBS for t in tokens[k:]):
        return tokens  # "in the box, put ...": not only where it is
    return [*tokens[k:], *tokens[:k]]
