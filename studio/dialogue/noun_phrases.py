"""Noun phrases and their roles: which words are the Object and which the Destination.

The grammar is small and driven by the scene's nouns: a noun phrase is
``[det] modifiers* (scene noun | "one" | "thing") [relation landmark]`` or a pronoun
("it", "this", "that one"); its role comes from the verb structure (pick/grab/take X,
put/place/move/bring X in/into/on/to Y, give/hand me X) and, for a bare answer such as
"the box", from what the words can ground to (graspable twins are Objects,
containers and surfaces Destinations).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from studio.dialogue import lexicon as lx
from studio.dialogue.grounding import Description
from studio.dialogue.relations import REGISTRY, Registry
from studio.dialogue.tokens import match_at
from studio.dialogue.vocabulary import Vocabulary

_COPULA = frozenset({"is", "are", "was"})
_RELATIVE = lx.phrases("that is", "which is", "that are", "which are", "that sits", "that", "which")
_COLOUR_MODIFIERS = frozenset("light dark bright pale deep".split())
_EXCEPT = lx.phrases("but", "except", "except for", "other than", "apart from", "but not", "save")
_ANYTHING = frozenset("anything something whatever".split())
_CONTAINED_PREPS = frozenset({"in", "inside", "on", "within"})
_VERBS = lx.PICK_VERBS | lx.PLACE_VERBS | lx.GIVE_VERBS
#: Verbs that hand a thing to someone: with no Destination they mean the person.
_HANDING = frozenset({"give", "hand", "pass"})


@dataclass(frozen=True)
class Phrase:
    """A noun phrase as said: its words, whether it points, and what it describes."""

    text: str
    description: Description
    deictic: bool = False
    pronoun: bool = False  # "it", "them": may stand for the object named before
    unknown_head: bool = False  # ends in a word no twin is called ("the purple elephant")

    @property
    def bare(self) -> bool:
        """Only a pointing word ("this", "that one", "it"): grounding needs the gesture."""
        return self.deictic and not self.description.says_anything


@dataclass
class Roles:
    """What the role pass found: the Object, the Destination (or the person), a rejected phrase."""

    object: Phrase | None = None
    destination: Phrase | None = None
    person: str | None = (
        None  # the words that named the person as Destination ("me", "hand it over")
    )
    rejected: Phrase | None = None
    rejected_role: str = "object"
    verbs: list[str] = field(default_factory=list)
    other: bool = False  # "the other cube": a correction
    subject_verb: bool = (
        False  # "this goes in the drawer": the phrase before the verb is the Object
    )


class RelationWords:
    """The words of a relation registry, as the reader matches them."""

    def __init__(self, registry: Registry) -> None:
        self.relations = tuple(p for p, _ in registry.relations)
        self.relation_kind = dict(registry.relations)
        self.positions = tuple(p for p, _ in registry.positions)
        self.position_kind = dict(registry.positions)
        self.extremes = registry.extremes
        self.between = registry.phrases_of(2)
        self.sides = dict(registry.sides)
        #: height words before an undeclared part ("the bottom tier of the stand")
        self.heights = {
            "top": "top", "bottom": "bottom", "upper": "top", "lower": "bottom",
            "highest": "top", "lowest": "bottom", "uppermost": "top",
        }  # fmt: skip
        self.part_words = registry.part_words
        #: first words of a Destination preposition, a relation or a position phrase
        self.place_starts = frozenset(
            p[0] for p in (*lx.DEST_PREPS, *self.relations, *self.positions)
        )


class NounPhraseReader:
    """Reads noun phrases with one scene's vocabulary and one registry's relation words."""

    def __init__(self, vocabulary: Vocabulary, registry: Registry = REGISTRY) -> None:
        self.vocabulary = vocabulary
        self.words = RelationWords(registry)

    def read(
        self,
        tokens: Sequence[str],
        i: int,
        relations: bool = True,
        contained: bool = False,
        contained_generic: bool = False,
        places: bool = False,
    ) -> tuple[Phrase, int] | None:
        """The noun phrase starting at ``i`` and the index after it, or None."""
        t = tokens[i]
        if t in ("it", "them"):
            if i + 1 < len(tokens) and tokens[i + 1] in _COPULA:
                return None
            return Phrase(t, Description(text=t), deictic=True, pronoun=True), i + 1
        det = t if t in lx.DETERMINERS else None
        j = i + (1 if det else 0)
        part = self._part(tokens, i, j)
        if part is not None:
            return part
        mods: dict[str, list[str]] = {"colours": [], "sizes": [], "shapes": []}
        extreme: str | None = None
        ordinal: int | None = None
        other = False
        nouns: dict[str, float] | None = None
        head: str | None = None  # the head noun as said ("cube", "coffee table")
        generic = False
        unknown_mods = 0
        set_aside: list[str] = []  # words read past: "acme" in "the acme red cube"
        while j < len(tokens):
            w = tokens[j]
            noun = self.vocabulary.noun_at(tokens, j)
            if noun and w in lx.GENERIC_HEADS and noun[0] == 1 and max(noun[1].values()) < 1.0:
                noun = None  # "the tool nearest to you" is any tool, not the "tool box"
            if noun and self._compound_modifier(tokens, j, noun[0]):
                j += noun[0]  # "the coffee table": the head is "table", not "coffee"
                continue
            height = w in self.words.extremes and max(noun[1].values()) < 1.0 if noun else False
            if noun and (
                noun[0] > 1
                or not (self._is_modifier(w) or height)  # "the top pot": "top" of "table top"
                or not self._more_phrase(tokens, j + 1)
            ):
                nouns, head, j = noun[1], " ".join(tokens[j : j + noun[0]]), j + noun[0]
                break
            if w in self.vocabulary.colour_vocabulary:
                mods["colours"].append(w)
            elif (
                w in ("and", "or", ",")
                and mods["colours"]
                and j + 1 < len(tokens)
                and tokens[j + 1] in self.vocabulary.colour_vocabulary
            ):
                pass  # "the black and red ball": one ball of both colours
            elif (
                w in _COLOUR_MODIFIERS
                and j + 1 < len(tokens)
                and tokens[j + 1] in self.vocabulary.colour_vocabulary
            ):
                pass
            elif w in lx.SIZES:
                mods["sizes"].append(w)
            elif w in lx.SHAPES:
                mods["shapes"].append(w)
            elif w in lx.ORDINALS:
                ordinal = lx.ORDINALS[w]
            elif w in self.words.extremes and not (
                w in ("left", "right", "back", "front") and _followed_by(tokens, j, "of")
            ):
                extreme = self.words.extremes[w]
            elif w in ("other", "another"):
                other = True
            elif self._skippable(tokens, j, unknown_mods):
                unknown_mods += 1
                if w not in lx.INTENSIFIERS:
                    set_aside.append(w)
            elif (
                w in lx.GENERIC_HEADS
                and w not in ("one", "ones")
                and self.vocabulary.noun_at(tokens, j + 1) is not None
            ):
                pass  # "the toy box", "the tool tray": a kind before the scene's noun
            elif w in lx.GENERIC_HEADS:
                generic = True
                j += 1
                break
            else:
                break
            j += 1
        if nouns is None:
            partitive = self._partitive(tokens, j)
            if partitive is not None:
                nouns, j = partitive
                head = tokens[j - 1]
        said_mods = any(mods.values()) or extreme or ordinal or other
        unknown_head = (
            nouns is None
            and not generic
            and j < len(tokens)
            and tokens[j].isalpha()
            and tokens[j] not in self.vocabulary.known
            and bool(said_mods or det)
        )
        if unknown_head:
            j += 1
        if nouns is None and not generic and not unknown_head:
            if det in lx.DEICTIC_DETERMINERS and not said_mods:
                if j < len(tokens) and tokens[j] in _COPULA:
                    return None
                return Phrase(det, Description(text=det), deictic=True), j
            if not (mods["colours"] or (det and said_mods)):
                return None
        desc = Description(
            nouns=tuple(sorted((nouns or {}).items())),
            head=head or (tokens[j - 1] if unknown_head else None),
            colours=tuple(mods["colours"]),
            sizes=tuple(mods["sizes"]),
            shapes=tuple(mods["shapes"]),
            extreme=extreme,
            ordinal=ordinal,
            other=other,
            set_aside=tuple(set_aside),
        )
        if relations:
            desc, j = self._relation(
                tokens,
                j,
                desc,
                contained or (generic and nouns is None and contained_generic),
                places,
            )
        text = " ".join(tokens[i:j])
        desc = Description(**{**desc.__dict__, "text": text})
        return Phrase(
            text, desc, deictic=det in lx.DEICTIC_DETERMINERS, unknown_head=unknown_head
        ), j

    def _adjectives(
        self, tokens: Sequence[str], k: int
    ) -> tuple[dict[str, tuple[str, ...]], int] | None:
        """Colour, size and shape words after 'that is' ("the block that is blue")."""
        said: dict[str, tuple[str, ...]] = {"colours": (), "sizes": (), "shapes": ()}
        start = k
        while k < len(tokens):
            w = tokens[k]
            kind = (
                "colours"
                if w in self.vocabulary.colour_vocabulary
                else "sizes"
                if w in lx.SIZES
                else "shapes"
                if w in lx.SHAPES
                else None
            )
            if kind is None:
                break
            said[kind] += (w,)
            k += 1
        return (said, k) if k > start else None

    def _skippable(self, tokens: Sequence[str], j: int, skipped: int) -> bool:
        """A word the grammar does not know before the rest of a noun phrase ("the claw hammer",
        "the kitchen counter", "the very left one"): a modifier that does not change which twin."""
        w = tokens[j]
        if w in lx.INTENSIFIERS:
            return j + 1 < len(tokens) and (
                tokens[j + 1] in self.words.extremes or tokens[j + 1] in lx.SIZES
            )
        unknown = w.isalpha() and w not in self.vocabulary.known
        if not unknown or skipped >= 3:
            return False
        k = j + 1  # the modifiers the grammar knows may follow: "the acme red cube", and up to
        # three unknown words in all: "the heavy ceramic mug", "the acme super duck"
        while (
            k < len(tokens)
            and (
                self._is_modifier(tokens[k])
                or (self._unknown(tokens, k) and k - j < 3)
                or (tokens[k] in lx.GENERIC_HEADS and tokens[k] not in ("one", "ones"))
            )
            and self.vocabulary.noun_at(tokens, k) is None  # "ball" is a shape and a noun
        ):
            k += 1
        return self.vocabulary.noun_at(tokens, k) is not None

    def _compound_modifier(self, tokens: Sequence[str], j: int, n: int) -> bool:
        """A scene noun right before another ("coffee table", "cup holder") modifies it: the
        last noun is the head. Only when the first is a partial name (the "coffee" of "coffee
        cup") or the two are a name and a different twin's full name."""
        after = self.vocabulary.noun_at(tokens, j + n)
        if after is None:
            return False
        first = self.vocabulary.noun_at(tokens, j)
        if first is None or self.vocabulary.nouns.get(tuple(tokens[j : j + n + after[0]])):
            return False  # the two words are one name ("rubber duck")
        partial = max(first[1].values()) < 1.0
        if (
            partial
            and n == 1
            and (tokens[j] in self.words.extremes or self._is_modifier(tokens[j]))
        ):
            return False  # "the top pot": a height, though "table top" names the table
        return partial or not set(first[1]) & set(after[1])

    def _partitive(self, tokens: Sequence[str], j: int) -> tuple[dict[str, float], int] | None:
        """'the bigger of the two sponges', 'one of the nuts': the noun said after "of"."""
        if j >= len(tokens) or tokens[j] != "of":
            return None
        k = j + 1
        while k < len(tokens) and (
            tokens[k] in lx.DETERMINERS
            or tokens[k] in lx.NUMBER_WORDS
            or tokens[k][:1].isdigit()
            or tokens[k] in ("all", "both")
        ):
            k += 1
        noun = self.vocabulary.noun_at(tokens, k) if k < len(tokens) else None
        return (noun[1], k + noun[0]) if noun else None

    def _unknown(self, tokens: Sequence[str], k: int) -> bool:
        """A word neither the scene nor the grammar knows ("pocket", "tier", "acme")."""
        return k < len(tokens) and tokens[k].isalpha() and tokens[k] not in self.vocabulary.known

    def _is_modifier(self, w: str) -> bool:
        return w in self.vocabulary.colour_vocabulary or w in lx.SIZES or w in lx.SHAPES

    def _more_phrase(self, tokens: Sequence[str], j: int) -> bool:
        """Whether a noun or head word follows (so 'orange' in 'orange one' is a colour)."""
        if j >= len(tokens):
            return False
        w = tokens[j]
        return (
            w in lx.GENERIC_HEADS
            or self.vocabulary.noun_at(tokens, j) is not None
            or self.vocabulary.part_at(tokens, j) is not None
            or self._is_modifier(w)
        )

    def _relation(
        self,
        tokens: Sequence[str],
        j: int,
        desc: Description,
        contained: bool,
        places: bool = False,
    ) -> tuple[Description, int]:
        """'... left of the mug', '... nearest to you', '... on the left', '... from the tray'."""
        k = j
        rel = match_at(tokens, k, _RELATIVE)
        if rel:
            k += len(rel)
            adjectives = self._adjectives(tokens, k)
            if adjectives:
                said, k = adjectives
                desc = _with(
                    desc,
                    colours=desc.colours + said["colours"],
                    sizes=desc.sizes + said["sizes"],
                    shapes=desc.shapes + said["shapes"],
                )
                j = k
        between = None if places else self._between(tokens, k, desc)
        if between is not None:
            return between
        position = match_at(tokens, k, self.words.positions)
        after = k + len(position) if position else k
        undeclared = (  # "on the bottom tier of the rack": a part of the rack, not a position
            after < len(tokens)
            and (tokens[after] in self.words.part_words or self._unknown(tokens, after))
            and _followed_by(tokens, after, "of")
        )
        if position and (
            undeclared or self._more_phrase(tokens, after) or _followed_by(tokens, after - 1, "of")
        ):
            position = None  # "on the left tray", "in the middle of the table": the next phrase
        relation = match_at(tokens, k, self.words.relations)
        if position and (not relation or len(position) >= len(relation)):
            kind = self.words.position_kind[position]
            if kind.startswith(("near_", "far_")) or desc.extreme is None:
                return _with(
                    desc,
                    extreme=kind
                    if desc.ordinal is None or kind in ("left", "right")
                    else desc.extreme,
                ), k + len(position)
        if relation and not places:
            kind = self.words.relation_kind[relation]
            landmark, end = self._landmark(tokens, k + len(relation))
            if landmark is not None:
                return _with(desc, relation=kind, landmark=landmark), end
        source = match_at(tokens, k, lx.SOURCE_PREPS)
        if source is None and contained and k < len(tokens) and tokens[k] in _CONTAINED_PREPS:
            source = (tokens[k],)
        if source:
            landmark, end = self._landmark(tokens, k + len(source))
            if isinstance(landmark, Description):
                return _with(desc, relation="in", landmark=landmark), end
        return desc, j

    def _part(self, tokens: Sequence[str], i: int, j: int) -> tuple[Phrase, int] | None:
        """'the lower drawer (of the desk)', "the desk's lower drawer", 'the front of the table':
        a place in or on a twin. A declared part is found by its noun; a twin without declared
        parts still has its sides ("the front of the table")."""
        found = self.vocabulary.part_at(tokens, j)
        if found is not None:
            n, pairs = found
            whole, end = self._of_whole(tokens, j + n)
            owners = {twin for twin, _ in pairs}
            if whole is not None:
                owners &= {twin for twin, _ in whole.nouns} or owners
            part_ids = {p for twin, p in pairs if twin in owners}
            if owners:  # else a part's name said of another twin: "the left side of the plate"
                base = whole if whole is not None else Description()
                nouns = tuple((twin, 1.0) for twin in sorted(owners))
                said = min(part_ids) if len(part_ids) == 1 else None  # "the drawer": one of two
                return self._part_phrase(tokens, i, end, _with(base, nouns=nouns, part=said))
        noun = self.vocabulary.noun_at(tokens, j)
        if noun is not None:  # "the desk lower drawer" (from "the desk's lower drawer")
            after = self.vocabulary.part_at(tokens, j + noun[0])
            if after is not None:
                owners = {twin for twin, _ in after[1]} & set(noun[1])
                part_ids = {p for twin, p in after[1] if twin in owners}
                if len(part_ids) == 1:
                    desc = Description(
                        nouns=tuple((o, 1.0) for o in sorted(owners)), part=min(part_ids)
                    )
                    return self._part_phrase(tokens, i, j + noun[0] + after[0], desc)
            k = j + noun[0]  # "the toolbox's right side" (from "the toolbox right side")
            side = self.words.sides.get(tokens[k]) if k + 1 < len(tokens) else None
            scene = self.vocabulary.scene
            if (
                side
                and (tokens[k + 1] in self.words.part_words or self._unknown(tokens, k + 1))
                and any(scene.twin(t).is_destination for t in noun[1])
            ):
                desc = Description(
                    nouns=tuple(sorted(noun[1].items())), part=side, head=" ".join(tokens[j:k])
                )
                return self._part_phrase(tokens, i, k + 2, desc)
        return self._side_of(tokens, i, j)

    def _side_of(self, tokens: Sequence[str], i: int, j: int) -> tuple[Phrase, int] | None:
        """'the back of the table', 'the left half of the toolbox', and a part the scene does not
        declare: 'the left pocket of the organizer' is the organizer at its left, 'the bottom
        tier of the stand' the stand (its lowest level if it has levels)."""
        if j >= len(tokens) or tokens[i] != "the":
            return None
        side = self.words.sides.get(tokens[j]) or self.words.heights.get(tokens[j])
        k = j + 1 if side else j
        noun = k < len(tokens) and self.vocabulary.noun_at(tokens, k) is None
        partish = noun and (tokens[k] in self.words.part_words or self._unknown(tokens, k))
        of = k + 1 if partish else k
        if (side is None and not partish) or tokens[of : of + 1] != ["of"]:
            return None
        if i and tokens[i - 1] == "to" and side in ("left", "right") and not partish:
            return None  # "to the left of the bottle" is beside the bottle, not a side of it
        if side in self.words.heights.values() and not partish:
            return None  # "the top of the box": read as before, a height
        whole, end = self._of_whole(tokens, of)
        scene = self.vocabulary.scene
        if whole is None or not any(scene.twin(t).is_destination for t, _ in whole.nouns):
            return None
        return self._part_phrase(tokens, i, end, _with(whole, part=side))

    def part_at(self, tokens: Sequence[str], i: int) -> bool:
        """Whether a part phrase ("the lower drawer", "the back of the table") starts at ``i``."""
        if i >= len(tokens):
            return False
        j = i + (1 if tokens[i] in lx.DETERMINERS else 0)
        return j < len(tokens) and self._part(tokens, i, j) is not None

    def _of_whole(self, tokens: Sequence[str], k: int) -> tuple[Description | None, int]:
        """'of the desk' after a part noun: the whole's description, or None."""
        if k >= len(tokens) or tokens[k] not in ("of", "in", "on"):
            return None, k
        found = self.read(tokens, k + 1, relations=False) if k + 1 < len(tokens) else None
        if found is None or found[0].bare or found[0].unknown_head:
            return None, k
        return found[0].description, found[1]

    @staticmethod
    def _part_phrase(
        tokens: Sequence[str], i: int, end: int, desc: Description
    ) -> tuple[Phrase, int]:
        text = " ".join(tokens[i:end])
        return Phrase(text, _with(desc, text=text)), end

    def _between(
        self, tokens: Sequence[str], k: int, desc: Description
    ) -> tuple[Description, int] | None:
        """'... between the mug and the box' (also "in between"): two landmarks."""
        found = match_at(tokens, k, self.words.between)
        if found is None:
            return None
        first, end = self._landmark(tokens, k + len(found))
        if not isinstance(first, Description) or end >= len(tokens) or tokens[end] != "and":
            return None
        second, end = self._landmark(tokens, end + 1)
        if not isinstance(second, Description):
            return None
        return _with(desc, relation="between", landmark=first, landmark2=second), end

    def _landmark(self, tokens: Sequence[str], k: int) -> tuple[Description | str | None, int]:
        if k >= len(tokens):
            return None, k
        for words, name in ((lx.PERSON_WORDS, "person"), (lx.ROBOT_WORDS, "robot")):
            found = match_at(tokens, k, words)
            if found:
                return name, k + len(found)
        np = self.read(tokens, k, relations=False)
        if np is None or np[0].bare or np[0].unknown_head:
            return None, k
        return np[0].description, np[1]


class RoleReader:
    """Assigns noun phrases to Object and Destination by the verb structure of the utterance."""

    def __init__(self, reader: NounPhraseReader, guess_role: Callable[[Phrase], str]) -> None:
        self.reader = reader
        self.guess_role = guess_role

    def roles(self, tokens: Sequence[str], confirming: bool = False) -> Roles:
        r = Roles(subject_verb=any(t in lx.SUBJECT_VERBS for t in tokens))
        expect: str | None = None
        negate = False
        handover = False
        last_verb: str | None = None
        places = any(t in lx.PLACE_VERBS or t in _HANDING or t in lx.SUBJECT_VERBS for t in tokens)
        object_end = destination_end = -1
        i = 0
        while i < len(tokens):
            t = tokens[i]
            exception = match_at(tokens, i, _EXCEPT)
            if exception and r.object is not None and object_end == i:
                negate, i = True, i + len(exception)  # "anything but the red cube"
                continue
            if exception and r.destination is not None and destination_end == i:
                negate, i = True, i + len(exception)  # "in any tray but the left one"
                expect = "destination"
                continue
            if t in lx.CLAUSE_BREAKS:
                expect, negate, i = None, False, i + 1
                continue
            if t in lx.NEGATIONS:
                negate, i = True, i + 1
                continue
            if t in _ANYTHING and r.object is None and expect in ("object", None):
                r.object = Phrase(t, Description(text=t, anything=True))
                i += 1
                object_end = i
                continue
            deixis = match_at(tokens, i, lx.PLACE_DEIXIS)
            if deixis and negate:
                words = " ".join(deixis)
                r.rejected, r.rejected_role = (
                    Phrase(words, Description(text=words), deictic=True),
                    "destination",
                )
                negate, i = False, i + len(deixis)
                continue
            if deixis and not places and r.object is not None and object_end == i:
                r.object = replace(
                    r.object, deictic=True
                )  # "the cube over there": where it is, pointed at
                i += len(deixis)
                continue
            if deixis:
                if last_verb in lx.GIVE_VERBS and deixis[-1] == "here":
                    r.person = r.person or " ".join(deixis)
                elif r.destination is None and r.person is None:
                    words = " ".join(deixis)
                    r.destination = Phrase(words, Description(text=words), deictic=True)
                expect, i = None, i + len(deixis)
                continue
            person = match_at(tokens, i, lx.PERSON_WORDS)
            if person and (expect == "destination" or last_verb in lx.GIVE_VERBS):
                r.person = r.person or " ".join(person)
                expect, i = None, i + len(person)
                continue
            if t in _VERBS and not (i > 0 and tokens[i - 1] in lx.DETERMINERS):
                # "don't pick the red cube": the negation before a picking verb is its object's
                # ("don't drop it" is a manner: Release place)
                negated_verb = i > 0 and tokens[i - 1] in lx.NEGATIONS and t in lx.PICK_VERBS
                last_verb, expect, negate, i = t, "object", negate and negated_verb, i + 1
                r.verbs.append(t)
                continue
            after_source = (
                self._after_source(tokens, i) if r.object is not None and expect is None else None
            )
            if after_source is not None:
                i = after_source  # "pick the sponge up off the counter": where it is, not where it goes
                continue
            prep = match_at(tokens, i, lx.DEST_PREPS)
            if t in lx.PARTICLES and (prep is None or len(prep) == 1):
                handover = handover or (t == "over" and last_verb in _HANDING)
                if not (t == "over" and prep and last_verb not in _HANDING):
                    i += 1
                    continue
            relation = match_at(tokens, i, self.reader.words.relations) if prep else None
            if relation and prep and self.reader.part_at(tokens, i + len(prep)):
                relation = None  # "at the back of the table": a side of the table, not behind it
            if prep and not (relation and len(relation) > len(prep)):
                expect, i = "destination", i + len(prep)
                continue
            beside = (
                self._beside(tokens, i)
                if r.object is not None and last_verb in lx.PLACE_VERBS
                else None
            )
            if beside is not None:
                phrase, i = beside
                if r.destination is None and r.person is None:
                    r.destination = phrase
                continue
            # "take the cup on the shelf (and put it on the tray)": after a picking verb, a place
            # phrase says where the Object is now unless it is that verb's only goal
            contained = (
                last_verb in lx.PICK_VERBS
                and (not places or _verb_after(tokens, i, lx.PLACE_VERBS | _HANDING))
            ) or (
                last_verb in lx.PLACE_VERBS
                and expect == "object"
                and self._goals_after(tokens, i) > 1
            )  # "move the jar on the rack onto the plate": where it is, then where it goes
            placing_object = (
                expect == "object"
                and last_verb in lx.PLACE_VERBS
                and not self._later_prep(tokens, i)
            )
            found = self.reader.read(
                tokens, i, contained=contained, contained_generic=not r.verbs, places=placing_object
            )
            if found is None:
                i += 1
                continue
            phrase, i = found
            self._assign(r, phrase, expect, negate, confirming)
            object_end = i if r.object is phrase else -1
            destination_end = i if r.destination is phrase else -1
            expect, negate = None, False
        if (
            r.person is None
            and r.destination is None
            and (handover or (last_verb in _HANDING and r.object))
        ):
            r.person = "over" if handover else last_verb
        return r

    def _beside(self, tokens: Sequence[str], i: int) -> tuple[Phrase, int] | None:
        """'(put it) next to the mug': a place by a landmark, on whatever the landmark stands on;
        '(put it) between the mug and the box': a place between two."""
        between = self.reader._between(tokens, i, Description())
        if between is not None:
            desc, end = between
            words = " ".join(tokens[i:end])
            return Phrase(words, _with(desc, text=words)), end
        relation = match_at(tokens, i, self.reader.words.relations)
        if relation is None:
            return None
        landmark, end = self.reader._landmark(tokens, i + len(relation))
        if not isinstance(landmark, Description):
            return None
        words = " ".join(tokens[i:end])
        desc = Description(
            text=words, relation=self.reader.words.relation_kind[relation], landmark=landmark
        )
        return Phrase(words, desc), end

    def _after_source(self, tokens: Sequence[str], i: int) -> int | None:
        """The index after 'off the counter' / 'from the tray' at ``i``, or None."""
        source = match_at(tokens, i, lx.SOURCE_PREPS)
        if source is None or i + len(source) >= len(tokens):
            return None
        found = self.reader.read(tokens, i + len(source), relations=False)
        return found[1] if found is not None else None

    def _goals_after(self, tokens: Sequence[str], i: int) -> int:
        """How many Destination prepositions follow ``i`` (each starting a phrase)."""
        positions = self.reader.words.positions
        relations = self.reader.words.relations
        count, k = 0, i + 1
        while k < len(tokens):
            if tokens[k] not in self.reader.words.place_starts:
                k += 1
                continue
            skip = match_at(tokens, k, relations) or match_at(tokens, k, positions)
            if skip and self.reader._more_phrase(tokens, k + len(skip)):
                skip = None  # "to the right crate": a goal whose phrase starts with a side
            after_det = tokens[k - 1] in lx.DETERMINERS  # "the in-tray" is a name
            prep = None if skip or after_det else match_at(tokens, k, lx.DEST_PREPS)
            if prep is not None and self._nowhere_here(tokens, k + len(prep)):
                prep = None  # "on the bench in the workshop": a place the scene does not hold
            count += prep is not None  # "nearest to the mug", "on the left" say which, not where
            k += len(skip or prep or (tokens[k],))
        return count

    def _nowhere_here(self, tokens: Sequence[str], k: int) -> bool:
        """Whether the phrase at ``k`` names nothing in the scene ("the workshop", "the garage"):
        a place that only says where the landmark before it is."""
        found = self.reader.read(tokens, k, relations=False) if k < len(tokens) else None
        return found is not None and found[0].unknown_head and not found[0].description.nouns

    def _later_prep(self, tokens: Sequence[str], i: int) -> bool:
        """Whether a Destination preposition follows (one inside "next to" does not count)."""
        k = i + 1
        while k < len(tokens):
            relation = match_at(tokens, k, self.reader.words.relations)
            if relation:
                k += len(relation)
            elif match_at(tokens, k, lx.DEST_PREPS):
                return True
            else:
                k += 1
        return False

    def _assign(
        self, r: Roles, phrase: Phrase, expect: str | None, negate: bool, confirming: bool
    ) -> None:
        if negate:
            r.rejected = phrase
            generic = not phrase.description.nouns and r.destination is not None
            r.rejected_role = (
                expect
                if expect in ("object", "destination")
                else "destination"
                if generic  # "in the bin, but not the left one"
                else self.guess_role(phrase)
            )
            return
        r.other = r.other or phrase.description.other
        if phrase.bare:
            if expect == "destination":
                if r.destination is None and r.person is None:
                    r.destination = phrase
            elif r.object is None and (
                r.verbs or r.subject_verb or not (confirming or phrase.pronoun)
            ):
                r.object = phrase
            return
        role = expect if expect in ("object", "destination") else self.guess_role(phrase)
        if role == "object" and (r.object is None or r.object.bare):
            r.object = phrase
        elif (
            role == "object" and r.destination is None and self.guess_role(phrase) == "destination"
        ):
            r.destination = phrase
        elif role == "destination" and r.destination is None and r.person is None:
            r.destination = phrase
        elif role == "destination" and r.destination is not None and phrase.unknown_head:
            said = r.destination.description  # "on the bench in the workshop": mentioned
            words = tuple(w for w in phrase.text.split() if w not in lx.DETERMINERS)
            r.destination = replace(
                r.destination, description=_with(said, set_aside=said.set_aside + words[-1:])
            )


def _with(desc: Description, **changes: object) -> Description:
    return Description(**{**desc.__dict__, **changes})


def _followed_by(tokens: Sequence[str], j: int, word: str) -> bool:
    return j + 1 < len(tokens) and tokens[j + 1] == word


def _verb_after(tokens: Sequence[str], i: int, verbs: frozenset[str]) -> bool:
    """Whether one of ``verbs`` comes after ``i`` as a verb (not "the lower cup")."""
    return any(
        t in verbs and tokens[k - 1] not in lx.DETERMINERS
        for k, t in enumerate(tokens[i + 1 :], i + 1)
    )
