"""Planned paths as motions: corners rounded where that stays collision-free, then timed
within the UR-10's joint velocity and acceleration limits by TOPP-RA.

A planned path is straight joint-space segments through via points. Stopping at every
via point is safe but halting; a rounded corner keeps moving. Each corner is replaced by
a quadratic Bezier blend that starts ``r`` before the via point on the segment coming in
and ends ``r`` after it on the segment going out (tangent to both, so the path has no
kink; it passes within ``r / 2`` of the via point). The rounded path leaves the straight
segments the planner checked, so :func:`collision_free_blend` re-checks it with the
collision model and shrinks ``r`` (finally to 0: stop at the via points) until it is free.

TOPP-RA (``toppra``, PyPI) then finds the fastest timing along exactly that geometric
path within per-joint velocity and acceleration bounds, from rest to rest; a corner
left sharp splits the path into pieces, each timed from rest to rest. We chose TOPP-RA
over Ruckig because it follows a given geometric path, and the path is what was checked
for collisions; Ruckig's community version times each joint between states on its own
(no intermediate waypoints offline), so it could only stop at every via point
(``bench/path_timing.py`` measures both).

A straight move with no via points keeps today's min-jerk timing
(:func:`studio.motion.trajectory.trajectory`).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from studio.motion.collision import SEGMENT_STEP, CollisionModel
from studio.motion.trajectory import trajectory
from studio.ur10.limits import JOINT_ACCELERATION_LIMITS, JOINT_SPEED_LIMITS

#: The largest corner rounding tried (rad along each segment, Euclidean in joint space): a
#: blend of 0.15 rad passes within 0.075 rad (4 deg) of the via point.
BLEND = 0.15
#: Tries of a smaller rounding before stopping at the via points instead.
BLEND_TRIES = (1.0, 0.5, 0.25)
#: Path length between the checked samples of a rounded corner (rad): about what the arm
#: moves in one control period, so no set-point it runs falls between two checks.
BLEND_CHECK_STEP = 0.005
#: The fraction of the limits TOPP-RA is given, so that the sampled set-points (checked at
#: TOPP-RA's grid, not between) stay within the limits themselves.
LIMIT_MARGIN = 0.95
#: TOPP-RA's grid (its cost grows with the points): along a line the bounds on the path
#: speed and acceleration are the same everywhere, so a few points do (the timing is then a
#: little short of optimal, never beyond the limits); a blend turns, and gets this many.
GRID_LINE = 0.1
GRID_BLEND_POINTS = 24
_TINY = 1e-9


class RoundedPath:
    """Straight segments through ``points`` with corner ``i`` rounded by ``radii[i - 1]``,
    by path length ``s``: piecewise quadratic ``q(s) = c0 + c1 (s - s0) + c2 (s - s0)^2``
    (a line has ``c2 = 0``; a blend's ``c1`` is the incoming direction), so its first
    derivative is continuous (unit length on the lines) and its second piecewise constant.
    A zero radius leaves a sharp corner: :func:`pieces` splits a path there."""

    def __init__(self, points: np.ndarray, radii: Sequence[float]) -> None:
        starts: list[float] = []
        c0: list[np.ndarray] = []
        c1: list[np.ndarray] = []
        c2: list[np.ndarray] = []
        s = 0.0
        pos = points[0]
        for i in range(len(points) - 1):
            seg = points[i + 1] - points[i]
            length = float(np.linalg.norm(seg))
            u = seg / length if length > _TINY else np.zeros_like(seg)
            r_out = radii[i] if i < len(radii) else 0.0  # rounding of the corner at points[i + 1]
            end = points[i + 1] - u * r_out
            line = float(np.linalg.norm(end - pos))
            if line > _TINY:
                starts.append(s)
                c0.append(pos)
                c1.append(u)
                c2.append(np.zeros_like(u))
                s += line
            pos = end
            if r_out > _TINY:
                nxt = points[i + 2] - points[i + 1]
                v = nxt / float(np.linalg.norm(nxt))
                starts.append(s)
                c0.append(pos)
                c1.append(u)
                c2.append((v - u) / (4 * r_out))
                s += 2 * r_out
                pos = points[i + 1] + v * r_out
        self._s0 = np.asarray(starts)
        self._c0, self._c1, self._c2 = np.asarray(c0), np.asarray(c1), np.asarray(c2)
        self.length = s
        self.breaks = np.append(self._s0, s)
        self._curved = [bool(np.any(c)) for c in c2]

    def __call__(self, path_positions: float | np.ndarray, order: int = 0) -> np.ndarray:
        s = np.atleast_1d(np.asarray(path_positions, dtype=float))
        k = np.clip(np.searchsorted(self._s0, s, side="right") - 1, 0, len(self._s0) - 1)
        tau = (s - self._s0[k])[:, None]
        if order == 0:
            out = self._c0[k] + self._c1[k] * tau + self._c2[k] * tau**2
        elif order == 1:
            out = self._c1[k] + 2 * self._c2[k] * tau
        else:
            out = np.broadcast_to(2 * self._c2[k], (len(s), self.dof)).copy()
        return out if np.ndim(path_positions) else out[0]

    def elements(self) -> list[tuple[float, float, bool]]:
        """(start, end, curved) of each line and blend, by path length."""
        return list(zip(self.breaks[:-1], self.breaks[1:], self._curved, strict=True))

    def grid(self) -> np.ndarray:
        """TOPP-RA's grid points: :data:`GRID_LINE` apart on the lines,
        :data:`GRID_BLEND_POINTS` on each blend, every element boundary among them."""
        parts = []
        for a, b, curved in self.elements():
            n = GRID_BLEND_POINTS if curved else max(4, int(math.ceil((b - a) / GRID_LINE)))
            parts.append(np.linspace(a, b, n + 1))
        return np.unique(np.concatenate(parts))

    @property
    def dof(self) -> int:
        return int(self._c0.shape[1])

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.length])


def corner_radii(points: np.ndarray, blend: float) -> list[float]:
    """Each interior corner's rounding: ``blend``, at most half of either segment (so two
    blends never overlap), 0 where the path does not turn."""
    seg = np.diff(points, axis=0)
    lengths = np.linalg.norm(seg, axis=1)
    radii = []
    for i in range(1, len(points) - 1):
        if lengths[i - 1] < _TINY or lengths[i] < _TINY:
            radii.append(0.0)
            continue
        turn = 1.0 - float(seg[i - 1] @ seg[i]) / (lengths[i - 1] * lengths[i])
        radii.append(0.0 if turn < 1e-12 else min(blend, 0.5 * lengths[i - 1], 0.5 * lengths[i]))
    return radii


def pieces(points: np.ndarray, blend: float) -> list[RoundedPath]:
    """The path from ``points[0]`` through the via points to ``points[-1]``, rounded by
    ``blend``, split at the corners left sharp (the arm stops there)."""
    radii = corner_radii(points, blend)
    out, first = [], 0
    for i, r in enumerate(radii, start=1):
        if r <= _TINY and _turns(points, i):
            out.append(RoundedPath(points[first : i + 1], radii[first : i - 1]))
            first = i
    out.append(RoundedPath(points[first:], radii[first:]))
    return [p for p in out if p.length > _TINY]


def _turns(points: np.ndarray, i: int) -> bool:
    a, b = points[i] - points[i - 1], points[i + 1] - points[i]
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    return na > _TINY and nb > _TINY and float(a @ b) < na * nb * (1.0 - 1e-12)


def dense(path: RoundedPath, step: float = SEGMENT_STEP) -> np.ndarray:
    """Joint vectors along ``path`` at most ``step`` apart (path length), ends and every
    element boundary included."""
    n = max(1, int(math.ceil(path.length / step)))
    s = np.union1d(np.linspace(0.0, path.length, n + 1), path.breaks)
    return np.asarray(path(s))


def blend_samples(path: RoundedPath, step: float = BLEND_CHECK_STEP) -> list[np.ndarray]:
    """Each rounded corner of ``path`` as joint vectors at most ``step`` apart, its ends
    included: all that is new against the straight segments the planner checked (the rest of
    each segment is a part of one)."""
    out = []
    for a, b, curved in path.elements():
        if curved:
            n = max(2, int(math.ceil((b - a) / step)))
            out.append(np.asarray(path(np.linspace(a, b, n + 1))))
    return out


def collision_free_blend(
    model: CollisionModel, path: Sequence[Sequence[float]], blend: float = BLEND
) -> float:
    """The largest rounding of ``path``'s corners (``blend`` times one of
    :data:`BLEND_TRIES`) whose every rounded corner ``model`` finds free (its samples,
    :data:`BLEND_CHECK_STEP` apart, checked in one batch); 0 (stop at every via point, the path as planned) when
    none is. ``path`` is the planner's: its straight segments are free."""
    points = np.asarray(path, dtype=float)
    if len(points) < 3:
        return 0.0
    for factor in BLEND_TRIES:
        corners = [c for p in pieces(points, blend * factor) for c in blend_samples(p)]
        if not corners or bool(np.all(model.free(np.vstack(corners)))):
            return blend * factor
    return 0.0


