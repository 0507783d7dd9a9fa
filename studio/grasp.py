"""Default grasps derived from a twin's descriptor (shape, size, mass).

The paper's prototype embedded Pregrasp, Force and Postgrasp into the Grasp and
derived the grasp from the object's descriptor. We keep that as the *default*
(so a person can teach a whole task with only Object, Destination and Release)
while every one of them can still be taught on its own.

All poses here are TCP poses **relative to the object's frame** (its centre,
z up, turned by its yaw), so a taught task still works after the object moved.
Pure maths: no pybullet.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from studio.pose import Pose, Wxyz, quat_about_axis, quat_from_matrix, quat_multiply, vec3
from studio.scene import Twin

#: Distance from the TCP (between the finger pads) to the fingertips, metres.
TCP_TO_TIP = 0.01
#: Fingertips this far above the supporting surface when grasping flat objects, metres.
TIP_CLEARANCE = 0.003
#: How far above the TCP the finger pads reach (then the palm), metres.
PAD_REACH = 0.06
#: Largest object the jaws open around, metres (the gripper's stroke less a margin).
MAX_GRASP_WIDTH = 0.10
PREGRASP_CLEARANCE = 0.10
DEFAULT_LIFT = 0.20
GRAVITY = 9.81


@dataclass(frozen=True)
class GraspPoses:
    """Pregrasp, Grasp and Postgrasp as object-relative TCP poses."""

    pregrasp: Pose
    grasp: Pose
    postgrasp: Pose


def grasp_width(twin: Twin) -> float:
    """The object's width between the jaws: its narrower horizontal extent."""
    return float(min(twin.size[0], twin.size[1]))


def can_grasp(twin: Twin) -> bool:
    return twin.graspable and grasp_width(twin) <= MAX_GRASP_WIDTH


def top_down_rotation(jaws_along_object_x: bool) -> Wxyz:
    """Gripper z pointing down; the jaws (gripper y) along the object's x or y axis."""
    down = quat_about_axis((1.0, 0.0, 0.0), math.pi)  # gripper y -> -y, z -> -z
    turn = quat_about_axis((0.0, 0.0, 1.0), math.pi / 2)
    return quat_multiply(turn, down) if jaws_along_object_x else down


def grasp_height(twin: Twin) -> float:
    """TCP height above the object's centre for a top-down grasp.

    At the centre when possible; higher for tall objects, so that their top stays
    clear of the palm (the pads reach ``PAD_REACH`` above the TCP); lower for flat
    ones, so that the pads overlap them with the fingertips just off the table.
    """
    half = twin.size[2] / 2.0
    lowest = -half + TCP_TO_TIP + TIP_CLEARANCE
    below_palm = half - PAD_REACH + 0.005
    lo = max(lowest, below_palm)
    hi = max(lowest, half - 0.01)
    return float(min(max(0.0, lo), hi))


def default_grasp(
    twin: Twin, approach: str = "above", robot_xy: tuple[float, float] = (0.0, 0.0)
) -> GraspPoses:
    """The descriptor-derived grasp: from above (default) or from the side facing the robot."""
    if approach == "side":
        side = side_grasps(twin, robot_xy)[0]
        g = side_grasp(twin, side)
        return replace(g, postgrasp=lifted(g.grasp, DEFAULT_LIFT))
    jaws_x = twin.size[0] <= twin.size[1]
    rot = top_down_rotation(jaws_x)
    ox, oy, oz = twin.grasp_offset
    z = grasp_height(twin) + oz
    return GraspPoses(
        pregrasp=_pose(rot, (ox, oy, z + PREGRASP_CLEARANCE + twin.size[2] / 2.0)),
        grasp=_pose(rot, (ox, oy, z)),
        postgrasp=_pose(rot, (ox, oy, z + DEFAULT_LIFT)),
    )


# ----- side grasps: the jaws closing horizontally, the approach level or angled down -----

