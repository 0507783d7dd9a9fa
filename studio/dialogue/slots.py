"""The manner slots of an utterance: Force, Postgrasp lift, approach, Release, pose labels.

These say *how*, not *what*, and are read (and removed) before the noun phrases, so
"lift it 30 cm from above" leaves just "lift it" for the grammar. Numbers may be digits
("20 N", "0,3 m") or words ("twenty newtons", "half a metre").
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from studio.dialogue import lexicon as lx
from studio.dialogue.relations import REGISTRY
from studio.dialogue.tokens import match_at, number, remove_phrases

_NUMBER_ONLY_BEFORE_UNIT = frozenset({"a", "an", "one"})
_LABEL_VERBS = frozenset("set save store mark record remember teach use define".split())
#: Words after which "from you" is a distance, not a view ("the fruit farthest from you").
_DISTANCE = frozenset("away far farther further distant apart most".split())
_MINUS = frozenset({"minus", "negative"})
_VIEW_STARTS = frozenset(p[0] for options in lx.PERSPECTIVES.values() for p in options)
_LABEL_TAILS = frozenset("here now pose position point".split())


@dataclass
class Manner:
    force: float | None = None
    lift: float | None = None
    approach: str | None = None
    release: str | None = None
    pose_label: str | None = None


def read_number(tokens: Sequence[str], i: int) -> tuple[float, int] | None:
    """A number at ``i`` (digits or English words) and how many tokens it spans."""
    if i >= len(tokens):
        return None
    if tokens[i] in _MINUS:  # "minus 30 cm": read as written, refused when taught
        found = read_number(tokens, i + 1)
        return (-found[0], found[1] + 1) if found else None
    v = number(tokens[i])
    if v is not None:
        return v, 1
    total, current, j = 0.0, 0.0, i
    while j < len(tokens) and tokens[j] in lx.NUMBER_WORDS:
        w = tokens[j]
        if w == "hundred":
            current = (current or 1) * 100
        elif w in ("half", "quarter"):
            current += lx.NUMBER_WORDS[w]
            if j + 1 < len(tokens) and tokens[j + 1] in ("a", "an"):
                j += 1
        else:
            current += lx.NUMBER_WORDS[w]
        j += 1
        if w in ("a", "an") and j < len(tokens) and tokens[j] in ("half", "quarter"):
            current = 0.0  # "a half": the article is no number
        if j < len(tokens) and tokens[j] == "and":
            j += 1 if j + 1 < len(tokens) and tokens[j + 1] in lx.NUMBER_WORDS else 0
    total += current
    return (total, j - i) if j > i else None


def take_pose_label(tokens: list[str]) -> tuple[str | None, list[str]]:
    """'this is the pregrasp', 'remember this as the grasp', 'save the postgrasp here'."""
    for i in range(len(tokens)):
        lead = match_at(tokens, i, lx.POSE_LEADS)
        start = i + len(lead) if lead else i
        if lead is None and tokens[i] in _LABEL_VERBS:
            start = (
                i + 1 + (1 if i + 1 < len(tokens) and tokens[i + 1] in ("the", "this", "my") else 0)
            )
        for label, options in lx.POSE_LABELS.items():
            found = match_at(tokens, start, options)
            if found is None:
                continue
            end = start + len(found)
            tail = end < len(tokens) and tokens[end] in _LABEL_TAILS
            if lead or start > i or tail or len(tokens) == len(found):
                end += 1 if tail else 0
                return label, tokens[:i] + tokens[end:]
    return None, tokens


def take_perspective(tokens: list[str]) -> tuple[str | None, list[str]]:
    """'the left cup, seen from you', 'from my side': whose view the spatial words take.

    Read before the fillers (which would drop "robot" from "from the robot's view")."""
    for i in range(len(tokens)):
        if tokens[i] not in _VIEW_STARTS:
            continue
        for view, options in lx.PERSPECTIVES.items():
            found = match_at(tokens, i, options)
            after_relation = i > 0 and (
                tokens[i - 1] in REGISTRY.extremes or tokens[i - 1] in _DISTANCE
            )
            if found and not after_relation and _ends_clause(tokens, i + len(found)):
                return view, tokens[:i] + tokens[i + len(found) :]
    return None, tokens


def _ends_clause(tokens: Sequence[str], k: int) -> bool:
    """A view phrase ends its clause: "from you" in "take the cube from you" does not."""
    return k >= len(tokens) or tokens[k] in lx.CLAUSE_BREAKS


#: "side" after these is a side of a thing ("the toolbox's right side"), not a side grasp
_SIDE_OF = frozenset({"left", "right", "front", "back", "other", "near", "far", "this", "that"})


def take_approach(tokens: list[str]) -> tuple[str | None, list[str]]:
    for approach, options in lx.APPROACHES.items():
        for i in range(len(tokens)):
            found = match_at(tokens, i, options)
            if found == ("side",) and i > 0 and tokens[i - 1] in _SIDE_OF:
                continue
            if found:
                return approach, tokens[:i] + tokens[i + len(found) :]
    return None, tokens


def take_measures(tokens: list[str]) -> tuple[float | None, float | None, list[str]]:
    """Force in newtons and lift in metres, with their words removed."""
    force = lift = None
    lifting = any(t in lx.LIFT_WORDS for t in tokens)
    out: list[str] = []
    i = 0
    while i < len(tokens):
        found = read_number(tokens, i)
        if found is not None:
            value, n = found
            unit = tokens[i + n] if i + n < len(tokens) else ""
            bare_word = tokens[i] in _NUMBER_ONLY_BEFORE_UNIT
            if unit in lx.FORCE_UNITS and force is None:
                force, i = value, i + n + 1
                continue
            if unit in lx.LENGTH_UNITS and lifting and lift is None:
                lift, i = value * lx.LENGTH_UNITS[unit], i + n + 1
                continue
            if not bare_word and force is None and _after_force_word(tokens, i):
                force, i = value, i + n
                continue
        out.append(tokens[i])
        i += 1
    return force, (round(lift, 4) if lift is not None else None), out


def _after_force_word(tokens: Sequence[str], i: int) -> bool:
    """'a force of 20', 'grip strength 30'."""
    back = [
        t for t in tokens[max(0, i - 3) : i] if t not in ("of", "to", "about", "is", "at", "around")
    ]
    return bool(back) and back[-1] in lx.FORCE_WORDS


def take_negated_force(tokens: list[str]) -> tuple[float | None, list[str]]:
    """A soft grip said as what not to do: "don't crush it", "not too hard", "without squashing it".

    Read before the yes/no and the adverbs, so that "not too hard" is neither a rejection nor a
    firm grip. A negated harming verb becomes "hold" (its object stays the Object); a negated
    "too hard" just goes.
    """
    for i, t in enumerate(tokens):
        if t not in lx.NEGATIONS and t != "without":
            continue
        start = i - 1 if i > 0 and tokens[i - 1] in ("do", "does", "please") else i
        for k in range(i + 1, min(i + 5, len(tokens))):
            w = tokens[k]
            if w in lx.CLAUSE_BREAKS:
                break
            if w in lx.CRUSH_WORDS:
                return lx.GENTLE_FORCE, tokens[:start] + ["hold"] + tokens[k + 1 :]
            if (
                w in lx.TOO
                and k + 1 < len(tokens)
                and (tokens[k + 1] in lx.FIRM or tokens[k + 1] == "much")
            ):
                return lx.GENTLE_FORCE, tokens[:start] + tokens[i + 1 : k] + tokens[k + 2 :]
    return None, tokens


def take_release_and_softness(
    tokens: list[str], has_destination_prep: bool
) -> tuple[str | None, float | None, list[str]]:
    """Release ('drop' / 'place') and a Force said as an adverb ('gently', 'firmly').

    A gentle adverb in a placing clause ("place it gently") describes the Release; in a
    gripping clause or on its own ("pick it up gently", "gently") it is a soft grip.
    """
    release = _drop_or_not(tokens)
    force = None
    clauses = _clauses(tokens)
    every_verb = {t for t in tokens if t in lx.PICK_VERBS or t in lx.RELEASE_VERBS}
    kept: list[str] = []
    verbs: list[str] = []
    for clause, joint in clauses:
        # a clause without a verb ("..., but gently") goes with the verb before it
        verbs = [
            t for t in clause if t in lx.PICK_VERBS or t in lx.RELEASE_VERBS or t in lx.DROP_VERBS
        ] or verbs
        for k, t in enumerate(clause):
            soft = t in lx.GENTLE and not _before_colour(clause, k)
            if not soft and t not in lx.FIRM:
                kept.append(t)
                continue
            placing = _placing(verbs, every_verb, t)
            if soft and placing:
                release = release or "place"
            elif soft:
                force = force if force is not None else lx.GENTLE_FORCE
            else:
                force = force if force is not None else lx.FIRM_FORCE
        kept.append(joint)
    if release is None and any(
        t in lx.PLACING_VERBS
        and not (k and tokens[k - 1] in lx.DETERMINERS)
        and (k + 1 == len(tokens) or tokens[k + 1] in lx.DETERMINERS | lx.OBJECT_PRONOUNS)
        for k, t in enumerate(tokens)
    ):
        release = "place"
    if release is None and (not has_destination_prep or _down_at_the_end(tokens)):
        release = "place" if _puts_down(tokens) else None
    return release, force, [t for t in kept if t]


def _placing(clause_verbs: list[str], every_verb: set[str], adverb: str) -> bool:
    if clause_verbs:
        return clause_verbs[-1] in lx.RELEASE_VERBS and clause_verbs[-1] not in lx.PICK_VERBS
    if every_verb:
        return not (every_verb & lx.PICK_VERBS) and bool(every_verb & lx.RELEASE_VERBS)
    return adverb in lx.CAREFUL


def _before_colour(clause: Sequence[str], k: int) -> bool:
    """'light blue' is a colour, not a light grip."""
    return k + 1 < len(clause) and clause[k + 1] in lx.COLOURS


def _drop_or_not(tokens: Sequence[str]) -> str | None:
    for k, t in enumerate(tokens):
        if t in lx.DROP_VERBS or (
            t == "let" and k + 1 < len(tokens) and tokens[k + 1] in ("go", "it")
        ):
            if t == "let" and not any(w in ("fall", "drop", "go") for w in tokens[k + 1 : k + 4]):
                continue
            negated = any(w in lx.NEGATIONS for w in tokens[max(0, k - 2) : k])
            return "place" if negated else "drop"
    return None


def _puts_down(tokens: Sequence[str]) -> bool:
    """'put it down', 'set it down', 'place it down': a placement without a destination."""
    for k, t in enumerate(tokens):
        if t in lx.RELEASE_VERBS and "down" in tokens[k + 1 : k + 4]:
            return True
    return False


def _down_at_the_end(tokens: Sequence[str]) -> bool:
    """'... then put it down', 'set the bottle down next to the plate': nothing after "down"
    says where it goes but a place beside something."""
    if "down" not in tokens:
        return False
    k = len(tokens) - 1 - list(reversed(tokens)).index("down")
    rest = [t for t in tokens[k + 1 :] if t not in lx.CLAUSE_BREAKS]
    return not rest or match_at(rest, 0, [p for p, _ in REGISTRY.relations]) is not None


def _clauses(tokens: Sequence[str]) -> list[tuple[list[str], str]]:
    """The clauses and the word that ends each ("" for the last): 'and' stays 'and'."""
    out: list[tuple[list[str], str]] = [([], "")]
    for t in tokens:
        if t in lx.CLAUSE_BREAKS:
            out[-1] = (out[-1][0], t)
            out.append(([], ""))
        else:
            out[-1][0].append(t)
    return out


def strip_fillers(tokens: Sequence[str], keep: frozenset[str]) -> list[str]:
    return remove_phrases(tokens, lx.FILLERS, keep)
