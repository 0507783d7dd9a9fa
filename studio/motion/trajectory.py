"""Joint trajectories every arm back end follows: min-jerk timing within the UR-10's
speed limits, and straight TCP lines as IK waypoints.

The simulator and the ideal kinematic arm both time their motions here, so the
person sees the same motion whichever back end runs.
"""

from __future__ import annotations

import math

import numpy as np

from studio.pose import Pose, canonical, quat_multiply, rotvec, vec3
from studio.robot import Command
from studio.ur10.kinematics import VELOCITY_LIMITS, UR10Kinematics

LINEAR_STEP = 0.01  # metres between IK waypoints of a straight-line move
#: Fraction of the UR-10's joint speed limits used by default: brisk, yet legible to a person.
DEFAULT_SPEED = 0.35
#: Seconds between arm set-points: the simulator's 120 Hz control (two 240 Hz physics
#: steps), close to the real UR's 125 Hz; every back end times its motions on it.
CONTROL_PERIOD = 2 / 240


def speed_fraction(speed: float = 1.0) -> float:
    """The fraction of the joint limits a command's ``speed`` (clamped to 0.05-1) moves at."""
    return DEFAULT_SPEED * max(0.05, min(1.0, speed))


def speed_limits(speed: float = 1.0) -> np.ndarray:
    """Joint speed limits (rad/s) a min-jerk move with a command's ``speed`` is timed within."""
    return np.asarray(VELOCITY_LIMITS) * speed_fraction(speed)


def trajectory(
    start: np.ndarray, waypoints: list[np.ndarray], limits: np.ndarray, dt: float
) -> np.ndarray:
    """Joint targets at every ``dt`` (one row each): min-jerk timing along the
    piecewise-linear joint path through the waypoints, within the speed limits."""
    points = np.vstack([start, *waypoints])
    seg = np.abs(np.diff(points, axis=0))
    # time for each segment at the speed limits; min-jerk peaks at 1.875x the mean speed
    durations = np.maximum(np.max(seg / limits, axis=1), 1e-6)
    total = max(float(durations.sum()) * 1.875, 0.3 if len(waypoints) == 1 else 0.2)
    cum = np.concatenate([[0.0], np.cumsum(durations)])
    cum /= cum[-1]
    n = max(1, int(math.ceil(total / dt)))
    s = np.arange(1, n + 1) / n
    u = 10 * s**3 - 15 * s**4 + 6 * s**5  # min-jerk progress 0..1
    k = np.clip(np.searchsorted(cum, u, side="right") - 1, 0, len(points) - 2)
    span = cum[k + 1] - cum[k]
    a = np.where(span > 0, (u - cum[k]) / np.where(span > 0, span, 1.0), 0.0)
    return points[k] + (points[k + 1] - points[k]) * a[:, None]


def interpolate_poses(start: Pose, end: Pose, n: int) -> list[Pose]:
    """``n`` poses from just after ``start`` to ``end``: positions linear, rotations by slerp.

    The rotations are computed in one batch (numpy over all n): pose by pose, these calls
    were a tenth of a headless pick-and-place's wall time.
    """
    rel = np.asarray(rotvec(quat_multiply(start.inverse().wxyz, end.wxyz)))
    a = np.arange(1, n + 1, dtype=float) / n
    angle = float(np.linalg.norm(rel))
    axis = rel / angle if angle > 1e-12 else np.zeros(3)
    half = 0.5 * angle * a
    steps = np.column_stack([np.cos(half), np.sin(half)[:, None] * axis])  # (n, 4) wxyz
    rots = _qmul_many(np.asarray(start.wxyz, float), steps)
    p0, p1 = np.asarray(start.position), np.asarray(end.position)
    pos = p0 + (p1 - p0) * a[:, None]
    return [Pose(vec3(p), canonical(q)) for p, q in zip(pos, rots, strict=True)]


def _qmul_many(q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``q @ r[k]`` for every row of ``r`` (wxyz), in one numpy expression."""
    w0, x0, y0, z0 = q
    w1, x1, y1, z1 = r.T
    return np.column_stack(
        [
            w0 * w1 - x0 * x1 - y0 * y1 - z0 * z1,
            w0 * x1 + x0 * w1 + y0 * z1 - z0 * y1,
            w0 * y1 - x0 * z1 + y0 * w1 + z0 * x1,
            w0 * z1 + x0 * y1 - y0 * x1 + z0 * w1,
        ]
    )


def linear_waypoints(
    kin: UR10Kinematics, q_start: np.ndarray, target: Pose
) -> list[np.ndarray] | str:
    """IK waypoints every centimetre along the straight line (orientation interpolated).

    Each solution is the one nearest the previous, so the arm never flips configuration
    on the way; a message says where the line leaves the reachable space.
    """
    start = kin.fk(q_start)
    dist = start.distance(target)[0]
    n = max(1, int(math.ceil(dist / LINEAR_STEP)))
    q = tuple(float(v) for v in q_start)
    waypoints: list[np.ndarray] = []
    for pose in interpolate_poses(start, target, n):
        ik = kin.ik(pose, q)
        if ik.joints is None:
            return f"cannot reach {fmt_position(pose)} on the way to {fmt_position(target)}: {ik.reason}"
        q = ik.joints
        waypoints.append(np.asarray(q))
    return waypoints


def joint_waypoints(
    kin: UR10Kinematics, q_start: np.ndarray, target: Pose
) -> list[np.ndarray] | str:
    """The IK solution nearest the current joints, as one waypoint; or why there is none."""
    ik = kin.ik(target, tuple(float(v) for v in q_start))
    if ik.joints is None:
        return f"cannot reach {fmt_position(target)}: {ik.reason}"
    return [np.asarray(ik.joints)]


def fmt_position(p: Pose) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in p.position) + ")"


def move_joints_path(cmd: Command) -> list[np.ndarray] | str:
    """A ``move_joints`` command's waypoints (``via`` then ``joints``), or what is wrong."""
    if cmd.joints is None or any(len(q) != 6 for q in (*cmd.via, cmd.joints)):
        return "move_joints needs six joint angles (and six per via point)"
    return [np.asarray(q, dtype=float) for q in (*cmd.via, cmd.joints)]
