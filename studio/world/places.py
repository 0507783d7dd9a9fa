"""Places in the cell the engine and the skill both need: the person, the hand-over point,
a free spot on a surface, a spot beside a landmark, the top of a rack.

They answer from the world model and the scene alone (no arm), so the dialogue can say
where a thing would go and the skill can go there by the same rule.
"""

from __future__ import annotations

import math

import numpy as np

from studio.pose import Pose
from studio.robot import WorldModel
from studio.scene import Scene, Twin

HANDOVER_DISTANCE = 0.9
HANDOVER_HEIGHT = 0.35


def top_level_centre(rack: Twin, pose: Pose) -> tuple[float, float]:
    """Where "on the rack" puts a thing: the middle of its highest board."""
    top = max(rack.parts, key=lambda p: p.center[2] + p.size[2] / 2)
    x, y, _ = pose.compose(Pose(top.center)).position
    return x, y


def handover_point(scene: Scene) -> tuple[float, float, float]:
    """Between the robot and the person, within easy reach of both."""
    bx, by, _ = scene.robot_base.position
    px, py, _ = scene.person_position
    d = math.hypot(px - bx, py - by) or 1.0
    k = min(HANDOVER_DISTANCE, 0.8 * d) / d
    return (bx + (px - bx) * k, by + (py - by) * k, HANDOVER_HEIGHT)


def free_spot(world: WorldModel, scene: Scene, surface: Twin, obj: Twin) -> tuple[float, float]:
    """A reachable point on a surface as far as possible from every other twin."""
    sp = world.pose_of(surface.id).position
    others = [world.pose_of(t.id).position for t in scene.twins if not t.surface and t.id != obj.id]
    radii = [max(t.size[0], t.size[1]) / 2 for t in scene.twins if not t.surface and t.id != obj.id]
    bx, by, _ = scene.robot_base.position
    px, py, _ = scene.person_position
    toward = np.array([px - bx, py - by]) / (math.hypot(px - bx, py - by) or 1.0)
    best, best_score = (sp[0], sp[1]), -1e9
    for gx in np.linspace(-surface.size[0] / 2 + 0.05, surface.size[0] / 2 - 0.05, 15):
        for gy in np.linspace(-surface.size[1] / 2 + 0.05, surface.size[1] / 2 - 0.05, 15):
            x, y = sp[0] + gx, sp[1] + gy
            r = math.hypot(x - bx, y - by)
            if not 0.45 <= r <= 0.9 or np.dot([x - bx, y - by], toward) < 0.3 * r:
                continue  # within easy reach, on the person's side of the robot
            clear = min(
                (
                    math.hypot(x - o[0], y - o[1]) - rad
                    for o, rad in zip(others, radii, strict=True)
                ),
                default=1.0,
            )
            score = min(clear, 0.25) - 0.05 * abs(r - 0.65)
            if score > best_score:
                best, best_score = (float(x), float(y)), score
    return best


def spot_beside(
    world: WorldModel,
    scene: Scene,
    landmark: Twin,
    obj: Twin,
    towards: tuple[float, float] | None = None,
) -> tuple[float, float]:
    """A point next to ``landmark`` ("next to the mug"): the clear, reachable side nearest the
    robot; with ``towards`` (a floor-plan direction), a side within 60 degrees of it if one is
    clear ("to the left of the mug"), else any side."""
    lp = world.pose_of(landmark.id).position
    gap = max(landmark.size[:2]) / 2 + max(obj.size[:2]) / 2 + 0.04
    others = [(world.pose_of(t.id).position, max(t.size[:2]) / 2) for t in scene.twins
              if not t.surface and t.id not in (obj.id, landmark.id)]  # fmt: skip
    bx, by, _ = scene.robot_base.position
    best, best_score = None, -1e9
    for k in range(12):
        a = 2 * math.pi * k / 12
        if towards is not None and math.cos(a) * towards[0] + math.sin(a) * towards[1] < 0.5:
            continue
        x, y = lp[0] + gap * math.cos(a), lp[1] + gap * math.sin(a)
        r = math.hypot(x - bx, y - by)
        if not 0.4 <= r <= 1.0:
            continue
        clear = min((math.hypot(x - o[0], y - o[1]) - rad for o, rad in others), default=1.0)
        score = min(clear, 0.15) - 0.1 * abs(r - 0.7)
        if clear > max(obj.size[:2]) / 2 + 0.01 and score > best_score:
            best, best_score = (float(x), float(y)), score
    if best is None and towards is not None:
        return spot_beside(world, scene, landmark, obj)
    return best if best is not None else (float(lp[0]), float(lp[1]))
