"""Where the taught poses' labels go, so that they never pile up on one spot.

After Done the pregrasp, grasp and postgrasp ghosts stand over the object, now in the box,
and the destination ghost stands over the box too: labels hung 10 cm over each ghost
overlapped into one smudge. Each label is placed over its ghost and lifted, when another
label near it (in plan) is already within a line's height, to just above that one: a column
that reads from the lowest pose up. Pure, so it is tested without a browser.
"""

from __future__ import annotations

from collections.abc import Mapping

from studio.pose import Pose

#: the label's height over its ghost's TCP (m)
OVER = 0.10
#: the least height between two labels that stand near each other in plan (m): a line of
#: label text is about 20 px at the start view's 2 m, this is about 35 px
GAP = 0.08
#: labels further apart than this in plan never lift one another (m)
NEAR = 0.30


def label_positions(poses: Mapping[str, Pose]) -> dict[str, tuple[float, float, float]]:
    """Each label's world position, from the ghosts' poses (name -> TCP pose)."""
    placed: dict[str, tuple[float, float, float]] = {}
    order = sorted(poses, key=lambda name: (poses[name].position[2], name))
    for name in order:
        x, y, z = poses[name].position
        z += OVER
        for other in sorted(placed.values(), key=lambda p: p[2]):
            near = (other[0] - x) ** 2 + (other[1] - y) ** 2 < NEAR**2
            if near and abs(other[2] - z) < GAP:
                z = other[2] + GAP
        placed[name] = (float(x), float(y), float(z))
    return placed
