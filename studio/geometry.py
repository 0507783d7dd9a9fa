"""Geometry that several layers need, in one place: the ray-box test, boxes containing
points, what is "in" a container, open containers' parts, and colours.

The pointing beam (what the person sees hit), the session (what the gesture means),
the simulator and the kinematic world (where an object rests) all answer these
questions; with one implementation they cannot disagree. Plain Python and numpy:
nothing here knows pybullet or viser's scene.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from studio.pose import Pose, Vec3, vec3
from studio.scene import Twin

#: The object's bottom may sink this far below a container's floor and still count as in it
#: (contact penetration in the simulator), and must be this far below the rim.
FLOOR_SLACK = 0.01
RIM_SLACK = 0.002


def ray_to_local(pose: Pose, origin: ArrayLike, direction: ArrayLike) -> tuple[Vec3, Vec3]:
    """A world ray in a box's own frame (origin at its centre)."""
    rot = pose.rotation()
    o = rot.T @ (np.asarray(origin, dtype=float) - np.asarray(pose.position))
    d = rot.T @ np.asarray(direction, dtype=float)
    return (float(o[0]), float(o[1]), float(o[2])), (float(d[0]), float(d[1]), float(d[2]))


def slab(o: Vec3, d: Vec3, half: Sequence[float]) -> float | None:
    """Where a ray (in the box's frame) enters an axis-aligned box centred at the origin.

    The distance along the ray, 0 when it starts inside; None when it misses.
    """
    t0, t1 = 0.0, math.inf
    for k in range(3):
        if abs(d[k]) < 1e-12:
            if abs(o[k]) > half[k]:
                return None
            continue
        a, b = (-half[k] - o[k]) / d[k], (half[k] - o[k]) / d[k]
        if a > b:
            a, b = b, a
        t0, t1 = max(t0, a), min(t1, b)
        if t0 > t1:
            return None
    return t0


def ray_box(
    origin: ArrayLike, direction: ArrayLike, pose: Pose, half: Sequence[float]
) -> float | None:
    """The one ray-box test: distance along the ray to an oriented box, or None if it misses."""
    o, d = ray_to_local(pose, origin, direction)
    return slab(o, d, half)


def in_box(
    point: Sequence[float],
    pose: Pose,
    half: Sequence[float],
    margin: Sequence[float] = (0.0, 0.0, 0.0),
) -> bool:
    """Whether a world point lies inside an oriented box grown by ``margin`` per axis."""
    local = Pose(vec3(point)).relative_to(pose).position
    return all(abs(local[k]) <= half[k] + margin[k] for k in range(3))


def inside_container(obj: Twin, obj_pose: Pose, box: Twin, box_pose: Pose) -> bool:
    """In, not on: the object's bottom below the rim and its centre inside the walls.

    A stapler lying across a pen pot's rim is *on* it, not in it.
    """
    local = obj_pose.relative_to(box_pose).position
    rim = box.size[2] / 2
    bottom = local[2] - obj.size[2] / 2
    if box.shape == "cylinder":
        inside = math.hypot(local[0], local[1]) < box.size[0] / 2 - box.wall
    else:
        inside = (
            abs(local[0]) < box.size[0] / 2 - box.wall
            and abs(local[1]) < box.size[1] / 2 - box.wall
        )
    return inside and -rim - FLOOR_SLACK < bottom < rim - RIM_SLACK


