"""Grounding a described thing ("the small cube left of the mug") in a scene's twins.

A :class:`Description` is what a noun phrase says; :class:`Grounder` turns it into twin
ids ranked best first. Categorical words (the noun, colour, shape) filter hard, and
are relaxed only when nothing at all fits ("the purple cube" with no purple cube still
means a cube). Relative words (size, position, relations, ordinals) rank softly, so a
rejected best candidate leaves the next one for Confirm. It never guesses: when the
best candidates fit equally well the grounding is ``ambiguous`` and lists them all.

Spatial words take the PERSON's view, who faces the robot from ``scene.person_position``:
their left is left, "in front of" is nearer them, "the second from the left" counts from
their left. "You" is the robot's base, "me" the person.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

from studio.dialogue import lexicon as lx
from studio.dialogue.relations import REGISTRY, SPATIAL_MARGIN, Anchor, Registry, Relation
from studio.dialogue.vocabulary import Vocabulary
from studio.geometry import level_of, support_height, underside
from studio.pose import Pose, Vec3, vec3
from studio.scene import Part, Scene, Twin

#: Sizes within this ratio of the extreme are a tie ("the small cube" of two equal cubes).
SIZE_TIE = 0.85
#: Score kept by a candidate that fits the words but is not the best by position or size.
RUNNER_UP = 0.6
#: Score kept by a candidate when a categorical word fitted nothing and was relaxed.
RELAXED = 0.5
TIE = 0.02
#: the sides of a twin a person may name ("the front of the table", "the right side")
SIDE_WORDS = frozenset({"front", "back", "left", "right", "middle"})
#: a thing's bottom may be this far above a rack's board and still stand on that level
LEVEL_SLACK = 0.01
#: less room than this under a twin is no room under it ("under the box" on the table)
MIN_ROOM = 0.02


@dataclass(frozen=True)
class Description:
    """What one noun phrase says about the thing it means."""

    text: str = ""
    nouns: tuple[tuple[str, float], ...] = ()  # (twin id, fit) for the head noun; empty: none said
    colours: tuple[str, ...] = ()
    sizes: tuple[str, ...] = ()
    shapes: tuple[str, ...] = ()
    extreme: str | None = None  # "left", "right", "middle", "near_person", ...
    ordinal: int | None = None  # 1-based from the person's left; -1 the last
    relation: str | None = None  # "left_of", "near", "in", ...
    landmark: Description | str | None = field(default=None)  # a Description, "person" or "robot"
    landmark2: Description | None = None  # the second landmark of "between X and Y"
    other: bool = False  # "the other one"
    #: a place in or on the thing: a declared part's id ("lower_drawer"), or a side of a twin
    #: without declared parts ("front", "back", "left", "right", "middle")
    part: str | None = None
    anything: bool = False  # "anything (but the red cube)": every twin of the role fits
    #: words the grammar read past without meaning ("acme" in "the acme red cube"), to mention
    set_aside: tuple[str, ...] = field(default=(), compare=False)
    #: the head noun as said ("cube", "coffee table"), for the logical form
    head: str | None = field(default=None, compare=False)

    @property
    def says_anything(self) -> bool:
        """Whether grounding can do anything with it (a bare "the one" says nothing)."""
        return bool(
            self.nouns
            or self.colours
            or self.sizes
            or self.shapes
            or self.extreme
            or self.ordinal
            or self.relation
            or self.anything
        )


@dataclass(frozen=True)
class Grounding:
    candidates: tuple[str, ...] = ()
    scores: tuple[float, ...] = ()
    ambiguous: bool = False


class Grounder:
    """Per-scene geometry and word facts, precomputed so a grounding costs microseconds."""

    def __init__(
        self,
        scene: Scene,
        vocabulary: Vocabulary,
        robot_view: bool = False,
        relations: Registry = REGISTRY,
    ) -> None:
        """``robot_view``: left/right/front/back as the robot sees them (it faces the person);
        ``relations``: the registry whose geometry the relation and position words have."""
        self.scene = scene
        self.relations = relations
        self.vocabulary = vocabulary
        self.twins: dict[str, Twin] = {t.id: t for t in scene.twins}
        self.order = {t.id: k for k, t in enumerate(scene.twins)}
        self.pools = {
            "object": tuple(t.id for t in scene.twins if t.graspable),
            "destination": tuple(t.id for t in scene.twins if t.is_destination),
            "any": tuple(t.id for t in scene.twins),
        }
        self.person: Vec3 = vec3(scene.person_position)
        self.base: Vec3 = vec3(scene.robot_base.position)
        fx, fy = self.base[0] - self.person[0], self.base[1] - self.person[1]
        norm = math.hypot(fx, fy) or 1.0
        turn = -1.0 if robot_view else 1.0  # the robot faces the person: its left is their right
        self.person_left = (-fy / norm * turn, fx / norm * turn)  # z-up: left = up x facing
        self.person_front = (-fx / norm * turn, -fy / norm * turn)  # towards the viewer
        m = scene.robot_base.matrix()
        self.robot_left: tuple[float, float] = (float(m[0, 1]), float(m[1, 1]))

    # ----------------------------------------------------------------- public
    def ground(
        self, desc: Description, role: str, positions: Mapping[str, Vec3] | None = None
    ) -> Grounding:
        """Rank the twins of ``role`` ("object", "destination", "any") that fit ``desc``."""
        pos = positions or {}
        scores = self._categorical(desc, role)
        if not scores:
            return Grounding()
        keys: list[dict[str, float]] = []  # per criterion, lower is better: ranks equal scores
        for word in desc.sizes:
            scores = self._by_size(scores, word, keys)
        if desc.extreme or desc.ordinal:
            scores = self._by_position(scores, desc, pos, keys)
        if desc.relation:
            scores = self._by_relation(scores, desc, pos, keys)
        return self._rank(scores, keys)

    def side_axis(self, side: str) -> tuple[float, float]:
        """The floor-plan direction of a side word from the person's view ("front": towards them)."""
        lx_, ly_ = self.person_left
        fx, fy = self.person_front
        return {
            "left": (lx_, ly_),
            "right": (-lx_, -ly_),
            "front": (fx, fy),
            "back": (-fx, -fy),
        }.get(side, (0.0, 0.0))

    def declared_part(self, twin_id: str, part: str) -> str | None:
        """A side said of a twin with declared parts ("the toolbox's right side") is the part
        that lies clearly furthest that way (the middle: nearest the centre); a declared part
        id, or a side of a twin without parts, stays as it is."""
        twin = self.twins[twin_id]
        if part in ("top", "bottom"):  # "the bottom tier of the rack": its lowest level
            if not twin.parts:
                return None
            ranked = sorted(twin.parts, key=lambda p: p.center[2], reverse=part == "top")
            return ranked[0].id
        if not twin.parts or part in twin.part_ids or part not in SIDE_WORDS:
            return part
        yaw = math.radians(twin.yaw)
        c, s_ = math.cos(yaw), math.sin(yaw)
        axis = self.side_axis(part)

        def towards(p: Part) -> float:
            x, y = p.center[0] * c - p.center[1] * s_, p.center[0] * s_ + p.center[1] * c
            return -math.hypot(x, y) if part == "middle" else x * axis[0] + y * axis[1]

        ranked = sorted(twin.parts, key=towards, reverse=True)
        if len(ranked) > 1 and towards(ranked[0]) - towards(ranked[1]) < SPATIAL_MARGIN / 3:
            return part  # no part is that side of it more than another
        return ranked[0].id

    def position(self, twin_id: str, positions: Mapping[str, Vec3]) -> Vec3:
        p = positions.get(twin_id)
        return vec3(p) if p is not None else self.twins[twin_id].position

    # ------------------------------------------------------------ categorical
    def _categorical(self, desc: Description, role: str) -> dict[str, float]:
        pool = self.pools[role]
        scores: dict[str, float] = {i: 1.0 for i in pool}
        if desc.nouns:
            fits = {i: s for i, s in desc.nouns if i in scores}
            if not fits and role == "destination":  # "put it on the blue cube": stacking
                fits = {i: s * RELAXED for i, s in desc.nouns}
            if not fits:
                return {}
            top = max(fits.values())
            scores = {i: s / top * min(1.0, top) for i, s in fits.items() if s >= top - 1e-9}
        for colour in desc.colours:
            word = lx.COLOUR_ALIASES.get(colour, colour)
            scores = _keep_fitting(scores, lambda i, w=word: w in self.vocabulary.colours[i])
        if desc.colours:  # "the black ball": the all-black one before the black-and-red one
            said = {lx.COLOUR_ALIASES.get(c, c) for c in desc.colours}
            scores = _soft(scores, lambda i: not (self.vocabulary.colours[i] - said))
        for shape in desc.shapes:
            fit = lx.SHAPES.get(shape, {})
            best = max((fit.get(self.twins[i].shape, 0.0) for i in scores), default=0.0)
            scores = _keep_fitting(
                scores, lambda i, f=fit, b=best: b > 0 and f.get(self.twins[i].shape, 0.0) >= b
            )
        return scores

    # --------------------------------------------------------------- relative
    def _by_size(
        self, scores: dict[str, float], word: str, keys: list[dict[str, float]]
    ) -> dict[str, float]:
        measure, want = lx.SIZES[word]
        values = {i: _measure(self.twins[i], measure) for i in scores}
        keys.append({i: v if want == "min" else -v for i, v in values.items()})
        extreme = (min if want == "min" else max)(values.values())

        def fits(i: str) -> bool:
            v = values[i]
            return (
                (extreme / v if want == "min" else v / extreme) >= SIZE_TIE
                if v > 0 and extreme > 0
                else True
            )

        return _soft(scores, fits)

    def _by_position(
        self,
        scores: dict[str, float],
        desc: Description,
        pos: Mapping[str, Vec3],
        keys: list[dict[str, float]],
    ) -> dict[str, float]:
        if desc.ordinal == -1 and desc.extreme in ("left", "right"):
            desc = replace(desc, ordinal=None)  # "the last one on the right": the right end
        if desc.ordinal:
            key = self.leftness if desc.extreme != "right" else (lambda p: -self.leftness(p))
            return self._nth(scores, desc.ordinal, key, pos, keys)
        entry = self.relations.get(desc.extreme or "")
        if entry is None or entry.costs is None:
            return scores
        costs = entry.costs(self, list(scores), pos)
        keys.append(costs)
        best = min(costs.values(), default=0.0)
        return _soft(scores, lambda i: costs.get(i, math.inf) <= best + entry.tolerance)

    def leftness(self, p: Vec3) -> float:
        """How far to the person's left a point is."""
        return (p[0] - self.person[0]) * self.person_left[0] + (
            p[1] - self.person[1]
        ) * self.person_left[1]

    def _nth(
        self,
        scores: dict[str, float],
        n: int,
        key,
        pos: Mapping[str, Vec3],  # noqa: ANN001
        keys: list[dict[str, float]],
    ) -> dict[str, float]:
        ranked = sorted(scores, key=lambda i: -key(self.position(i, pos)))
        if n > len(ranked):
            return {}
        target = key(self.position(ranked[n - 1 if n > 0 else -1], pos))
        keys.append({i: abs(key(self.position(i, pos)) - target) for i in scores})
        return _soft(
            scores, lambda i: abs(key(self.position(i, pos)) - target) < SPATIAL_MARGIN, floor=0.3
        )

    def row(self, ids: list[str], pos: Mapping[str, Vec3]) -> list[str]:
        """The alike things a "middle" is counted among: those on one support, when one support
        holds three or more of them (the middle cup of the three on the table, not counting the
        one on the shelf); else all of them."""
        groups: dict[tuple[str, ...], list[str]] = {}
        for i in ids:
            groups.setdefault(self.support(i, pos)[:1], []).append(i)
        largest = max(groups.values(), key=len)
        return largest if len(largest) >= 3 and len(largest) < len(ids) else ids

    def _by_relation(
        self,
        scores: dict[str, float],
        desc: Description,
        pos: Mapping[str, Vec3],
        keys: list[dict[str, float]],
    ) -> dict[str, float]:
        entry = self.relations.get(desc.relation or "")
        if entry is not None and entry.arity == 2:
            return self._between(scores, desc, pos, keys)
        anchors = self._anchors(desc.landmark, pos)
        if entry is None or not anchors:
            return scores
        anchor_ids = {a.id for a in anchors}
        part = _part(desc)
        fitting = {
            i: s
            for i, s in scores.items()
            if i not in anchor_ids
            and self._satisfies(entry, self.position(i, pos), anchors, i, part)
        }
        if not fitting:
            return scores if entry.fits is None else {i: s * RELAXED for i, s in scores.items()}
        if not entry.ranks:
            return fitting
        dist = {i: min(_dist(self.position(i, pos), a.position) for a in anchors) for i in fitting}
        sign = float(entry.ranks)
        keys.append({i: sign * d for i, d in dist.items()})
        best = min(sign * d for d in dist.values())
        return _soft(fitting, lambda i: sign * dist[i] <= best + SPATIAL_MARGIN)

    def _between(
        self,
        scores: dict[str, float],
        desc: Description,
        pos: Mapping[str, Vec3],
        keys: list[dict[str, float]],
    ) -> dict[str, float]:
        """'between the mug and the box': on the segment joining the two landmarks (within half its
        length of it), ranked by the distance to it."""
        a_ids = {a.id for a in self._anchors(desc.landmark, pos) if a.id is not None}
        b_ids = {a.id for a in self._anchors(desc.landmark2, pos) if a.id is not None}
        if not a_ids or not b_ids:
            return scores
        a, b = self.position(sorted(a_ids)[0], pos), self.position(sorted(b_ids)[0], pos)
        off = {i: _off_segment(self.position(i, pos), a, b) for i in scores}
        fitting = {i: s for i, s in scores.items() if off[i] is not None and i not in a_ids | b_ids}
        if not fitting:
            return {i: s * RELAXED for i, s in scores.items()}
        keys.append({i: off[i] or math.inf for i in fitting})
        best = min(off[i] or 0.0 for i in fitting)
        return _soft(fitting, lambda i: (off[i] or 0.0) <= best + SPATIAL_MARGIN)

    def _anchors(self, landmark: Description | str | None, pos: Mapping[str, Vec3]) -> list[Anchor]:
        """The landmark's grounding: the person, the robot, or every twin tied for best."""
        if landmark == "person":
            return [Anchor(None, self.person)]
        if landmark == "robot":
            return [Anchor(None, self.base)]
        if not isinstance(landmark, Description):
            return []
        g = self.ground(landmark, "any", pos)
        tied = (
            [c for c, s in zip(g.candidates, g.scores, strict=True) if s >= g.scores[0] - TIE]
            if g.candidates
            else []
        )
        return [Anchor(c, self.position(c, pos)) for c in tied]

    def _satisfies(
        self, entry: Relation, p: Vec3, anchors: list[Anchor], twin_id: str, part: str | None
    ) -> bool:
        """Whether the twin at ``p`` stands in the entry's relation to one of the anchors."""
        fits = entry.fits
        return fits is None or any(fits(self, twin_id, p, a, part) for a in anchors)

    def holds(self, holder_id: str, twin_id: str, p: Vec3, part: str | None = None) -> bool:
        """Whether the thing rests in or on the holder: a container around it, or the highest
        surface under it (the jar on the rack is not "on the table" the rack stands on); on a
        rack's named level ("the cube on the middle shelf"), on that board."""
        if not self.inside(p, holder_id):
            return False
        holder = self.twins[holder_id]
        if holder.shelving and part is not None and holder.part_ids and part in holder.part_ids:
            bottom = (p[0], p[1], p[2] - self.twins[twin_id].size[2] / 2 + LEVEL_SLACK)
            return level_of(holder, holder.pose, bottom) == part
        if holder.container or not holder.surface:
            return True
        return self.support(twin_id, {twin_id: p})[:1] == (holder_id,)

    def inside(self, p: Vec3, holder_id: str) -> bool:
        """Whether a point lies over a twin's footprint (the cube *in the tray*, *on the plate*)."""
        h = self.twins[holder_id]
        yaw = math.radians(h.yaw)
        dx, dy = p[0] - h.position[0], p[1] - h.position[1]
        lx_, ly_ = dx * math.cos(yaw) + dy * math.sin(yaw), -dx * math.sin(yaw) + dy * math.cos(yaw)
        return abs(lx_) <= h.size[0] / 2 + 0.01 and abs(ly_) <= h.size[1] / 2 + 0.01

    def support(self, twin_id: str, positions: Mapping[str, Vec3] | None = None) -> tuple[str, ...]:
        """The surfaces under a twin, highest first (the table under the mug)."""
        p = self.position(twin_id, positions or {})
        tops = {
            s: self._top_under(s, p)
            for s in self.pools["destination"]
            if s != twin_id and self.twins[s].surface and self.inside(p, s)
        }
        under = [s for s, top in tops.items() if top is not None and top <= p[2] + 1e-6]
        return tuple(sorted(under, key=lambda s: -(tops[s] or 0.0)))

    def room_under(
        self, twin_id: str, surfaces: Sequence[str], positions: Mapping[str, Vec3] | None = None
    ) -> tuple[str, ...]:
        """The surfaces below a twin that leave room under it (a bench on legs, a shelf on the
        wall; not a box standing on the table, nor the table itself)."""
        p = self.position(twin_id, positions or {})
        t = self.twins[twin_id]
        ceiling = underside(t, Pose.from_xyz_yaw(p, math.radians(t.yaw)), p[:2])
        if ceiling is None:
            return ()
        return tuple(
            s
            for s in surfaces
            if (top := self._top_under(s, (p[0], p[1], ceiling))) is not None
            and ceiling - top > MIN_ROOM
        )

    def _top_under(self, surface_id: str, p: Vec3) -> float | None:
        """The top of a surface under a point: its top, or a rack's board below the point."""
        s = self.twins[surface_id]
        if not s.shelving:
            return s.top_z
        return support_height(s, s.pose, p[:2], p[2] + 1e-6)

    def _rank(
        self, scores: dict[str, float], keys: Sequence[Mapping[str, float]] = ()
    ) -> Grounding:
        """Best score first; equal scores by the criteria said (size, distance...), then scene order."""
        if not scores:
            return Grounding()

        def order(kv: tuple[str, float]) -> tuple:
            i, s = kv
            return (-round(s, 6), *(k.get(i, math.inf) for k in keys), self.order[i])

        ranked = sorted(scores.items(), key=order)
        best = ranked[0][1]
        tied = sum(1 for _, s in ranked if s >= best - TIE)
        return Grounding(
            tuple(i for i, _ in ranked), tuple(round(min(1.0, s), 4) for _, s in ranked), tied > 1
        )