def velocity_limits(fraction: float) -> np.ndarray:
    """The joint speed limits a move at ``fraction`` of full speed keeps (rad/s)."""
    return np.asarray(JOINT_SPEED_LIMITS) * fraction


def acceleration_limits(fraction: float) -> np.ndarray:
    """The joint acceleration limits at ``fraction`` of full speed (rad/s^2): a slower move is
    the full-speed one stretched in time, so its accelerations scale with the square (at the
    default 0.35, 0.61 rad/s^2: about the peak of today's min-jerk moves of a radian or two.
    Scaled linearly, 1.75 rad/s^2, the shelves bottle's carry found no path round the post
    within the planner's time in one test order, where the slower stops of min-jerk did)."""
    return np.asarray(JOINT_ACCELERATION_LIMITS) * fraction**2


def timed_path(
    points: np.ndarray, blend: float, velocity: np.ndarray, acceleration: np.ndarray, dt: float
) -> np.ndarray:
    """Joint set-points every ``dt`` (one row each, the start left out, the end last) along
    the rounded path through ``points``, timed by TOPP-RA within ``velocity`` and
    ``acceleration`` (rad/s, rad/s^2 per joint), at rest at the start, the end and every
    corner left sharp. Where stopping at the corners is quicker, stopping it is: a corner
    between moves of different joints (a hub path: turn the base, then unfold) gains nothing
    from rounding, which couples joints that would each slow down anyway, and TOPP-RA then
    times the curve slower than two stops."""
    rounded = _timed_pieces(points, blend, velocity, acceleration, dt)
    if blend <= 0.0:
        return rounded
    stopping = _timed_pieces(points, 0.0, velocity, acceleration, dt)
    return rounded if len(rounded) <= len(stopping) else stopping