#: How far a side grasp lifts straight up where nothing is over the object, metres.
SIDE_LIFT = 0.04
#: The first lift off the support before a pull-out (under a shelf there is little room).
LIFT_OFF = 0.01
#: Tilts of a side approach below the horizontal, degrees: level is the thinnest under a
#: board; angled down, the palm and the wrist rise clear of the surface beside a short object.
SIDE_PITCHES = (0.0, 8.0, 15.0, 22.0, 30.0, 40.0)
#: Side grasp heights tried this far apart, metres.
SIDE_HEIGHT_STEP = 0.01
#: Approach headings tried round the object (evenly spaced, the robot's side first).
SIDE_HEADINGS = 16
#: Half the pads' height across the jaws in a side grasp (the fingers are 25 mm wide), metres.
PAD_HALF = 0.0125
#: The TCP at least this far above the object's bottom in a side grasp: the pads' lower edge
#: stays 7.5 mm off the surface the object stands on.
SIDE_SUPPORT_CLEARANCE = 0.02


@dataclass(frozen=True)
class SideGrasp:
    """One way of taking an object from the side, in the object's frame."""

    #: the direction the gripper moves in to grasp, radians about z from the object's x
    heading: float
    #: how far the approach points down from the horizontal, radians
    pitch: float
    #: the TCP's height above the object's centre, metres
    height: float
    #: turned half a turn about the approach (the same arm pose but the last joint: the
    #: gripper is symmetric, so the search leaves it out)
    flipped: bool = False

    @property
    def angled(self) -> bool:
        return self.pitch > 1e-6


def side_heights(twin: Twin) -> list[float]:
    """TCP heights over the object's centre a side grasp may take, the middle (or the nearest
    to it) first, then every centimetre up to near the top (the wrist then clears the
    surface) and down to where the pads stay off the surface (least room needed above)."""
    half = twin.size[2] / 2.0
    lo, hi = -half + SIDE_SUPPORT_CLEARANCE, half - PAD_HALF - 0.005
    if lo >= hi:
        return [float(min(lo, half - PAD_HALF))]
    mid = min(max(0.0, lo), hi)
    steps = np.arange(lo, hi + 1e-9, SIDE_HEIGHT_STEP)
    return [float(mid)] + sorted(
        (float(z) for z in steps if abs(z - mid) > 0.004), key=lambda z: abs(z - mid)
    )


def side_grasps(twin: Twin, robot_xy: tuple[float, float] = (0.0, 0.0)) -> list[SideGrasp]:
    """Every side grasp worth trying, best first: from the robot's side, level, at the middle
    first; then turned further round the object, angled down, higher or lower."""
    toward = math.atan2(twin.position[1] - robot_xy[1], twin.position[0] - robot_xy[0])
    toward -= math.radians(twin.yaw)  # in the object's frame
    step = 2 * math.pi / SIDE_HEADINGS
    heights = side_heights(twin)
    ranked: list[tuple[float, SideGrasp]] = []
    for k in range(SIDE_HEADINGS):
        turn = (k + 1) // 2 * (1 if k % 2 else -1)  # 0, +1, -1, +2, -2 ...
        for pitch in SIDE_PITCHES:
            for z in heights:
                cost = abs(turn) + pitch / 10 + 20 * abs(z - heights[0])
                ranked.append((cost, SideGrasp(toward + turn * step, math.radians(pitch), z)))
    ranked.sort(key=lambda c: c[0])
    return [g for _, g in ranked]


def side_rotation(g: SideGrasp) -> Wxyz:
    """Gripper z along the approach, the jaws (gripper y) horizontal across it."""
    ch, sh = math.cos(g.heading), math.sin(g.heading)
    z = np.array([ch * math.cos(g.pitch), sh * math.cos(g.pitch), -math.sin(g.pitch)])
    y = np.array([sh, -ch, 0.0])  # so that gripper x points up unless flipped
    rot = quat_from_matrix(np.column_stack([np.cross(y, z), y, z]))
    return quat_multiply(rot, quat_about_axis((0.0, 0.0, 1.0), math.pi)) if g.flipped else rot


