"""The logical form of what :class:`~.language.LanguageModel` understood, for ``parse --form``.

Kept apart from the grounding: the form says what the words meant (a relation to a landmark,
a part, a position), the frame which twins they picked.
"""

from __future__ import annotations

from collections.abc import Sequence

from studio.dialogue import logical_form as lf
from studio.dialogue.language import PERSON, Reference, Understanding

#: intents that carry a move when a slot was said ("yes, in the box", "no, the blue one")
_CARRYING = frozenset({"confirm", "reject"})


def form_of(moves: Sequence[Understanding]) -> lf.Form:
    """The logical form of one utterance's understanding (one per move)."""
    refused = tuple(lf.Refused(verb, words) for verb, words in moves[0].refused) if moves else ()
    first = moves[0] if moves else Understanding("unknown")
    if first.intent == "unknown" and refused:
        return lf.Program((), refused)
    if first.intent != "teach" and len(moves) == 1:
        move = _move(first)
        carried = move if first.intent in _CARRYING and move != lf.Move() else None
        return lf.Control(first.intent, carried)
    return lf.program([_move(u) for u in moves if u.intent in ("teach", "reject")], refused)


def _move(u: Understanding) -> lf.Move:
    manner = lf.Manner(u.release, u.force, u.lift, u.approach)
    return lf.Move(
        obj=_select(u.object),
        dest=_place(u.destination),
        manner=None if manner == lf.Manner() else manner,
        not_=_select(u.rejected),
    )


def _select(ref: Reference | None) -> lf.Select | None:
    if ref is None:
        return None
    found = lf.select(ref.description, ref.deictic, ref.anaphoric)
    if ref.description is not None and not ref.candidates and not ref.deictic:
        if ref.description.head and not ref.description.nouns:
            found = lf.Select(**{**found.__dict__, "absent": True})
    return found


def _place(ref: Reference | None) -> lf.Place | None:
    if ref is None:
        return None
    if ref.candidates[:1] == (PERSON,):
        return lf.Place(lf.Agent("person"))
    view = "robot" if ref.robot_view else "person"
    desc = ref.description
    if desc is not None and desc.relation and not (desc.nouns or desc.colours or desc.head):
        rel = lf.select(desc).rel[-1]  # "next to the mug": the relation is the place
        return lf.Place(rel, view)
    return lf.Place(_select(ref), view)
