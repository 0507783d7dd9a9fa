"""The UR-10's 8-solution IK, compiled with numba: the closed form, the fitting of each solution
into the joint limits and the choice of the nearest, in one call (~5-8 us from Python).

Its own module so that numba is imported at the first solve, not whenever the kinematics
are (``studio parse`` and ``studio statechart`` never solve). The scalar helpers and the
constants are :mod:`studio.ur10.dh`'s, compiled here.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from studio.ur10.dh import (
    _EPS,
    _SINGULAR,
    _TWO_PI,
    A2,
    A3,
    D1,
    D4,
    D5,
    D6,
    LOWER,
    UPPER,
    VELOCITY_LIMITS,
    Affine,
    _mul,
    _pose_affine,
)

_mul_compiled = njit(cache=True)(_mul)
_pose_affine_compiled = njit(cache=True)(_pose_affine)


@njit(cache=True)
def _fit(a: float, ref: float, lo: float, hi: float) -> float:
    """``a``'s 2*pi-equivalent nearest ``ref``, shifted into [lo, hi] if it lies beyond.

    Half a turn either way is a tie (a gripper-down pose from a gripper-down reference): the
    unwound one, nearer zero, wins, whatever representation the solve gave, so that a move
    never winds the wrist a full half turn where the other way is as near."""
    while ref - a > math.pi:
        a += _TWO_PI
    while a - ref > math.pi:
        a -= _TWO_PI
    if abs(abs(a - ref) - math.pi) < 1e-9:
        other = a - _TWO_PI if a > ref else a + _TWO_PI
        if abs(other) < abs(a):
            a = other
    if a > hi:
        a -= _TWO_PI
    elif a < lo:
        a += _TWO_PI
    return a


@njit(cache=True)
def solutions_dh(T: Affine, ref: tuple[float, ...]) -> tuple[np.ndarray, int, int]:
    """The closed form, compiled: (solutions as rows of an 8x6 array, how many, the index of
    the one nearest ``ref`` by :func:`travel_time`); the count is -1 at the wrist singularity.

    Rows come in the library's order (shoulder left/right, wrist up/down, elbow up/down);
    each angle is fitted into the limits, a solution that does not fit is left out.
    theta2..4 follow from the planar 3-link chain left once theta1, theta5, theta6 are known
    (``inv(A1) T inv(A6) inv(A5)``, written out), so no matrix products are needed.
    """
    r00, r01, r02, px, r10, r11, r12, py, r20, r21, r22, pz = T
    out = np.empty((8, 6))
    n, best, best_time = 0, -1, math.inf
    p5x, p5y = px - D6 * r02, py - D6 * r12
    rho = math.hypot(p5x, p5y)
    if rho < D4 + _EPS:
        return out, 0, -1
    base_angle = math.atan2(p5y, p5x) + math.pi / 2
    spread = math.acos(D4 / rho)
    q = np.empty(6)
    for k1 in range(2):
        th1 = base_angle + spread if k1 == 0 else base_angle - spread
        s1, c1 = math.sin(th1), math.cos(th1)
        c5 = (px * s1 - py * c1 - D4) / D6
        if abs(c5) > 1.0 + 1e-9:
            continue
        c5 = max(-1.0, min(1.0, c5))
        x0, x1, x2 = c1 * r00 + s1 * r10, c1 * r01 + s1 * r11, c1 * r02 + s1 * r12
        hx, hy = c1 * px + s1 * py - D6 * x2, pz - D1 - D6 * r22
        for k5 in range(2):
            th5 = math.acos(c5) if k5 == 0 else -math.acos(c5)
            s5 = math.sin(th5)
            if abs(s5) < _SINGULAR:
                return out, -1, -1
            th6 = math.atan2((-r01 * s1 + r11 * c1) / s5, (r00 * s1 - r10 * c1) / s5)
            s6, c6 = math.sin(th6), math.cos(th6)
            x, y = hx + D5 * (s6 * x0 + c6 * x1), hy + D5 * (s6 * r20 + c6 * r21)
            c3 = (x * x + y * y - A2 * A2 - A3 * A3) / (2 * A2 * A3)
            if abs(c3) > 1.0 + 1e-9:
                continue
            c3 = max(-1.0, min(1.0, c3))
            th234 = math.atan2(
                c5 * (c6 * r20 - s6 * r21) - s5 * r22, c5 * (c6 * x0 - s6 * x1) - s5 * x2
            )
            for k3 in range(2):
                th3 = math.acos(c3) if k3 == 0 else -math.acos(c3)
                th2 = math.atan2(y, x) - math.atan2(A3 * math.sin(th3), A2 + A3 * math.cos(th3))
                q[0], q[1], q[2], q[3], q[4], q[5] = th1, th2, th3, th234 - th2 - th3, th5, th6
                slowest = 0.0
                for j in range(6):
                    a = _fit(q[j], ref[j], LOWER[j], UPPER[j])
                    if a < LOWER[j] - 1e-9 or a > UPPER[j] + 1e-9:
                        break
                    out[n, j] = a
                    slowest = max(slowest, abs(a - ref[j]) / VELOCITY_LIMITS[j])
                else:
                    if slowest < best_time:
                        best, best_time = n, slowest
                    n += 1
    return out, n, best


@njit(cache=True)
def solutions_world(
    dh_world: Affine, tcp: float, position: tuple[float, ...], wxyz: tuple[float, ...],
    ref: tuple[float, ...],
) -> tuple[np.ndarray, int, int, float]:  # fmt: skip
    """:func:`solutions_dh` of a world TCP pose, plus the wrist centre's distance from the
    shoulder (for the message when nothing reaches): the pose's matrix, the base and the
    TCP offset composed in the compiled code too, where they cost nothing."""
    t = _mul_compiled(_mul_compiled(dh_world, _pose_affine_compiled(position, wxyz)), (
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -tcp))  # fmt: skip
    out, n, best = solutions_dh(t, ref)
    return out, n, best, math.sqrt(t[3] ** 2 + t[7] ** 2 + (t[11] - D1) ** 2)