def _timed_pieces(
    points: np.ndarray, blend: float, velocity: np.ndarray, acceleration: np.ndarray, dt: float
) -> np.ndarray:
    rows = [_timed(p, velocity * LIMIT_MARGIN, acceleration * LIMIT_MARGIN, dt)
            for p in pieces(np.asarray(points, dtype=float), blend)]  # fmt: skip
    if not rows:
        return np.asarray(points[-1:], dtype=float)
    return np.vstack(rows)


def _timed(
    path: RoundedPath, velocity: np.ndarray, acceleration: np.ndarray, dt: float
) -> np.ndarray:
    grid = path.grid()
    algorithm, constraint, as_toppra = _toppra()
    algo = algorithm.TOPPRA(
        [constraint.JointVelocityConstraint(velocity),
         constraint.JointAccelerationConstraint(acceleration)],
        as_toppra(path), gridpoints=grid, parametrizer="ParametrizeConstAccel",
    )  # fmt: skip
    timed = algo.compute_trajectory(0.0, 0.0)
    if timed is None or not math.isfinite(timed.duration):  # not seen: min-jerk along it
        samples = dense(path)
        return trajectory(samples[0], list(samples[1:]), velocity, dt)
    steps = max(1, int(math.ceil(timed.duration / dt)))
    # stretched by under one step so that the last set-point is the end itself
    times = np.arange(1, steps + 1) * (timed.duration / steps)
    return np.asarray(timed(times))


@functools.cache
def _toppra() -> tuple[Any, Any, Any]:
    """toppra's algorithm and constraint modules and our path as its geometric path, loaded
    when a path is first timed: importing toppra costs about 1.6 s (it loads matplotlib and
    scipy.interpolate), which no command that never times a planned path should pay."""
    import toppra.algorithm
    import toppra.constraint
    import toppra.interpolator

    class AsToppraPath(toppra.interpolator.AbstractGeometricPath):
        """A :class:`RoundedPath` under toppra's interface (it evaluates the same function)."""

        def __init__(self, path: RoundedPath) -> None:
            self._path = path

        def __call__(self, path_positions: Any, order: int = 0) -> np.ndarray:
            return self._path(path_positions, order)

        @property
        def dof(self) -> int:
            return self._path.dof

        @property
        def path_interval(self) -> np.ndarray:
            return self._path.path_interval

    return toppra.algorithm, toppra.constraint, AsToppraPath