def _part(desc: Description) -> str | None:
    """The part of the landmark a relation names ("on the middle shelf of the rack")."""
    return desc.landmark.part if isinstance(desc.landmark, Description) else None


def _keep_fitting(scores: dict[str, float], fits) -> dict[str, float]:  # noqa: ANN001
    """Hard filter, relaxed (everything kept at a lower score) when nothing fits."""
    kept = {i: s for i, s in scores.items() if fits(i)}
    return kept if kept else {i: s * RELAXED for i, s in scores.items()}


def _soft(scores: dict[str, float], fits, floor: float = RUNNER_UP) -> dict[str, float]:  # noqa: ANN001
    """Soft filter: what fits keeps its score, the rest is kept as a runner-up."""
    return {i: s if fits(i) else s * floor for i, s in scores.items()}


def _measure(twin: Twin, measure: str) -> float:
    x, y, z = twin.size
    if measure == "height":
        return z
    if measure == "length":
        return max(x, y, z)
    return x * y * z


def _off_segment(p: Vec3, a: Vec3, b: Vec3) -> float | None:
    """How far ``p`` is from the segment a-b (on the floor plan), or None when it is not between
    them: beyond either end, or farther from the segment than half its length."""
    ux, uy = b[0] - a[0], b[1] - a[1]
    length2 = ux * ux + uy * uy
    if length2 < 1e-9:
        return None
    t = ((p[0] - a[0]) * ux + (p[1] - a[1]) * uy) / length2
    if not 0.0 < t < 1.0:
        return None
    d = abs((p[0] - a[0]) * uy - (p[1] - a[1]) * ux) / math.sqrt(length2)
    return d if d <= 0.5 * math.sqrt(length2) else None


def _dist(a: Vec3, b: Vec3) -> float:
    return math.hypot(a[0] - b[0], a[1] - b[1])


def _dot2(p: Vec3, axis: tuple[float, float]) -> float:
    return p[0] * axis[0] + p[1] * axis[1]
