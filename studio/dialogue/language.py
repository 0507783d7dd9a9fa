"""Offline understanding of one utterance: intent, Object, Destination and the manner slots.

The paper used a cloud NLU with an intent per rule; we read English with a small
grammar whose nouns, colours and roles come from the scene (see
:mod:`studio.dialogue.vocabulary`), so any work cell works without training. One
utterance gives one :class:`Understanding`; fusing it with pointing gestures over time
is the dialogue manager's job, helped by :func:`combine` for one reference and one ray.

Order of reading (each step removes what it understood): typo repair -> pose labels
("this is the pregrasp") -> fillers ("robot, could you please") -> whole-utterance
commands (stop, undo, status, yes, no, go...) -> a leading yes/no -> Force, lift,
approach, Release -> noun phrases and their roles -> grounding.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from dataclasses import replace as dc_replace
from itertools import chain
from typing import Any

from studio.dialogue import lexicon as lx
from studio.dialogue.actions import take_refused
from studio.dialogue.grounding import TIE, Description, Grounder
from studio.dialogue.moves import ALL, SAME, Count, MoveSplitter, quantified
from studio.dialogue.noun_phrases import NounPhraseReader, Phrase, RoleReader, Roles
from studio.dialogue.relations import REGISTRY, Registry
from studio.dialogue.rewrites import carried_stack, directed_move, located_first
from studio.dialogue.slots import (
    take_approach,
    take_measures,
    take_negated_force,
    take_perspective,
    take_pose_label,
    take_release_and_softness,
)
from studio.dialogue.tokens import match_at, remove_phrases, tokenize
from studio.dialogue.vocabulary import Vocabulary
from studio.scene import MAX_TWINS, PERSON, Scene
from studio.task.model import Param

#: the most moves one sentence may expand to: no more than a scene has twins
MAX_MOVES = MAX_TWINS

INTENTS = (
    "teach",
    "confirm",
    "reject",
    "execute",
    "stop",
    "undo",
    "reset",
    "status",
    "help",
    "unknown",
)
#: The reserved Destination id of a hand-over ("give it to me").
_PUNCT = frozenset(",.;!?")
_JOINERS = frozenset({",", "and", ".", ";", "!"})
_MODALS = frozenset("can could would will shall should may".split())
_QUESTION_WORDS = frozenset("where what which why who how when whose is are does do".split())


@dataclass(frozen=True)
class Reference:
    """A noun phrase (or deictic word) for the Object or the Destination, grounded in the scene.

    A bare deictic ("this", "there") has no candidates until fused with pointing
    (:func:`combine`); "this cube" has both. ``ambiguous`` means the dialogue must ask or
    confirm: several candidates fit equally well.
    """

    text: str
    deictic: bool
    candidates: tuple[str, ...]
    scores: tuple[float, ...]
    ambiguous: bool
    role: str = "object"  # "object" | "destination"
    anaphoric: bool = False  # "it"/"them": without a gesture, the object already taught
    description: Description | None = field(default=None, compare=False, repr=False)
    #: A Destination given by a landmark ("next to the mug"): (relation, landmark id); candidates are
    #: the surfaces the landmark stands on, and the place is beside it.
    beside: tuple[str, str] | None = None
    #: A place in or on the Destination: a declared part's id, or a side ("front", "left", ...)
    part: str | None = None
    #: the second landmark of a Destination "between the mug and the box" (``beside`` the first)
    between: str | None = None
    #: the spatial words were from the robot's view ("seen from you")
    robot_view: bool = False
    #: "the two cubes" where the count selects nothing: (the number said, how many fit)
    counted: tuple[int, int] | None = None

    @property
    def best(self) -> str | None:
        """The candidate to take without asking, or None (pointing needed, ambiguous, ungroundable)."""
        return self.candidates[0] if self.candidates and not self.ambiguous else None

    @property
    def bare(self) -> bool:
        return self.deictic and (self.description is None or not self.description.says_anything)


@dataclass(frozen=True)
class Understanding:
    intent: str
    object: Reference | None = None
    destination: Reference | None = None
    release: str | None = None  # "drop" | "place"
    force: float | None = None  # newtons
    lift: float | None = None  # Postgrasp height above the grasp, metres
    approach: str | None = None  # "above" | "side"
    pose_label: str | None = (
        None  # the guided arm's pose is the "pregrasp" | "grasp" | "postgrasp" | "destination"
    )
    text: str = ""
    rejected: Reference | None = None  # "not the red one": what the person excluded
    execute: bool = False  # "... and go": also asks to run once taught
    same: bool = False  # "do the same with the blue cube": the move before, with this object
    listed: bool = False  # one of the moves of "all the cubes" (confirmed as a list)
    #: values a move brings with it, not words: a move said before the studio stopped, kept in
    #: its autosave as the values it was to teach (the object stays a Reference)
    preset: Mapping[Param, Any] = field(default_factory=dict, compare=False)
    #: actions said that the arm has no task for: (what, the words of that part), in order
    refused: tuple[tuple[str, str], ...] = ()
    #: the words of a thing stacked on this move's object ("move both to the shelf")
    carries: str | None = None


class LanguageModel:
    """Understands utterances about one scene; built once per scene (the vocabulary is precomputed)."""

    def __init__(self, scene: Scene, relations: Registry = REGISTRY) -> None:
        """``relations``: the registry of relation and position words and their geometry."""
        self.scene = scene
        self.relations = relations
        self.vocabulary = Vocabulary(scene, relations.words())
        self.grounder = Grounder(scene, self.vocabulary, relations=relations)
        self.robot_view = Grounder(scene, self.vocabulary, robot_view=True, relations=relations)
        self.reader = NounPhraseReader(self.vocabulary, relations)
        self.roles = RoleReader(self.reader, self._guess_role)
        self.splitter = MoveSplitter(self.reader)
        self._keep = frozenset(chain.from_iterable(self.vocabulary.nouns))
        self._commands = _command_table()

    def understand(
        self, text: str, positions: Mapping[str, Sequence[float]] | None = None
    ) -> Understanding:
        """The understanding of one utterance; ``positions`` are the twins' current positions."""
        try:
            raw = tokenize(text)
            if self.vocabulary.foreign(raw):  # before repair: "l'orange" is no typo of "orange"
                return Understanding("unknown", text=text)
            tokens, refused = take_refused(self.vocabulary.repair(raw), self._keep)
            text = text if isinstance(text, str) else ""
            if refused and not any(t[:1].isalpha() for t in tokens):
                return Understanding("unknown", text=text, refused=refused)
            tokens = directed_move(located_first(tokens, self.reader), self.reader)
            u = self._understand(tokens, text, positions)
            return replace(u, refused=refused) if refused else u
        except (
            ValueError,
            KeyError,
            IndexError,
            TypeError,
            ZeroDivisionError,
        ):  # never let a turn die
            return Understanding("unknown", text=text if isinstance(text, str) else "")

    def understand_moves(
        self, text: str, positions: Mapping[str, Sequence[float]] | None = None
    ) -> tuple[Understanding, ...]:
        """One understanding per move: several for "put the red cube in the box and the blue cube
        in the tray", "put all the cubes in the box"; one (as :meth:`understand`) otherwise."""
        try:
            raw = tokenize(text)
            if self.vocabulary.foreign(raw):
                return (Understanding("unknown", text=text),)
            tokens, refused = take_refused(self.vocabulary.repair(raw), self._keep)
            text = text if isinstance(text, str) else ""
            if refused and not any(t[:1].isalpha() for t in tokens):
                return (Understanding("unknown", text=text, refused=refused),)
            tokens = directed_move(located_first(tokens, self.reader), self.reader)
            tokens, carried = carried_stack(tokens, self.reader)
            moves = self._moves(tokens, text, positions)
            if carried is not None and len(moves) > 1:  # the second move carries the stack
                moves = (moves[0], replace(moves[1], carries=carried), *moves[2:])
            return (replace(moves[0], refused=refused), *moves[1:]) if refused else moves
        except (ValueError, KeyError, IndexError, TypeError, ZeroDivisionError):
            return (Understanding("unknown", text=text if isinstance(text, str) else ""),)

    def _moves(
        self, tokens: list[str], text: str, positions: Mapping | None
    ) -> tuple[Understanding, ...]:
        """The moves of an utterance's tokens (each cut by the splitter, read by the grammar)."""
        lead = match_at(tokens, 0, SAME)
        if lead:  # "do the same with the blue cube": a move whose object is the blue cube
            u = self._understand(["take", *tokens[len(lead) :]], text, positions)
            return (replace(u, same=u.object is not None),)
        pieces = self.splitter.split(tokens)
        several = quantified(pieces[0][0]) or self.splitter.counted(pieces[0][0])
        if len(pieces) == 1 and not several:
            return (self._understand(tokens, text, positions),)  # as understand() reads it
        moves: list[Understanding] = []
        for piece, same in pieces:
            before = moves[-1].object.description if moves and moves[-1].object else None
            for u in self._expanded(piece, text, positions, before):
                moves.append(_same_as(u, moves[-1]) if same and moves else u)
        moves = ([m for m in moves if m.intent in ("teach", "reject")] or moves)[:MAX_MOVES]
        if len(moves) > 1 and all(m.object is not None for m in moves):
            return tuple(_goal_shared(moves))
        if len(moves) == 1 and moves[0].object is not None and moves[0].object.counted:
            return (moves[0],)  # "the two cubes" of four: which two is asked
        return (self._understand(tokens, text, positions),)

    def _expanded(
        self,
        piece: list[str],
        text: str,
        positions: Mapping | None,
        before: Description | None = None,
    ) -> list[Understanding]:
        """A move over "all the cubes" as one move per cube, in the grounding's order; over "the
        two cubes" as one move per cube when the count selects them."""
        count = self.splitter.counted(piece)
        if count is not None:
            return self._counted(count, piece, text, positions)
        if not quantified(piece):
            return [self._understand(piece, text, positions, before)]
        plain = remove_phrases(piece, ALL)
        u = self._understand(plain[:1] + ["the"] + plain[1:] if plain[1:2] != ["the"] else plain,
                             text, positions)  # fmt: skip
        ref = u.object
        if ref is None or len(ref.candidates) < 2:
            return [u]
        top = ref.scores[0]
        ids = [c for c, s in zip(ref.candidates, ref.scores, strict=True) if s >= top - 0.02]
        return [replace(u, object=_only(ref, i), listed=True) for i in ids]

    def _counted(
        self, count: Count, piece: list[str], text: str, positions: Mapping | None
    ) -> list[Understanding]:
        """'the two cubes', 'both cups', 'three balls': that many things, one move each.

        The count selects when the best-fitting things number exactly that many, when a spatial
        cue ranks them ("the two cubes on the left": the first two of the ranking), or, said
        without "the" ("two cubes"), as the usual scoring ranks them. Otherwise (four cubes for
        "the two cubes", one for "both") the object stays open, with the count kept for the
        reply ("I see four cubes; which two?").
        """
        u = self._understand(count.without(piece), text, positions)
        ref = u.object
        if ref is None or not ref.candidates:
            return [u]
        top = ref.scores[0]
        best = [c for c, s in zip(ref.candidates, ref.scores, strict=True) if s >= top - TIE]
        desc = ref.description
        ranked = desc is not None and bool(desc.extreme or desc.ordinal or desc.sizes or (
            desc.relation and desc.relation != "in"))  # fmt: skip
        chosen: list[str] | None = None
        if len(best) == count.n:
            chosen = best
        elif len(best) > count.n and not count.definite:
            chosen = best[: count.n]
        elif len(best) < count.n and ranked and len(ref.candidates) >= count.n:
            chosen = list(ref.candidates[: count.n])
        if chosen is None:
            seen = len(best) if len(best) > count.n else len(ref.candidates)
            return [replace(u, object=replace(ref, ambiguous=True, counted=(count.n, seen)))]
        return [replace(u, object=_only(ref, i), listed=True) for i in chosen]

    # ----------------------------------------------------------------- steps
    def _understand(
        self,
        tokens: list[str],
        text: str,
        positions: Mapping | None,
        before: Description | None = None,
    ) -> Understanding:
        """``before``: the Object of the move said before, whose noun "one" takes ("the green
        glove in the left crate and the orange one in the right crate")."""
        label, tokens = take_pose_label(tokens)
        view, tokens = take_perspective(tokens)
        grounder = self.robot_view if view == "robot" else self.grounder
        core = _handover_requests(
            remove_phrases(tokens, lx.FILLERS, self._keep, lx.ROBOT_LANDMARKS)
        )
        split = None if label else _correction_split(core)
        if split is not None:
            first, second = split
            return _corrected(
                self._understand(first, text, positions), self._understand(second, text, positions)
            )
        words = tuple(t for t in core if t not in _PUNCT)
        if not label:
            covered = self._covering(tuple(t for t in tokens if t not in _PUNCT)) or self._covering(
                words
            )
            covered = covered or (lx.LEADING_COMMANDS.get(words[0]) if words else None)
            if covered:
                return Understanding(covered, text=text)
        kept_soft, core = take_negated_force(core)
        polarity, rest = _polarity(core)
        if polarity and self._covering(tuple(t for t in rest if t not in _PUNCT)) == "stop":
            return Understanding("stop", text=text)
        execute, rest = self._execute_edges(rest)
        approach, rest = take_approach(rest)
        force, lift, rest = take_measures(rest)
        has_place = any(
            match_at(rest, i, lx.DEST_PREPS) or match_at(rest, i, lx.PLACE_DEIXIS)
            for i in range(len(rest))
        )
        release, soft_force, rest = take_release_and_softness(rest, has_place)
        force = next((f for f in (force, kept_soft, soft_force) if f is not None), None)
        roles = _one_takes_the_noun(
            self.roles.roles(rest, confirming=polarity == "confirm"), before
        )
        obj = self._reference(roles.object, "object", positions, grounder)
        if (
            obj is not None
            and not roles.verbs
            and roles.object is not None
            and roles.object.unknown_head
        ):
            obj = None  # "the weather": a phrase about nothing here, and no command to go with it
        dest = (
            _person(roles.person)
            if roles.person
            else self._reference(roles.destination, "destination", positions, grounder)
        )
        dest = _not_itself(dest, obj)
        rejected = (
            self._reference(roles.rejected, roles.rejected_role, positions, grounder)
            if roles.rejected
            else None
        )
        if rejected is not None and rejected.role == "object":
            obj = _without(obj, rejected)
        elif rejected is not None and dest is not None:
            dest = _without(dest, rejected)  # "in the bin, but not the left one"
        obj = self._not_there(obj, dest, positions)
        slots = (obj, dest, release, force, lift, approach, label)
        intent = polarity or ("reject" if roles.other and obj is None else None)
        if intent is None and words and words[0] in _QUESTION_WORDS and not roles.verbs:
            intent = self._leading_command(words) or _about_dialogue(
                words
            )  # "where is the duck?" only asks
            obj = dest = None
        if intent is None:
            if any(s is not None for s in slots) or roles.verbs:
                intent = "reject" if roles.other else "teach"
            elif execute:
                intent = "execute"
            else:
                intent = self._leading_command(words) or _about_dialogue(words)
        return Understanding(
            intent,
            obj,
            dest,
            release,
            force,
            lift,
            approach,
            label,
            text,
            rejected,
            execute and intent != "execute",
        )

    def _covering(self, words: tuple[str, ...]) -> str | None:
        """The intent of a phrase that is the whole utterance (possibly repeated: "stop stop")."""
        if not words:
            return None
        if words in self._commands:
            return self._commands[words]
        for n in range(1, len(words) // 2 + 1):
            if (
                len(words) % n == 0
                and words[:n] * (len(words) // n) == words
                and words[:n] in self._commands
            ):
                return self._commands[words[:n]]
        return None

    def _leading_command(self, words: tuple[str, ...]) -> str | None:
        for n in range(len(words), 0, -1):
            intent = self._commands.get(words[:n])
            if intent and intent not in ("confirm",):
                return intent
        return None

    def _execute_edges(self, rest: list[str]) -> tuple[bool, list[str]]:
        """'go ahead and put it in the box', 'put it in the box and go'."""
        words = [t for t in rest]
        while words and words[0] in _PUNCT:
            words.pop(0)
        lead = match_at(words, 0, lx.COMMANDS["execute"])
        if lead and (len(words) == len(lead) or words[len(lead)] in _JOINERS):
            return True, words[len(lead) :]
        while words and words[-1] in _PUNCT:
            words.pop()
        for n in range(min(5, len(words) - 1), 0, -1):
            tail = tuple(words[-n:])
            if tail in lx.COMMANDS["execute"] and words[-n - 1] in _JOINERS:
                return True, words[: -n - 1]
        return False, rest

    def _reference(
        self, phrase: Phrase | None, role: str, positions: Mapping | None, grounder: Grounder
    ) -> Reference | None:
        if phrase is None:
            return None
        desc = phrase.description
        if phrase.bare:
            return Reference(
                phrase.text, True, (), (), False, role, anaphoric=phrase.pronoun, description=desc
            )
        spatial_only = not (desc.nouns or desc.colours or desc.sizes or desc.shapes)
        if phrase.unknown_head and not desc.says_anything:  # "the apple" where there is none
            return Reference(phrase.text, False, (), (), False, role, description=desc)
        if not desc.says_anything:
            return None  # "the one": nothing to ground
        if (
            role == "destination"
            and spatial_only
            and isinstance(desc.landmark, Description)
            and not desc.ordinal
        ):
            return self._beside(phrase, desc.landmark, positions, grounder)
        if phrase.unknown_head or (role == "destination" and spatial_only):
            return Reference(phrase.text, phrase.deictic, (), (), False, role, description=desc)
        g = grounder.ground(desc, role, positions)
        return Reference(
            phrase.text,
            phrase.deictic,
            g.candidates,
            g.scores,
            g.ambiguous,
            role,
            description=desc,
            part=grounder.declared_part(g.candidates[0], desc.part)
            if role == "destination" and g.candidates and desc.part
            else None,
            robot_view=grounder is self.robot_view,
        )

    def _beside(
        self,
        phrase: Phrase,
        landmark_desc: Description,
        positions: Mapping | None,
        grounder: Grounder,
    ) -> Reference:
        """'next to the mug' as a Destination: the surface the mug stands on, by the mug."""
        desc = phrase.description
        landmark = grounder.ground(landmark_desc, "any", positions)
        if not landmark.candidates:
            return Reference(phrase.text, False, (), (), False, "destination", description=desc)
        anchor = landmark.candidates[0]
        second = (
            grounder.ground(desc.landmark2, "any", positions)
            if desc.landmark2 is not None
            else None
        )
        support = self.grounder.support(anchor, positions)
        entry = self.relations.get(desc.relation or "")
        if entry is not None and entry.below:  # "under the bench": what is below it, with room
            support = self.grounder.room_under(anchor, support, positions)
            twin = self.scene.twin(anchor)
            if not support and twin.shelving and len(twin.parts) > 1:
                lowest = grounder.declared_part(anchor, "bottom")  # no room below: its low level
                return Reference(
                    phrase.text, False, (anchor,), (1.0,), landmark.ambiguous, "destination",
                    description=desc, part=lowest,
                )  # fmt: skip
        return Reference(
            phrase.text,
            False,
            support,
            tuple(1.0 for _ in support),
            landmark.ambiguous or len(support) > 1,
            "destination",
            description=desc,
            beside=(desc.relation or "near", anchor),
            between=second.candidates[0] if second is not None and second.candidates else None,
            robot_view=grounder is self.robot_view,
        )

    def _not_there(
        self, obj: Reference | None, dest: Reference | None, positions: Mapping | None
    ) -> Reference | None:
        """'put the jar on the rack' with a jar on the rack and one on the table: the one not
        there yet (a thing already at its destination is not the one to move)."""
        if obj is None or dest is None or not obj.ambiguous or dest.part is not None:
            return obj  # a part ("the lower shelf") is a place of its own: anything may go there
        if dest.best is None or not self.scene.has(dest.best):
            return obj
        there = {
            c
            for c in obj.candidates
            if self.grounder.holds(dest.best, c, self.grounder.position(c, positions or {}))
        }
        return _dropping(obj, there) if there and len(there) < len(obj.candidates) else obj

    def _guess_role(self, phrase: Phrase) -> str:
        """A phrase with no verb or preposition before it: an Object if it can be one."""
        if phrase.unknown_head:
            return "object"
        if self.grounder.ground(phrase.description, "object").candidates:
            return "object"
        return (
            "destination"
            if self.grounder.ground(phrase.description, "destination").candidates
            else "object"
        )


def combine(
    reference: Reference, pointed: Sequence[tuple[str, float]], model: LanguageModel
) -> tuple[str, ...]:
    """Fuse a reference with a pointing gesture's ranked candidates ``(id, score)``.

    Language and pointing disambiguate each other: the candidates both allow, ranked by
    the product of their scores ("the cube" + a ray between the red cube and the red ball
    -> the cube). A bare deictic takes the pointing ranking (restricted to what can play
    its role); words that ground nothing defer to the gesture; words that contradict the
    gesture win (the dialogue then confirms), since a name is more specific than a ray.
    """
    pool = set(model.grounder.pools.get(reference.role, model.grounder.pools["any"]))
    gesture = [(i, float(s)) for i, s in pointed if i in pool]
    if not reference.candidates:
        return tuple(i for i, _ in gesture)  # the resolver's ranking (surfaces after objects)
    words = dict(zip(reference.candidates, reference.scores, strict=False))
    both = [(i, words[i] * (0.5 + 0.5 * s)) for i, s in gesture if i in words]
    if both:
        return tuple(i for i, _ in sorted(both, key=lambda p: -p[1]))
    return reference.candidates


def _not_itself(dest: Reference | None, obj: Reference | None) -> Reference | None:
    """An object is never its own destination: drop the object named from the destination's
    candidates ("take the mug to the coffee table" with a mug also called "coffee cup")."""
    if dest is None or obj is None or obj.best is None:
        return dest
    return _dropping(dest, {obj.best})


def _without(obj: Reference | None, rejected: Reference) -> Reference | None:
    """The Object without what the person excluded ("don't pick the red cube, pick the blue one",
    "anything but the red cube")."""
    if obj is None or not rejected.candidates:
        return obj
    excluded = {rejected.best} if rejected.best else set(rejected.candidates)
    kept = _dropping(obj, excluded)
    return kept if kept.candidates else obj  # named again after all: "not the hammer, the mallet"


def _dropping(ref: Reference, ids: set[str]) -> Reference:
    if not ids & set(ref.candidates):
        return ref
    kept = [(c, s) for c, s in zip(ref.candidates, ref.scores, strict=True) if c not in ids]
    top = kept[0][1] if kept else 0.0
    tied = sum(1 for _, s in kept if s >= top - 0.02)
    return replace(
        ref,
        candidates=tuple(c for c, _ in kept),
        scores=tuple(s for _, s in kept),
        ambiguous=(ref.ambiguous or ref.description is not None and ref.description.anything)
        and tied > 1,
    )


def _one_takes_the_noun(roles: Roles, before: Description | None = None) -> Roles:
    """'don't take the red can, take the yellow one': "one" is the noun said with it; in a move
    after another ("..., and the orange one in the right crate"), the noun of the move before."""
    if before is not None and before.nouns and roles.object is not None:
        d = roles.object.description
        if _says_one(roles.object, d):
            roles.object = dc_replace(roles.object, description=dc_replace(d, nouns=before.nouns))
    if roles.rejected is None:
        return roles
    same_role = roles.rejected_role  # the phrase "one" stands beside
    for name, source in ((same_role, "rejected"), ("rejected", same_role)):
        p, q = getattr(roles, name), getattr(roles, source)
        if p is None or q is None or not q.description.nouns:
            continue
        if not _says_one(p, p.description):
            continue
        nouns = q.description.nouns
        setattr(roles, name, dc_replace(p, description=dc_replace(p.description, nouns=nouns)))
    return roles


def _says_one(p: Phrase, d: Description) -> bool:
    """'the yellow one', 'the bigger one': a phrase with modifiers and no noun of its own."""
    return not (d.nouns or p.bare or d.relation or d.anything) and bool(
        d.colours or d.sizes or d.extreme
    )


def _only(ref: Reference, twin_id: str) -> Reference:
    """One of the things "all the cubes" means, as a reference of its own."""
    return replace(ref, candidates=(twin_id,), scores=(1.0,), ambiguous=False, deictic=False)


def _goal_shared(moves: list[Understanding]) -> list[Understanding]:
    """Objects said together with no goal ("the red cube and the blue cube", "pick up the cup
    and the ball"): each later one goes where the one before is taught to go."""
    if any(m.destination is not None or m.same or m.listed for m in moves):
        return moves
    return [moves[0], *(replace(m, same=True) for m in moves[1:])]


def _same_as(u: Understanding, before: Understanding) -> Understanding:
    """'do the same with the blue cube': the move before, with this move's object."""
    return replace(
        before,
        object=u.object,
        text=u.text,
        rejected=None,
        force=u.force if u.force is not None else before.force,
        release=u.release or before.release,
    )


def _person(words: str) -> Reference:
    return Reference(words, False, (PERSON,), (1.0,), False, "destination")


def _polarity(core: list[str]) -> tuple[str | None, list[str]]:
    """A leading yes or no (and what follows it); weak yes-words before more words are dropped."""
    i = 0
    while i < len(core) and core[i] in _PUNCT:
        i += 1
    if i >= len(core):
        return None, core
    after = lambda p: core[i + len(p) :]  # noqa: E731
    found = match_at(core, i, lx.CONFIRM)
    if found and not (found == ("right",) and i + 1 < len(core) and core[i + 1] not in _PUNCT):
        return "confirm", after(found)
    found = match_at(core, i, lx.REJECT)
    if found:
        return "reject", after(found)
    if core[i] in lx.NEGATIONS:
        return "reject", core[i:]
    found = match_at(core, i, lx.WEAK_CONFIRM)
    if found:
        return None, after(found)
    return None, core


def _correction_split(core: list[str]) -> tuple[list[str], list[str]] | None:
    """'put it in the box, no wait, in the tray': what was said before and the correction after.

    A correction mark counts after a comma or full stop; "I mean", "or rather" count anywhere
    after the first word. An utterance that *starts* with "no" is a rejection, not this.
    """
    for k in range(1, len(core)):
        after_pause = core[k - 1] in _PUNCT
        mark = match_at(core, k, lx.SELF_CORRECTIONS) or (
            match_at(core, k, lx.REJECT) if after_pause else None
        )
        if mark and any(t not in _PUNCT for t in core[:k]):
            return core[:k], core[k + len(mark) :]
    return None


def _corrected(before: Understanding, correction: Understanding) -> Understanding:
    """The first understanding with what the correction says instead; "it" keeps the named object."""
    if correction.intent not in ("teach", "reject"):
        return before
    obj = (
        correction.object
        if correction.object is not None and not correction.object.anaphoric
        else None
    )
    changes: dict[str, Any] = {
        "object": obj,
        "destination": correction.destination,
        "release": correction.release,
        "force": correction.force,
        "lift": correction.lift,
        "approach": correction.approach,
    }
    kept = {k: v for k, v in changes.items() if v is not None}
    if not kept:
        return before
    intent = before.intent if before.intent in ("teach", "reject") else correction.intent
    return replace(before, intent=intent, **kept)


def _about_dialogue(words: Sequence[str]) -> str:
    """A question about the dialogue itself, by its cues anywhere ("so what do you still need?",
    "I really don't know how this works"): status or help; anything else is not understood."""
    for intent, cues in (("help", lx.HELP_CUES), ("status", lx.STATUS_CUES)):
        if any(match_at(words, i, cues) for i in range(len(words))):
            return intent
    return "unknown"


def _handover_requests(tokens: list[str]) -> list[str]:
    """'can I have the ball' -> 'give me the ball'; but 'I'd like the apple in the basket' wants it
    put somewhere else -> 'put the apple in the basket'. A modal opening a question ("can the
    apple go in the basket?") is no "can"."""
    if (
        len(tokens) > 1
        and tokens[0] in _MODALS
        and (tokens[1] in lx.DETERMINERS or tokens[1] in ("we", "it"))
    ):
        tokens = tokens[1:]
    for i in range(len(tokens)):
        found = match_at(tokens, i, lx.HANDOVER_REQUESTS)
        if found:
            rest = tokens[i + len(found) :]
            elsewhere = any(match_at(rest, k, lx.DEST_PREPS) for k in range(len(rest)))
            return tokens[:i] + (["put"] if elsewhere else ["give", "me"]) + rest
    return tokens


def _command_table() -> dict[tuple[str, ...], str]:
    table: dict[tuple[str, ...], str] = {}
    for intent, options in (
        *lx.COMMANDS.items(),
        ("confirm", lx.CONFIRM),
        ("confirm", lx.WEAK_CONFIRM),
        ("reject", lx.REJECT),
    ):
        for p in options:
            table.setdefault(p, intent)
    return table