def support_height(
    twin: Twin, pose: Pose, xy: Sequence[float], below: float = math.inf
) -> float | None:
    """The height an object dropped at ``xy`` comes to rest on in this twin, or None if not over it.

    A container's floor, a surface's or any other twin's top (a box on a box stays on top); in a
    rack of shelves, the highest board under ``xy`` whose top is not above ``below`` (an object
    between two boards rests on the lower one).
    """
    inv = inverse_matrix(pose)
    local = inv[:2, :2] @ (float(xy[0]), float(xy[1])) + inv[:2, 2] * pose.position[2] + inv[:2, 3]
    if twin.shelving:
        return _board_below(twin, pose, (float(local[0]), float(local[1])), below)
    hx, hy = twin.size[0] / 2, twin.size[1] / 2
    if twin.shape == "cylinder" or twin.shape == "sphere":
        over = math.hypot(local[0], local[1]) <= hx
    else:
        over = abs(local[0]) <= hx and abs(local[1]) <= hy
    if not over:
        return None
    bottom = pose.position[2] - twin.size[2] / 2
    return bottom + twin.wall if twin.container else bottom + twin.size[2]


def _board_below(twin: Twin, pose: Pose, local: tuple[float, float], below: float) -> float | None:
    """The top of the highest board of a rack under a point of its frame, not above ``below``."""
    tops = [
        pose.position[2] + c[2] + h[2]
        for h, c in zip(*board_boxes(twin), strict=True)
        if abs(local[0] - c[0]) <= h[0] and abs(local[1] - c[1]) <= h[1]
    ]
    fitting = [t for t in tops if t <= below]
    return max(fitting) if fitting else None


@lru_cache(maxsize=256)
def inverse_matrix(pose: Pose) -> np.ndarray:
    """World -> pose frame as a 4x4 matrix, cached: twins' poses repeat across queries
    (a guarded lowering asks for the support below every control step). Read-only: shared."""
    m = pose.inverse().matrix()
    m.setflags(write=False)
    return m


def open_box_parts(
    size: Sequence[float], wall: float
) -> tuple[list[list[float]], list[list[float]]]:
    """Half extents and centre offsets of an open box's floor and four walls."""
    sx, sy, sz = size
    hx, hy, hz, hw = sx / 2, sy / 2, sz / 2, wall / 2
    halves = [[hx, hy, hw], [hw, hy, hz], [hw, hy, hz], [hx, hw, hz], [hx, hw, hz]]
    offsets = [
        [0, 0, -hz + hw],
        [hx - hw, 0, 0],
        [-hx + hw, 0, 0],
        [0, hy - hw, 0],
        [0, -hy + hw, 0],
    ]
    return halves, offsets


def board_boxes(twin: Twin) -> tuple[list[list[float]], list[list[float]]]:
    """Half extents and centre offsets of a rack's boards: one per declared part (its box)."""
    return (
        [[s / 2 for s in p.size] for p in twin.parts],
        [list(p.center) for p in twin.parts],
    )


def shelving_parts(twin: Twin) -> tuple[list[list[float]], list[list[float]]]:
    """A rack of shelves as boxes: its boards (one per part) and two side panels at its -y and +y
    ends, ``wall`` thick, its full depth and height; open at the front, back and top.

    The one decomposition the simulator's bodies, the view, the collision model and the tracked
    world's resting heights all use, so a level is where every one of them thinks it is.
    """
    sx, sy, sz = twin.size
    halves, offsets = board_boxes(twin)
    hw = twin.wall / 2
    for side in (-1, 1):
        halves.append([sx / 2, hw, sz / 2])
        offsets.append([0.0, side * (sy / 2 - hw), 0.0])
    return halves, offsets


def underside(twin: Twin, pose: Pose, xy: Sequence[float]) -> float | None:
    """How high the lowest part of a twin is over ``xy`` (a rack's lowest board there, any other
    twin's bottom), or None where nothing of it is overhead."""
    inv = inverse_matrix(pose)
    local = inv[:2, :2] @ (float(xy[0]), float(xy[1])) + inv[:2, 2] * pose.position[2] + inv[:2, 3]
    if twin.shelving:
        bottoms = [
            pose.position[2] + c[2] - h[2]
            for h, c in zip(*board_boxes(twin), strict=True)
            if abs(local[0] - c[0]) <= h[0] and abs(local[1] - c[1]) <= h[1]
        ]
        return min(bottoms) if bottoms else None
    if abs(local[0]) > twin.size[0] / 2 or abs(local[1]) > twin.size[1] / 2:
        return None
    return pose.position[2] - twin.size[2] / 2