def side_grasp(twin: Twin, g: SideGrasp) -> GraspPoses:
    """Pregrasp back along the approach, the TCP on the object's axis, a short lift."""
    grasp = side_grasp_pose(twin, g)
    approach = grasp.matrix()[:3, 2]
    return GraspPoses(
        pregrasp=grasp.translated(*(-approach * PREGRASP_CLEARANCE)),
        grasp=grasp,
        postgrasp=grasp.translated(dz=SIDE_LIFT),
    )


def side_grasp_pose(twin: Twin, g: SideGrasp) -> Pose:
    """The TCP at the grasp: on the object's axis at the grasp's height."""
    at = np.asarray(twin.grasp_offset, float) + (0.0, 0.0, g.height)
    return _pose(side_rotation(g), tuple(at))


def pulled_out(g: GraspPoses, distance: float, rise: float) -> GraspPoses:
    """The grasp with a Postgrasp drawn back ``distance`` horizontally the way the gripper came
    in, then ``rise`` up: under a shelf it cannot lift far (see :func:`lift_waypoints`)."""
    back = np.asarray(g.grasp.position) - np.asarray(g.pregrasp.position)
    back[2] = 0.0
    n = float(np.linalg.norm(back))
    if n < 1e-9:  # a vertical approach: nothing to pull out of
        return replace(g, postgrasp=lifted(g.grasp, rise))
    d = -back / n * distance
    return replace(g, postgrasp=g.grasp.translated(float(d[0]), float(d[1]), LIFT_OFF + rise))


def lift_waypoints(grasp: Pose, post: Pose) -> tuple[Pose, ...]:
    """The straight lines from the grasp to the Postgrasp, the last one ending at Postgrasp.

    Straight up where the Postgrasp is above the grasp; where it is off to the side (a pull
    out from under a shelf), first ``LIFT_OFF`` up, then level across, then up to it, so the
    object never drags on its support nor rises into what is over it.
    """
    g, p = np.asarray(grasp.position), np.asarray(post.position)
    if float(np.linalg.norm(p[:2] - g[:2])) < 0.01:
        return (post,)
    off = min(LIFT_OFF, max(0.0, float(p[2] - g[2])))
    up = Pose((float(g[0]), float(g[1]), float(g[2] + off)), grasp.wxyz)
    across = Pose((float(p[0]), float(p[1]), float(g[2] + off)), post.wxyz)
    return tuple(q for q in (up, across) if q.distance(grasp)[0] > 1e-4) + (post,)


def lifted(grasp: Pose, lift_m: float) -> Pose:
    """A Postgrasp ``lift_m`` above the grasp (object frame z is world up)."""
    return grasp.translated(dz=float(lift_m))


def fits_in(obj: Twin, container: Twin, margin: float = 0.01) -> bool:
    """Whether ``obj``'s footprint fits inside ``container``'s walls (turned as needed)."""
    a, b = sorted(obj.size[:2], reverse=True)
    inner = [s - 2 * container.wall - margin for s in container.size[:2]]
    if container.shape == "cylinder":
        return math.hypot(a, b) <= inner[0]
    big, small = sorted(inner, reverse=True)
    return a <= big and b <= small


def default_force(twin: Twin) -> float:
    """Closing force in newtons: ~10 g of grip per gram of object (friction ~1 on both pads).

    Light objects get little: squeezing a 10 g pen with 10 N makes it squirt out
    of the jaws (in the simulation as in a real hand).
    """
    return float(min(80.0, max(3.0, 2.0 + 80.0 * twin.mass)))


def _pose(rot: Wxyz, position: tuple[float, ...]) -> Pose:
    return Pose(vec3(position), rot)
