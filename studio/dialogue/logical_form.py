"""The meaning of an utterance as a small typed logical form, before any twin is chosen.

``Move(obj=Select(kind="cup", colour=("green",), rel=(Rel("middle"),)),
dest=Place(Rel("right_of", Select(kind="radio"))))`` says what the words mean; which twins
they pick is grounding's business. ``studio parse --form`` prints it, so a miss can be seen at
the right layer: read wrong (the form is wrong) or grounded wrong (the form is right, the
frame is not). Relation names are those of the registry (:mod:`studio.dialogue.relations`);
a position ("the left one", "the middle cup") is a relation of arity 0.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields
from typing import Any, Union

from studio.dialogue.grounding import Description


@dataclass(frozen=True)
class Agent:
    """The person or the robot as a landmark ("nearest to me", "closest to you")."""

    who: str  # "person" | "robot"


@dataclass(frozen=True)
class Rel:
    """A relation of the registry with its landmarks (none for a position: "middle")."""

    name: str
    args: tuple[Term, ...] = ()


@dataclass(frozen=True)
class Select:
    """A description of the thing(s) meant: kind, colours, sizes, shapes, relations, a part."""

    kind: str | None = None  # the head noun as said; None: "the red one", "this"
    colour: tuple[str, ...] = ()
    size: tuple[str, ...] = ()
    shape: tuple[str, ...] = ()
    rel: tuple[Rel, ...] = ()
    nth: int | None = None  # "the second cube" (1-based from the left; -1 the last)
    part: str | None = None  # a part or side of it ("lower_drawer", "front")
    deictic: bool = False  # "this", "that cube": a gesture may say which
    pronoun: bool = False  # "it", "them"
    other: bool = False  # "the other one"
    anything: bool = False  # "anything (but ...)"
    unknown: tuple[str, ...] = ()  # words set aside ("acme" in "the acme red cube")
    absent: bool = False  # the head is a word no twin is called ("the apple" here)


Term = Union[Select, Agent]  # noqa: UP007 - a runtime alias used in annotations of dataclasses


@dataclass(frozen=True)
class Place:
    """Where the object goes: a thing to put it in or on, or a relation to a landmark."""

    at: Rel | Term | None = None
    view: str = "person"  # whose left/right/front/back: "person" | "robot"


@dataclass(frozen=True)
class Manner:
    release: str | None = None
    force: float | None = None
    lift: float | None = None
    approach: str | None = None


@dataclass(frozen=True)
class Move:
    """One pick-and-place: what, where to, and how."""

    obj: Select | None = None
    dest: Place | None = None
    manner: Manner | None = None
    not_: Select | None = None  # what was excluded ("not the red one")


@dataclass(frozen=True)
class Refused:
    """An action the arm has no task for ("open the drawer"): named, not taught."""

    verb: str
    words: str = ""


@dataclass(frozen=True)
class Control:
    """A dialogue intent (confirm, reject, stop, undo, go, ...), with a move it carries."""

    intent: str
    move: Move | None = None


@dataclass(frozen=True)
class Program:
    """Several moves in order, and the parts of the utterance that cannot be done."""

    moves: tuple[Move, ...] = ()
    refused: tuple[Refused, ...] = ()


Form = Union[Move, Control, Program]  # noqa: UP007


# ----------------------------------------------------------------------------- reading
def select(desc: Description | None, deictic: bool = False, pronoun: bool = False) -> Select:
    """The logical form of what one noun phrase described."""
    if desc is None:
        return Select(deictic=deictic, pronoun=pronoun)
    rels: list[Rel] = []
    if desc.extreme:
        rels.append(Rel(desc.extreme))
    if desc.relation:
        args = [_term(desc.landmark), _term(desc.landmark2)]
        rels.append(Rel(desc.relation, tuple(a for a in args if a is not None)))
    return Select(
        kind=desc.head,
        colour=desc.colours,
        size=desc.sizes,
        shape=desc.shapes,
        rel=tuple(rels),
        nth=desc.ordinal,
        part=desc.part,
        deictic=deictic,
        pronoun=pronoun,
        other=desc.other,
        anything=desc.anything,
        unknown=desc.set_aside,
    )


def _term(landmark: Description | str | None) -> Term | None:
    if landmark is None:
        return None
    if isinstance(landmark, str):
        return Agent(landmark)
    return select(landmark)


def render(form: Any) -> str:
    """The form as one line of Python-like text, fields at their default left out."""
    if isinstance(form, tuple):
        return "[" + ", ".join(render(x) for x in form) + "]"
    if isinstance(form, str):
        return '"' + form.replace('"', '\\"') + '"'
    if not hasattr(form, "__dataclass_fields__"):
        return repr(form)
    if isinstance(form, Rel):  # Rel("right_of", Select(kind="radio"))
        return f"Rel({', '.join(render(x) for x in (form.name, *form.args))})"
    parts: list[str] = []
    for k, f in enumerate(fields(form)):
        value = getattr(form, f.name)
        if value == f.default or value == ():
            continue
        positional = k == 0 and isinstance(form, (Rel, Agent, Place, Control, Refused))
        parts.append(render(value) if positional else f"{f.name.rstrip('_')}={render(value)}")
    return f"{type(form).__name__}({', '.join(parts)})"


def program(moves: Sequence[Move], refused: Sequence[Refused] = ()) -> Form:
    """One move as itself, several (or any refused part) as a program."""
    if len(moves) == 1 and not refused:
        return moves[0]
    return Program(tuple(moves), tuple(refused))
