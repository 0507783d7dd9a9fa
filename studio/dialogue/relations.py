"""The one registry of spatial relations, positions and part words.

Every relation the studio understands is ONE entry here: its words, its arity, its
geometry as a test for an object (does this twin stand left of the mug?), its geometry as a
spot for a Destination (where is "left of the mug", from the person's or the robot's view),
and whether it may modify a landmark ("the bench in the workshop"). The reader takes its
relation words from the registry it is given, the grounder its tests and rankings, the
parameter builder its spots, so adding "on top of" or "diagonally behind" is one entry and
its tests (``tests/dialogue/test_relations.py`` adds one to a registry of its own).

Positions ("the left cube", "the one in the middle", "the nearest one") are entries of
arity 0: a cost per candidate, lowest best. Part words ("drawer", "shelf", "half", "end")
are data too: a part the scene does not declare falls back to the whole, at the side named.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Protocol

from studio.dialogue.lexicon import Phrase, combinations, phrases
from studio.pose import Vec3
from studio.scene import Twin

#: Two positions closer than this (metres) along the measured direction are a tie.
SPATIAL_MARGIN = 0.03


class Grounder(Protocol):
    """The scene geometry a relation is measured with (:class:`~.grounding.Grounder`)."""

    twins: dict[str, Twin]
    person: Vec3
    base: Vec3
    person_left: tuple[float, float]
    person_front: tuple[float, float]
    robot_left: tuple[float, float]

    def position(self, twin_id: str, positions: Mapping[str, Vec3]) -> Vec3: ...
    def leftness(self, p: Vec3) -> float: ...
    def inside(self, p: Vec3, holder_id: str) -> bool: ...
    def holds(self, holder_id: str, twin_id: str, p: Vec3, part: str | None = None) -> bool: ...
    def row(self, ids: list[str], pos: Mapping[str, Vec3]) -> list[str]: ...
    def support(
        self, twin_id: str, positions: Mapping[str, Vec3] | None = None
    ) -> tuple[str, ...]: ...


@dataclass(frozen=True)
class Anchor:
    """A landmark as grounded: a twin (its id) or the person / the robot (id None)."""

    id: str | None
    position: Vec3


#: Does the twin ``twin_id`` at ``p`` stand in the relation to the anchor? (part: of the landmark)
Fits = Callable[[Grounder, str, Vec3, Anchor, "str | None"], bool]
#: Costs of candidates for a position (lowest best): grounder, ids, positions now.
Costs = Callable[[Grounder, Sequence[str], Mapping[str, Vec3]], dict[str, float]]
#: A Destination spot: world queries, the surface, the landmark ids, the object, the view.
Spot = Callable[[Any, str, Sequence[str], "str | None", Any], Any]


@dataclass(frozen=True)
class Relation:
    """One relation: its words, how many landmarks it takes, and its geometry.

    ``fits`` filters objects (None: it only ranks, as "near" does); ``ranks`` orders what fits
    by the distance to the landmark (+1 nearest first, -1 farthest first, 0 not at all);
    ``spot`` is where a thing goes when the relation is the Destination ("to the right of the
    radio"); ``below`` means the Destination is what lies under the landmark, with room;
    ``modifies_landmark``: the relation may say which landmark ("the bench in the workshop").
    """

    name: str
    words: tuple[Phrase, ...]
    arity: int = 1
    fits: Fits | None = None
    ranks: int = 1
    spot: Spot | None = None
    below: bool = False
    modifies_landmark: bool = False
    #: arity 0 only: adjectives before the noun ("the left cube") and the costs they rank by
    adjectives: frozenset[str] = frozenset()
    costs: Costs | None = None
    tolerance: float = SPATIAL_MARGIN


@dataclass(frozen=True)
class Registry:
    """The relations, positions and part words one language model understands."""

    entries: tuple[Relation, ...]
    #: part nouns ("drawer", "half") a side word may take, and side words -> side
    part_words: frozenset[str] = frozenset()
    sides: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        names = [e.name for e in self.entries]
        if len(set(names)) != len(names):
            raise ValueError(f"a relation is registered twice: {sorted(names)}")

    def get(self, name: str) -> Relation | None:
        return next((e for e in self.entries if e.name == name), None)

    def with_entry(self, entry: Relation) -> Registry:
        """This registry and one more entry (a test's own, or a scene's)."""
        return Registry((*self.entries, entry), self.part_words, self.sides)

    @cached_property
    def relations(self) -> tuple[tuple[Phrase, str], ...]:
        """Relation phrases that take one landmark, longest first: ("left", "of") -> "left_of"."""
        pairs = [(p, e.name) for e in self.entries if e.arity == 1 for p in e.words]
        return tuple(sorted(pairs, key=lambda pk: len(pk[0]), reverse=True))

    @cached_property
    def positions(self) -> tuple[tuple[Phrase, str], ...]:
        """Position phrases that end a noun phrase ("on the left"), longest first."""
        pairs = [(p, e.name) for e in self.entries if e.arity == 0 for p in e.words]
        return tuple(sorted(pairs, key=lambda pk: len(pk[0]), reverse=True))

    @cached_property
    def extremes(self) -> dict[str, str]:
        """Position adjectives before a noun -> position ("leftmost" -> "left")."""
        return {w: e.name for e in self.entries if e.arity == 0 for w in sorted(e.adjectives)}

    def phrases_of(self, arity: int) -> tuple[Phrase, ...]:
        return tuple(
            sorted(
                (p for e in self.entries if e.arity == arity for p in e.words),
                key=len,
                reverse=True,
            )
        )

    def words(self) -> frozenset[str]:
        """Every word of a relation or a position: never a typo, never set aside (part words
        are not: "the drawer" where no twin has one is a word the scene does not know)."""
        said: Iterable[str] = (w for e in self.entries for p in e.words for w in p)
        return frozenset(said) | frozenset(w for e in self.entries for w in e.adjectives)


# ------------------------------------------------------------------------- geometry
def _offset(along: Callable[[Grounder], tuple[float, float]]) -> Fits:
    """Fits when the twin lies clearly further along a floor-plan direction than the anchor."""

    def fits(g: Grounder, _twin: str, p: Vec3, a: Anchor, _part: str | None) -> bool:
        ux, uy = along(g)
        d = (p[0] - a.position[0]) * ux + (p[1] - a.position[1]) * uy
        return d > SPATIAL_MARGIN / 2

    return fits


def _under(g: Grounder, _twin: str, p: Vec3, a: Anchor, _part: str | None) -> bool:
    """Within the landmark's footprint, lower than it."""
    return a.id is not None and g.inside(p, a.id) and p[2] < g.twins[a.id].position[2]


def _in(g: Grounder, twin: str, p: Vec3, a: Anchor, part: str | None) -> bool:
    return a.id is not None and g.holds(a.id, twin, p, part)


def _beside(direction: Callable[[Any], tuple[float, float]] | None) -> Spot:
    """A spot beside the landmark on the surface, towards ``direction`` of the view if given."""

    def spot(where: Any, surface: str, landmarks: Sequence[str], obj: str | None, view: Any) -> Any:
        return where.spot_beside(
            surface, landmarks[0], obj, direction(view) if direction is not None else None
        )

    return spot


def _between_spot(
    where: Any, surface: str, landmarks: Sequence[str], _obj: str | None, _view: Any
) -> Any:
    return where.spot_between(surface, landmarks[0], landmarks[1])


def _under_spot(
    where: Any, surface: str, landmarks: Sequence[str], obj: str | None, _view: Any
) -> Any:
    return where.spot_under(surface, landmarks[0], obj)


def _extreme(key: Callable[[Grounder, Vec3], float]) -> Costs:
    """Costs of an extreme ("the leftmost"): the further that way, the lower."""

    def costs(g: Grounder, ids: Sequence[str], pos: Mapping[str, Vec3]) -> dict[str, float]:
        return {i: -key(g, g.position(i, pos)) for i in ids}

    return costs


def _middle(g: Grounder, ids: Sequence[str], pos: Mapping[str, Vec3]) -> dict[str, float]:
    """The middle of the alike things on one support: of a row, the middle one along it (the
    row's own direction, whichever way it runs); of a group spread about, the one nearest the
    group's centre (a first guess that Confirm settles)."""
    row = g.row(list(ids), pos)
    points = {i: g.position(i, pos) for i in row}
    axis, spread = _principal_axis(list(points.values()))
    if spread:
        cx = sum(p[0] for p in points.values()) / len(points)
        cy = sum(p[1] for p in points.values()) / len(points)
        near = {i: math.hypot(p[0] - cx, p[1] - cy) for i, p in points.items()}
        best = min(near.values())
        return {i: 0.0 if d <= best + SPATIAL_MARGIN else 1.0 + d for i, d in near.items()}
    if axis is None and len(row) == 2:  # two: the one nearer the middle of what they stand on
        return _nearer_middle_of_support(g, points)
    if axis is None:  # all at one spot
        axis = g.person_left
    ranked = sorted(row, key=lambda i: -(points[i][0] * axis[0] + points[i][1] * axis[1]))
    k = len(ranked)
    return {i: abs(n - (k - 1) / 2) for n, i in enumerate(ranked)}


def _nearer_middle_of_support(g: Grounder, points: Mapping[str, Vec3]) -> dict[str, float]:
    """Of two things, the one clearly nearer the centre of the surface under both (a tie else)."""
    supports = {g.support(i, {i: p})[:1] for i, p in points.items()}
    if len(supports) != 1 or not next(iter(supports)):
        return dict.fromkeys(points, 0.0)
    centre = g.twins[next(iter(supports))[0]].position
    near = {i: math.hypot(p[0] - centre[0], p[1] - centre[1]) for i, p in points.items()}
    best = min(near.values())
    return {i: 0.0 if d <= best + SPATIAL_MARGIN else 1.0 + d for i, d in near.items()}


#: a group of three or more whose narrow extent is this share of its long one is no row
SPREAD = 0.6


def _principal_axis(points: list[Vec3]) -> tuple[tuple[float, float] | None, bool]:
    """The direction a group of points runs along on the floor plan (None for fewer than three,
    or all at one spot), and whether they lie spread about rather than in a row."""
    if len(points) < 3:
        return None, False
    cx = sum(p[0] for p in points) / len(points)
    cy = sum(p[1] for p in points) / len(points)
    sxx = sum((p[0] - cx) ** 2 for p in points)
    syy = sum((p[1] - cy) ** 2 for p in points)
    sxy = sum((p[0] - cx) * (p[1] - cy) for p in points)
    half, root = (sxx + syy) / 2, math.sqrt(((sxx - syy) / 2) ** 2 + sxy**2)
    major, minor = half + root, half - root
    if major < 1e-9:
        return None, False
    angle = 0.5 * math.atan2(2 * sxy, sxx - syy)
    spread = len(points) >= 4 and math.sqrt(max(minor, 0.0) / major) >= SPREAD
    return (math.cos(angle), math.sin(angle)), spread


def _left(g: Grounder) -> tuple[float, float]:
    return g.person_left


def _right(g: Grounder) -> tuple[float, float]:
    return (-g.person_left[0], -g.person_left[1])


def _front(g: Grounder) -> tuple[float, float]:
    return g.person_front


def _back(g: Grounder) -> tuple[float, float]:
    return (-g.person_front[0], -g.person_front[1])


_FAR_SIDE = (
    "on the far|to the far|at the far|furthest to the|farthest to the|most to the|"
    "on the very|at the very|to the very|the most|furthest|farthest|far"
)


def _position(name: str, words: Sequence[str], adjectives: str, costs: Costs) -> Relation:
    return Relation(name, phrases(*words), 0, adjectives=frozenset(adjectives.split()), costs=costs)


def _d(g: Grounder, p: Vec3, q: Vec3) -> float:
    return math.hypot(p[0] - q[0], p[1] - q[1])


POSITIONS = (
    _position(
        "left",
        ("on the left", "to the left", "at the left", "on my left", "on the left side",
         "on the left hand side", "from the left", *combinations(_FAR_SIDE, "left")),
        "left leftmost",
        _extreme(lambda g, p: g.leftness(p)),
    ),
    _position(
        "right",
        ("on the right", "to the right", "at the right", "on my right", "on the right side",
         "on the right hand side", "from the right", *combinations(_FAR_SIDE, "right")),
        "right rightmost",
        _extreme(lambda g, p: -g.leftness(p)),
    ),
    _position(
        "high",
        ("on top", "at the top", "up top", "on the top", "higher up", "up high"),
        "upper uppermost highest higher top",
        _extreme(lambda g, p: p[2]),
    ),
    _position(
        "low",
        ("at the bottom", "on the bottom", "down low", "lower down"),
        "lower lowest bottom",
        _extreme(lambda g, p: -p[2]),
    ),
    _position(
        "robot_left",
        ("on your left", "to your left", "at your left"),
        "",
        _extreme(lambda g, p: p[0] * g.robot_left[0] + p[1] * g.robot_left[1]),
    ),
    _position(
        "robot_right",
        ("on your right", "to your right", "at your right"),
        "",
        _extreme(lambda g, p: -(p[0] * g.robot_left[0] + p[1] * g.robot_left[1])),
    ),
    Relation(
        "middle",
        phrases("in the middle", "in the center", "in the centre", "at the center",
                "at the centre", "in between", "between them"),
        0,
        adjectives=frozenset("middle center centre central".split()),
        costs=_middle,
        tolerance=1e-9,
    ),
    _position(
        "near_person",
        ("at the front", "in the front", "in front", "closest to me", "nearest to me",
         "nearest me", "closest me", "near me", "next to me", "close to me", "by me"),
        "nearest closest nearer closer front",
        _extreme(lambda g, p: -_d(g, p, g.person)),
    ),
    _position(
        "far_person",
        ("at the back", "in the back", "furthest from me", "farthest from me",
         "farthest away", "furthest away", "far away"),
        "farthest furthest back rear",
        _extreme(lambda g, p: _d(g, p, g.person)),
    ),
    _position(
        "near_robot",
        ("closest to you", "nearest to you", "nearest you", "near you", "next to you",
         "close to you", "by you", "closest to the robot", "nearest to the robot",
         "closest to yourself"),
        "",
        _extreme(lambda g, p: -_d(g, p, g.base)),
    ),
    _position(
        "far_robot",
        ("furthest from you", "farthest from you", "far from you"),
        "",
        _extreme(lambda g, p: _d(g, p, g.base)),
    ),
)  # fmt: skip


def _view_left(view: Any) -> tuple[float, float]:
    return view.side_axis("left")


def _view_right(view: Any) -> tuple[float, float]:
    return view.side_axis("right")


def _view_front(view: Any) -> tuple[float, float]:
    return view.side_axis("front")


def _view_back(view: Any) -> tuple[float, float]:
    return view.side_axis("back")


RELATIONS = (
    Relation(
        "left_of",
        phrases("left of", "to the left of", "on the left of", "at the left of", "left from",
                "to the left side of", "on the left side of", "left side of"),
        fits=_offset(_left),
        spot=_beside(_view_left),
    ),
    Relation(
        "right_of",
        phrases("right of", "to the right of", "on the right of", "at the right of",
                "right from", "to the right side of", "on the right side of", "right side of"),
        fits=_offset(_right),
        spot=_beside(_view_right),
    ),
    Relation(
        "near",
        phrases("next to", "beside", "besides", "near", "near to", "by", "close to",
                "closest to", "nearest to", "nearest", "closest", "nearer to", "closer to",
                "alongside", "adjacent to", "by the side of", "right next to", "beside of",
                "near the", "neighbouring", "neighboring", "that is next to", "that is near",
                "which is next to", "that is closest to", "that is nearest to",
                "that is close to"),
        spot=_beside(None),
    ),
    Relation(
        "far",
        phrases("farthest from", "furthest from", "far from", "away from", "farther from",
                "further from", "most distant from"),
        ranks=-1,
        spot=_beside(None),  # as before the registry: beside it (a spot away is not built)
    ),
    Relation(
        "behind",
        phrases("behind", "in back of", "at the back of", "back of", "to the back of",
                "round the back of", "around the back of"),
        fits=_offset(_back),
        spot=_beside(_view_back),
    ),
    Relation(
        "under",
        phrases("under", "underneath", "below", "beneath", "that is under", "which is under"),
        fits=_under,
        spot=_under_spot,
        below=True,
    ),
    Relation(
        "in_front_of",
        phrases("in front of", "before", "at the front of", "to the front of"),
        fits=_offset(_front),
        spot=_beside(_view_front),
    ),
    Relation(
        "in",
        (),  # read by the containing prepositions ("in", "on", "from"), not by words of its own
        fits=_in,
        ranks=0,
        spot=_beside(None),
        modifies_landmark=True,
    ),
    Relation(
        "between",
        phrases("between", "in between", "that is between", "which is between"),
        arity=2,
        spot=_between_spot,
    ),
)  # fmt: skip

#: Side words of a twin and the side they mean: "the front of the table", "the rear half".
SIDES = {
    "front": "front",
    "back": "back",
    "rear": "back",
    "left": "left",
    "right": "right",
    "middle": "middle",
    "centre": "middle",
    "center": "middle",
}
#: Part nouns: a side word may take one ("the right half of the toolbox"); said of a twin that
#: does not declare it, the part is the whole, at the side named.
PART_WORDS = frozenset(
    "side half part end portion section area compartment drawer layer shelf corner top bottom "
    "bit spot level tier zone region space pocket slot bay edge rim".split()
)

REGISTRY = Registry((*RELATIONS, *POSITIONS), PART_WORDS, SIDES)
