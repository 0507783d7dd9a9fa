"""Questions the engine asks of the cell's world model, answered the same way for
every back end: where a destination point is, what lies under the tool, what a
point in space or a pointing ray designates.

The world model only knows where each twin is (:class:`studio.robot.WorldModel`);
the geometry (one ray-box test, one point-in-box test) lives in
:mod:`studio.geometry`, so the pointing beam and the session cannot disagree.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from studio.geometry import SurfacePoint, in_box, support_height, underside
from studio.grasp import default_grasp
from studio.pose import Pose, is_vector, vec3
from studio.robot import WorldModel
from studio.scene import PERSON, Scene
from studio.task import model
from studio.world.places import handover_point, spot_beside
from studio.world.pointing import PointingResult, resolve_ray

GUIDE_NEAR = 0.04  # the TCP this close to an object's grasp point counts as "guided onto it"
#: How far above a destination's top the TCP may be and still be "over" it.
OVER_DESTINATION = 0.35
#: A pointed-at spot counts as on or in a twin this far outside its box (z a little more).
POINT_MARGIN = (0.02, 0.02, 0.05)
#: A side of a twin ("the front of the table") as a fraction of its extent from its centre.
SIDE_INSET = 0.3
#: "under the bench": the room left above the object's top
UNDER_ROOM = 0.01
#: a part's middle is free for the object when this far from everything else there
PART_GAP = 0.02
#: what stands this high over a part's top is on that part (and crowds it)
PART_HEIGHT = 0.25
#: room kept between a placed object and a part's edge, for the gripper's fingers
HAND_ROOM = 0.04


def twin_of(value: Any) -> str:
    """The twin a parameter value refers to (a candidate list's best, a surface point's twin)."""
    if isinstance(value, model.Candidates):
        return twin_of(value.values[0])
    if isinstance(value, SurfacePoint):
        return value.twin
    return str(value)


class WorldQueries:
    """The scene's twins where the world model says they are now."""

    def __init__(self, scene: Scene, world: WorldModel) -> None:
        self.scene, self.world = scene, world

    def pose(self, twin_id: str) -> Pose:
        return self.world.pose_of(twin_id)

    def poses(self) -> dict[str, Pose]:
        return {t: self.world.pose_of(t) for t in self.scene.ids}

    def positions(self) -> dict[str, tuple[float, float, float]]:
        return {t: p.position for t, p in self.poses().items()}

    def destination_point(self, dest: Any) -> tuple[float, float, float]:
        """Where a destination value is in the world: the hand-over point, a surface spot, a top."""
        if dest == PERSON:
            return handover_point(self.scene)
        if isinstance(dest, SurfacePoint):
            return self.pose(dest.twin).compose(Pose(dest.point)).position
        twin_id = twin_of(dest)
        p = self.pose(twin_id).position
        return (p[0], p[1], p[2] + self.scene.twin(twin_id).size[2] / 2)

    def surface_point(self, twin_id: str, xyz: Any) -> SurfacePoint:
        """A place on a surface, kept in the surface's frame (its pose now, not the file's)."""
        local = Pose(vec3(xyz)).relative_to(self.pose(twin_id))
        return SurfacePoint(twin_id, local.position)

    def spot_beside(
        self,
        surface_id: str,
        landmark_id: str,
        object_id: str | None,
        towards: tuple[float, float] | None = None,
    ) -> SurfacePoint:
        """'next to the mug': a point on the surface beside the landmark, for the object taught;
        ``towards`` (a floor-plan direction): on that side of it ("to the right of the mug")."""
        scene = self.scene
        known = object_id is not None and scene.has(object_id)
        obj = scene.twin(object_id) if known and object_id is not None else scene.graspable[0]
        x, y = spot_beside(self.world, scene, scene.twin(landmark_id), obj, towards)
        top = self.pose(surface_id).position[2] + scene.twin(surface_id).size[2] / 2
        return self.surface_point(surface_id, (x, y, top))

    def spot_between(self, surface_id: str, a: str, b: str) -> SurfacePoint:
        """'between the mug and the box': the clearest point of the middle of the segment joining
        them (not on the cube already standing halfway), on the surface under them."""
        pa, pb = self.pose(a).position, self.pose(b).position
        others = [
            (self.pose(t.id).position, max(t.size[:2]) / 2)
            for t in self.scene.twins
            if not t.surface and t.id not in (a, b)
        ]

        def clearance(k: float) -> float:
            x, y = pa[0] + (pb[0] - pa[0]) * k, pa[1] + (pb[1] - pa[1]) * k
            gaps = [math.hypot(x - o[0], y - o[1]) - r for o, r in others]
            return min(min(gaps, default=1.0), 0.1) - 0.05 * abs(k - 0.5)  # prefer the middle

        k = max((0.25 + 0.05 * n for n in range(11)), key=clearance)
        top = self.pose(surface_id).position[2] + self.scene.twin(surface_id).size[2] / 2
        x, y = pa[0] + (pb[0] - pa[0]) * k, pa[1] + (pb[1] - pa[1]) * k
        return self.surface_point(surface_id, (x, y, top))

    def spot_under(
        self, surface_id: str, landmark_id: str, object_id: str | None
    ) -> SurfacePoint | None:
        """'under the bench': a point on the surface below the landmark, within its footprint,
        where the object fits under it (its height and UNDER_CLEARANCE below the landmark's
        lowest board or bottom) and clear of what else stands there; None when there is no room.
        """
        scene = self.scene
        obj = scene.twin(object_id) if object_id and scene.has(object_id) else scene.graspable[0]
        landmark, lpose = scene.twin(landmark_id), self.pose(landmark_id)
        spose = self.pose(surface_id)
        others = [
            (self.pose(t.id).position, max(t.size[:2]) / 2)
            for t in scene.twins
            if not t.surface and t.id not in (landmark_id, obj.id)
        ]
        inset = [landmark.size[k] / 2 - max(obj.size[:2]) / 2 - landmark.wall for k in (0, 1)]
        if min(inset) < 0:
            return None
        best: tuple[float, tuple[float, float, float]] | None = None
        for gx in np.linspace(-inset[0], inset[0], 7):
            for gy in np.linspace(-inset[1], inset[1], 7):
                x, y, _ = lpose.compose(Pose((float(gx), float(gy), 0.0))).position
                floor = support_height(scene.twin(surface_id), spose, (x, y))
                ceiling = underside(landmark, lpose, (x, y))
                if floor is None or ceiling is None or ceiling - floor < obj.size[2] + UNDER_ROOM:
                    continue
                clear = min((math.hypot(x - o[0], y - o[1]) - r for o, r in others), default=1.0)
                if clear < max(obj.size[:2]) / 2 + 0.01:
                    continue
                score = min(clear, 0.1) - 0.01 * math.hypot(gx, gy)  # clear, then central
                if best is None or score > best[0]:
                    best = (score, (float(x), float(y), floor))
        return None if best is None else self.surface_point(surface_id, best[1])

    def part_spot(
        self, twin_id: str, part: str, side: tuple[float, float], object_id: str | None = None
    ) -> SurfacePoint:
        """A place in or on a twin: on a declared part's top, its middle unless something stands
        there (then the clearest point of the part the object fits on), or for a side word
        (``side``, a floor-plan direction) a point towards that side, inset so a thing fits."""
        twin = self.scene.twin(twin_id)
        sx, sy, sz = twin.size
        declared = {p.id: p for p in twin.parts}
        if part in declared:
            c, s = declared[part].center, declared[part].size
            x, y = self._clearest_in_part(twin_id, c, s, object_id)
            return SurfacePoint(twin_id, (x, y, c[2] + s[2] / 2))
        turn = Pose((0.0, 0.0, 0.0), self.pose(twin_id).wxyz)
        lx, ly, _ = Pose((side[0], side[1], 0.0)).relative_to(turn).position
        return SurfacePoint(twin_id, (lx * sx * SIDE_INSET, ly * sy * SIDE_INSET, sz / 2))

    def _clearest_in_part(
        self,
        twin_id: str,
        center: tuple[float, float, float],
        size: tuple[float, float, float],
        object_id: str | None,
    ) -> tuple[float, float]:
        """In the twin's frame: the part's middle if the object fits there clear of the others,
        else the point of the part farthest from them (the middle when nothing is clearer)."""
        scene = self.scene
        obj = scene.twin(object_id) if object_id and scene.has(object_id) else None
        r = max(obj.size[:2]) / 2 if obj is not None else 0.03
        pose = self.pose(twin_id)
        local = {
            t.id: Pose(self.pose(t.id).position).relative_to(pose).position
            for t in scene.twins
            if not t.is_destination and t.id != object_id and t.id != twin_id
        }
        low, high = center[2] - size[2] / 2 - 0.01, center[2] + size[2] / 2 + PART_HEIGHT
        others = [
            (p, max(scene.twin(i).size[:2]) / 2) for i, p in local.items() if low <= p[2] <= high
        ]

        def clear(x: float, y: float) -> float:
            gaps = (math.hypot(x - o[0], y - o[1]) - o_r - r for o, o_r in others)
            return min(gaps, default=1.0)

        if clear(center[0], center[1]) > PART_GAP:
            return center[0], center[1]
        ix, iy = (max(size[k] / 2 - r - HAND_ROOM, 0.0) for k in (0, 1))
        points = [
            (center[0] + float(dx), center[1] + float(dy))
            for dx in np.linspace(-ix, ix, 7)
            for dy in np.linspace(-iy, iy, 7)
        ]
        return max(
            points,
            key=lambda p: (min(clear(*p), 0.1), -math.hypot(p[0] - center[0], p[1] - center[1])),
        )

    def object_under(self, tcp: Pose) -> str | None:
        """The graspable twin whose grasp point the TCP is on (guiding onto it teaches it)."""
        for t in self.scene.graspable:
            g = self.pose(t.id).upright().compose(default_grasp(t).grasp)
            if tcp.distance(g)[0] < GUIDE_NEAR + max(t.size) / 4:
                return t.id
        return None

    def destination_under(
        self, tcp: Pose, containers_only: bool = False
    ) -> str | SurfacePoint | None:
        """The container the TCP is over, or the spot on a surface right below it."""
        x, y, _ = tcp.position
        for t in self.scene.destinations:
            if containers_only and not t.container:
                continue
            pose = self.pose(t.id)
            local = tcp.relative_to(pose).position
            inside = abs(local[0]) < t.size[0] / 2 and abs(local[1]) < t.size[1] / 2
            if inside and 0 < local[2] - t.size[2] / 2 < OVER_DESTINATION:
                if t.container:
                    return t.id
                return self.surface_point(t.id, (x, y, pose.position[2] + t.size[2] / 2))
        return None

    def pointing_at(self, at: tuple[float, float, float]) -> PointingResult:
        """A point in the world: the twin it lies on/in (a place on a surface) and any object there."""
        cands: list[tuple[str, float]] = []
        hit = None
        for t in self.scene.twins:
            if in_box(at, self.pose(t.id), [s / 2 for s in t.size], POINT_MARGIN):
                if t.surface and hit is None:
                    hit = (t.id, at)
                cands.append((t.id, 1.0 if not t.surface else 0.5))
        cands.sort(key=lambda c: -c[1])
        return PointingResult(tuple(cands), hit)

    def resolve_pointing(self, target: Any) -> PointingResult | None:
        """A gesture as given by a front end: a twin id, ``{"at": xyz}`` or ``{"origin", "direction"}``."""
        if isinstance(target, str):
            return PointingResult(((target, 1.0),), None) if self.scene.has(target) else None
        if not isinstance(target, Mapping):
            return None
        if "at" in target:
            at = target["at"]
            return self.pointing_at(vec3(at)) if is_vector(at, 3) else None
        if "origin" in target and "direction" in target:
            o, d = target["origin"], target["direction"]
            if not (is_vector(o, 3) and is_vector(d, 3)) or math.hypot(*d) < 1e-9:
                return None
            return resolve_ray(self.scene, o, d, positions=self.positions())
        return None