def level_of(twin: Twin, pose: Pose, point: Sequence[float]) -> str | None:
    """The level (part id) of a rack a point stands on: the highest board under it, not above it."""
    inv = inverse_matrix(pose)
    local = (inv @ np.array([*(float(v) for v in point[:3]), 1.0]))[:3]
    best: tuple[float, str] | None = None
    for part, h, c in zip(twin.parts, *board_boxes(twin), strict=True):
        top = c[2] + h[2]
        over = abs(local[0] - c[0]) <= h[0] and abs(local[1] - c[1]) <= h[1]
        if over and top <= local[2] + 1e-6 and (best is None or top > best[0]):
            best = (top, part.id)
    return best[1] if best else None


def open_cylinder_parts(
    size: Sequence[float], wall: float, segments: int = 12
) -> tuple[list[list[float]], list[list[float]], list[list[float]]]:
    """An open round container (a pen pot, a bin): a square floor and a ring of wall staves.

    Half extents, centre offsets and xyzw orientations of each box part. At most 15
    staves: pybullet's createVisualShapeArray crashes the process beyond 16 parts.
    """
    r, h = size[0] / 2, size[2]
    stave = 2 * r * math.tan(math.pi / segments) / 2 + wall / 2  # half width, overlapping a little
    halves = [[r / math.sqrt(2), r / math.sqrt(2), wall / 2]]
    offsets = [[0.0, 0.0, -h / 2 + wall / 2]]
    turns = [[0.0, 0.0, 0.0, 1.0]]
    for k in range(segments):
        a = 2 * math.pi * k / segments
        halves.append([wall / 2, stave, h / 2])
        offsets.append([(r - wall / 2) * math.cos(a), (r - wall / 2) * math.sin(a), 0.0])
        turns.append([0.0, 0.0, math.sin(a / 2), math.cos(a / 2)])
    return halves, offsets, turns


_COLORS = {
    "red": (0.85, 0.12, 0.1), "blue": (0.1, 0.3, 0.85), "green": (0.1, 0.65, 0.2), "yellow": (0.98, 0.85, 0.1),
    "white": (0.95, 0.95, 0.93), "black": (0.08, 0.08, 0.08), "grey": (0.55, 0.55, 0.57), "gray": (0.55, 0.55, 0.57),
    "brown": (0.55, 0.36, 0.2), "orange": (0.98, 0.5, 0.05), "purple": (0.5, 0.2, 0.65), "pink": (0.95, 0.5, 0.7),
    "silver": (0.75, 0.75, 0.78), "wooden": (0.76, 0.6, 0.42), "wood": (0.76, 0.6, 0.42), "beige": (0.9, 0.85, 0.7),
    "cyan": (0.1, 0.8, 0.85), "magenta": (0.85, 0.1, 0.7), "gold": (0.85, 0.68, 0.2), "navy": (0.05, 0.1, 0.4),
}  # fmt: skip


def color_rgba(name: str | None, alpha: float = 1.0) -> list[float]:
    """A colour word as RGBA; unknown words get a neutral grey, never an error."""
    rgb = _COLORS.get((name or "").lower(), (0.6, 0.6, 0.6))
    return [*rgb, alpha]


@dataclass(frozen=True)
class SurfacePoint:
    """A destination point on a container or surface, in that twin's frame (so it moves with it)."""

    twin: str
    point: tuple[float, float, float]

    @staticmethod
    def from_world(twin: Twin, xyz: Any) -> SurfacePoint:
        local = Pose(vec3(xyz)).relative_to(twin.pose)
        return SurfacePoint(twin.id, local.position)

    def world(self, twin: Twin) -> tuple[float, float, float]:
        return twin.pose.compose(Pose(self.point)).position
