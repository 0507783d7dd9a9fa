"""UR-10 forward and analytic inverse kinematics.

The standard UR-10 Denavit-Hartenberg parameters reproduce pybullet's
``base``->``tool0`` transform to 1e-11 m (FIELD_NOTES), so a closed-form IK is
exact for this model: all 8 solutions, the one nearest the current joints,
joint limits respected.

The 8-solution solve, the fitting into the joint limits and the choice of the nearest
solution are one numba-compiled closed form (:func:`studio.ur10.ik_kernel.solutions_world`, ~5 us from Python;
``ur-analytic-ik``'s C++ call alone took 20-30 us, most of it crossing into Python, and
our wrapper round it as much again). It returns exactly the library's solutions, in its
order (``tests/ur10/test_kinematics.py`` checks). Our previous scalar closed form
(:func:`ik_tool0_closed_form`) stays for the wrist singularity, where it keeps the current
wrist turn (the library fixed theta6 = 0), and as the reference ``bench/ik_speed.py``
compares against. The compiled code is cached on disk (``cache=True``) and loaded at the
first solve, not on import: a process that solves pays numba's start-up (~0.5 s import,
~0.5 s first call) once, and a command that never solves (``studio parse``) does not.

Frames: ``base_link`` is the URDF root placed at the scene's robot pose; the DH
``base`` frame is ``base_link`` turned 180 deg about z; the TCP is ``tool0`` moved
``TCP_OFFSET`` along its z axis.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from studio.pose import Pose, quat_from_rotvec, rotvec, vec3
from studio.ur10.dh import (
    _EPS,
    _TWO_PI,
    A2,
    A3,
    ALPHA,
    D4,
    D6,
    LOWER,
    UPPER,
    VELOCITY_LIMITS,
    A,
    Affine,
    D,
    _mul,
    _pose_affine,
)
from studio.ur10.model import TCP_OFFSET


@dataclass(frozen=True)
class IKResult:
    """An IK answer: ``joints`` is None when the pose is unreachable, with ``reason`` saying why."""

    joints: tuple[float, ...] | None
    solutions: tuple[tuple[float, ...], ...] = ()
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.joints is not None


_CA = tuple(math.cos(a) for a in ALPHA)
_SA = tuple(math.sin(a) for a in ALPHA)


def _dh(theta: float, i: int) -> Affine:
    ct, st = math.cos(theta), math.sin(theta)
    ca, sa, a = _CA[i], _SA[i], A[i]
    return (ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0.0, sa, ca, D[i])


def _inv(m: Affine) -> Affine:
    r0, r1, r2, tx, r3, r4, r5, ty, r6, r7, r8, tz = m
    return (
        r0, r3, r6, -(r0 * tx + r3 * ty + r6 * tz),
        r1, r4, r7, -(r1 * tx + r4 * ty + r7 * tz),
        r2, r5, r8, -(r2 * tx + r5 * ty + r8 * tz),
    )  # fmt: skip


def _to_affine(m: np.ndarray) -> Affine:
    return tuple(np.asarray(m, dtype=float)[:3, :4].ravel().tolist())


def _to_matrix(a: Affine) -> np.ndarray:
    return np.array((*a, 0.0, 0.0, 0.0, 1.0)).reshape(4, 4)


def fk_tool0(q: tuple[float, ...] | list[float] | np.ndarray) -> np.ndarray:
    """``tool0`` in the DH ``base`` frame, as a 4x4 matrix."""
    m = _dh(float(q[0]), 0)
    for i in range(1, 6):
        m = _mul(m, _dh(float(q[i]), i))
    return _to_matrix(m)


def _wrap_near(angle: float, ref: float, lo: float, hi: float) -> float | None:
    """The 2*pi-equivalent of ``angle`` nearest ``ref`` within [lo, hi], or None."""
    a = angle + _TWO_PI * round((ref - angle) / _TWO_PI)
    for cand in (a, a - _TWO_PI, a + _TWO_PI):
        if lo - 1e-9 <= cand <= hi + 1e-9 and abs(cand - ref) <= math.pi + 1e-9:
            return min(max(cand, lo), hi)
    for cand in (a, a - _TWO_PI, a + _TWO_PI):
        if lo - 1e-9 <= cand <= hi + 1e-9:
            return min(max(cand, lo), hi)
    return None


def ik_tool0(
    t: np.ndarray | Affine, q_ref: tuple[float, ...] = (0.0,) * 6
) -> list[tuple[float, ...]]:
    """All (up to 8) joint solutions putting ``tool0`` at ``t`` (DH base frame), wrapped near ``q_ref``."""
    T = _to_affine(t) if isinstance(t, np.ndarray) else t
    ref = tuple(map(float, q_ref))
    from studio.ur10.ik_kernel import solutions_dh

    out, n, _ = solutions_dh(T, ref)
    if n < 0:
        return ik_tool0_closed_form(T, ref)
    return list(map(tuple, out[:n].tolist()))


def ik_tool0_closed_form(
    t: np.ndarray | Affine, q_ref: tuple[float, ...] = (0.0,) * 6
) -> list[tuple[float, ...]]:
    """Our own scalar closed form of :func:`ik_tool0` (keeps ``q_ref``'s theta6 at the wrist
    singularity): the reference the library is checked against."""
    T = _to_affine(t) if isinstance(t, np.ndarray) else t
    r00, r01, r02, px, r10, r11, r12, py = T[:8]
    p5x, p5y = px - D6 * r02, py - D6 * r12
    rho = math.hypot(p5x, p5y)
    if rho < D4 + _EPS:
        return []
    base_angle = math.atan2(p5y, p5x) + math.pi / 2
    spread = math.acos(D4 / rho)
    solutions: list[tuple[float, ...]] = []
    for th1 in (base_angle + spread, base_angle - spread):
        s1, c1 = math.sin(th1), math.cos(th1)
        c5 = (px * s1 - py * c1 - D4) / D6
        if abs(c5) > 1.0 + 1e-9:
            continue
        c5 = max(-1.0, min(1.0, c5))
        for th5 in (math.acos(c5), -math.acos(c5)):
            s5 = math.sin(th5)
            if abs(s5) < 1e-9:  # wrist singularity: theta6 is free; keep the reference
                th6 = q_ref[5]
            else:
                th6 = math.atan2((-r01 * s1 + r11 * c1) / s5, (r00 * s1 - r10 * c1) / s5)
            t14 = _mul(_mul(_inv(_dh(th1, 0)), T), _inv(_mul(_dh(th5, 4), _dh(th6, 5))))
            x, y = t14[3], t14[7]
            r2 = x * x + y * y
            c3 = (r2 - A2 * A2 - A3 * A3) / (2 * A2 * A3)
            if abs(c3) > 1.0 + 1e-9:
                continue
            c3 = max(-1.0, min(1.0, c3))
            for th3 in (math.acos(c3), -math.acos(c3)):
                th2 = math.atan2(y, x) - math.atan2(A3 * math.sin(th3), A2 + A3 * math.cos(th3))
                t34 = _mul(_inv(_mul(_dh(th2, 1), _dh(th3, 2))), t14)
                th4 = math.atan2(t34[4], t34[0])
                sol = _within_limits((th1, th2, th3, th4, th5, th6), q_ref)
                if sol is not None:
                    solutions.append(sol)
    return solutions


def _within_limits(q: tuple[float, ...], q_ref: tuple[float, ...]) -> tuple[float, ...] | None:
    out = []
    for i, angle in enumerate(q):
        w = _wrap_near(angle, q_ref[i], LOWER[i], UPPER[i])
        if w is None:
            return None
        out.append(w)
    return tuple(out)


class UR10Kinematics:
    """FK and IK of the TCP in the world frame, for a UR-10 whose base_link sits at ``base``."""

    def __init__(self, base: Pose | None = None, tcp_offset: float = TCP_OFFSET) -> None:
        base = base or Pose((0.0, 0.0, 0.0))
        rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])
        self._world_dh = base.matrix() @ rz_pi
        self._dh_world = np.linalg.inv(self._world_dh)
        self.tcp_offset = tcp_offset
        self._tcp = np.eye(4)
        self._tcp[2, 3] = tcp_offset
        self._tcp_inv = np.linalg.inv(self._tcp)
        self._dh_world_a = _to_affine(self._dh_world)
        self._tcp_inv_a = _to_affine(self._tcp_inv)

    def to_base(self, tcp: Pose) -> Pose:
        """A world-frame TCP pose in the controller's base frame (the DH ``base``: ``base_link``
        turned 180 deg about z), as URScript's ``movel`` and RTDE's ``moveL`` take it."""
        return Pose.from_matrix(self._dh_world @ tcp.matrix())

    def from_base(self, tcp: Pose) -> Pose:
        """The inverse of :meth:`to_base`: a controller base-frame TCP pose in the world."""
        return Pose.from_matrix(self._world_dh @ tcp.matrix())

    def to_base_values(self, tcp: Pose) -> tuple[float, ...]:
        """x, y, z (m), rx, ry, rz (axis-angle rad) of a world TCP pose in the base frame:
        URScript's ``p[…]`` and RTDE's pose vectors."""
        base = self.to_base(tcp)
        return (*base.position, *rotvec(base.wxyz))

    def from_base_values(self, values: tuple[float, ...] | list[float]) -> Pose:
        """The world TCP pose of a base-frame pose vector (the inverse of :meth:`to_base_values`)."""
        return self.from_base(Pose(vec3(values[:3]), quat_from_rotvec(values[3:6])))

    @property
    def world_from_dh(self) -> np.ndarray:
        """The DH base frame in the world, 4x4."""
        return self._world_dh

    @property
    def dh_from_world(self) -> np.ndarray:
        """World -> the DH base frame (where the joint chain is computed), 4x4."""
        return self._dh_world

    def fk(self, q: tuple[float, ...] | list[float] | np.ndarray) -> Pose:
        """World TCP pose of joint vector ``q``."""
        return Pose.from_matrix(self.fk_matrix(q))

    def fk_matrix(self, q: tuple[float, ...] | list[float] | np.ndarray) -> np.ndarray:
        return self._world_dh @ fk_tool0(q) @ self._tcp

    def ik(self, target: Pose, q_ref: tuple[float, ...] | list[float] = (0.0,) * 6) -> IKResult:
        """The solution nearest ``q_ref`` (max joint move weighted by speed), or why none exists."""
        ref = tuple(map(float, q_ref))
        position, wxyz = tuple(map(float, target.position)), tuple(map(float, target.wxyz))
        from studio.ur10.ik_kernel import solutions_world  # numba: loaded at the first solve

        out, n, best, dist = solutions_world(self._dh_world_a, self.tcp_offset, position, wxyz, ref)
        if n < 0:  # the wrist singularity: our closed form keeps the current wrist turn
            t = _mul(_mul(self._dh_world_a, _pose_affine(position, wxyz)), self._tcp_inv_a)
            sols = ik_tool0_closed_form(t, ref)
            if sols:
                return IKResult(min(sols, key=lambda s: travel_time(s, ref)), tuple(sols))
            n = 0
        if n == 0:
            why = "out of reach" if dist > 1.35 else "no joint solution within the limits"
            return IKResult(None, (), f"pose {why} ({dist:.2f} m from the shoulder)")
        sols_t = tuple(map(tuple, out[:n].tolist()))
        return IKResult(sols_t[best], sols_t)


def travel_time(q: tuple[float, ...], q_ref: tuple[float, ...]) -> float:
    """Time of the slowest joint: the cost a smooth joint-space move actually pays."""
    return max(abs(a - b) / v for a, b, v in zip(q, q_ref, VELOCITY_LIMITS, strict=True))
