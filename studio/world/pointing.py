"""Resolving one pointing ray against the scene's twins, with a tolerance cone.

The paper found the HoloLens' thin beam demanded precise aim. Here every twin within
``cone_deg`` of the ray is a candidate, scored by the angle between the ray and the
nearest point of the twin (0 when the ray hits it, so big and small things are judged
by the same rule) and ranked best first, ties broken by distance along the ray.
Large *surfaces* (a table, a counter) are the background everything stands on, so
they rank after any object in the cone: a ray just beside the red cube that lands on
the table still means the cube. The first thing the ray actually hits, and where,
is reported separately as ``hit`` (a point on a surface gives a place on it).

Twins are approximated by their oriented bounding boxes (spheres exactly), which is
what a person aims at anyway. Pure Python maths: a ray costs tens of microseconds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from studio.geometry import ray_to_local, slab
from studio.pose import Pose, Vec3, vec3
from studio.scene import Scene, Twin

_PROJECTION_STEPS = 12


@dataclass(frozen=True)
class PointingResult:
    candidates: tuple[tuple[str, float], ...]  # (twin id, score 0..1), best first
    hit: tuple[str, Vec3] | None  # first twin the ray hits and the world point


def resolve_ray(
    scene: Scene,
    origin: Sequence[float],
    direction: Sequence[float],
    cone_deg: float = 6.0,
    positions: Mapping[str, Sequence[float]] | None = None,
) -> PointingResult:
    """Every twin within ``cone_deg`` of the ray, ranked; and the first hit. Bad rays give nothing."""
    ray = _ray(origin, direction)
    if ray is None or not (cone_deg > 0 and math.isfinite(cone_deg)):
        return PointingResult((), None)
    o, d = ray
    cone = math.radians(min(cone_deg, 89.0))
    found: list[tuple[bool, float, float, str]] = []
    hit: tuple[float, str, Vec3] | None = None
    for twin in scene.twins:
        centre = _position(twin, positions)
        angle, along, t_hit = _angle_to(twin, centre, o, d)
        if t_hit is not None and (hit is None or t_hit < hit[0]):
            hit = (t_hit, twin.id, vec3(o[k] + d[k] * t_hit for k in range(3)))
        if angle <= cone:
            score = 1.0 - angle / cone
            found.append((twin.surface, -score, t_hit if t_hit is not None else along, twin.id))
    found.sort()
    candidates = tuple((tid, round(-neg, 4)) for _, neg, _, tid in found)
    return PointingResult(candidates, (hit[1], vec3(round(v, 5) for v in hit[2])) if hit else None)


def _ray(origin: Sequence[float], direction: Sequence[float]) -> tuple[Vec3, Vec3] | None:
    try:
        o = tuple(float(v) for v in origin)
        d = tuple(float(v) for v in direction)
    except (TypeError, ValueError):
        return None
    if len(o) != 3 or len(d) != 3 or not all(math.isfinite(v) for v in (*o, *d)):
        return None
    n = math.sqrt(sum(v * v for v in d))
    if n < 1e-9:
        return None
    return o, (d[0] / n, d[1] / n, d[2] / n)


def _position(twin: Twin, positions: Mapping[str, Sequence[float]] | None) -> Vec3:
    p = positions.get(twin.id) if positions else None
    return (
        (float(p[0]), float(p[1]), float(p[2])) if p is not None and len(p) == 3 else twin.position
    )


def _angle_to(twin: Twin, centre: Vec3, o: Vec3, d: Vec3) -> tuple[float, float, float | None]:
    """(angle from the ray to the twin's nearest point, distance along the ray, hit distance or None)."""
    if twin.shape == "sphere":
        return _sphere(min(twin.size) / 2.0, centre, o, d)
    lo, ld = ray_to_local(Pose.from_xyz_yaw(centre, math.radians(twin.yaw)), o, d)
    half = tuple(v / 2.0 for v in twin.size)
    t_hit = slab(lo, ld, half)
    if t_hit is not None:
        return 0.0, t_hit, t_hit
    return (*_nearest_angle(lo, ld, half), None)


def _nearest_angle(o: Vec3, d: Vec3, half: tuple[float, ...]) -> tuple[float, float]:
    """Angle between the ray and the box point nearest it (alternating projections, convex)."""
    t = max(0.0, -(o[0] * d[0] + o[1] * d[1] + o[2] * d[2]))
    p: tuple[float, ...] = o
    for _ in range(_PROJECTION_STEPS):
        q = tuple(o[k] + d[k] * t for k in range(3))
        p = tuple(min(half[k], max(-half[k], q[k])) for k in range(3))
        t = max(0.0, sum((p[k] - o[k]) * d[k] for k in range(3)))
    v = tuple(p[k] - o[k] for k in range(3))
    n = math.sqrt(sum(x * x for x in v))
    if n < 1e-9:
        return 0.0, 0.0
    cos = max(-1.0, min(1.0, sum(v[k] * d[k] for k in range(3)) / n))
    return math.acos(cos), t


def _sphere(r: float, centre: Vec3, o: Vec3, d: Vec3) -> tuple[float, float, float | None]:
    v = (centre[0] - o[0], centre[1] - o[1], centre[2] - o[2])
    dist = math.sqrt(sum(x * x for x in v))
    along = sum(v[k] * d[k] for k in range(3))
    if dist <= r:
        return 0.0, 0.0, 0.0
    perp2 = max(0.0, dist * dist - along * along)
    if along > 0 and perp2 <= r * r:
        t = along - math.sqrt(r * r - perp2)
        return 0.0, t, t
    to_centre = math.acos(max(-1.0, min(1.0, along / dist)))
    return max(0.0, to_centre - math.asin(min(1.0, r / dist))), along, None
