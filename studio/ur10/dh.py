"""The UR-10's Denavit-Hartenberg parameters, joint limits and the scalar affine helpers that
both the kinematics and the compiled IK (:mod:`studio.ur10.ik_kernel`) use: their own module,
so that the kinematics can load the compiled kernel lazily without an import cycle."""

from __future__ import annotations

import math

D1, A2, A3, D4, D5, D6 = 0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922
ALPHA = (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0)
A = (0.0, A2, A3, 0.0, 0.0, 0.0)
D = (D1, 0.0, 0.0, D4, D5, D6)
LOWER = (-2 * math.pi, -2 * math.pi, -math.pi, -2 * math.pi, -2 * math.pi, -2 * math.pi)
UPPER = (2 * math.pi, 2 * math.pi, math.pi, 2 * math.pi, 2 * math.pi, 2 * math.pi)
VELOCITY_LIMITS = (2.16, 2.16, 3.15, 3.2, 3.2, 3.2)
_TWO_PI = 2 * math.pi
_EPS = 1e-10
#: |sin(theta5)| below this is the wrist singularity (theta4 + theta6 free).
_SINGULAR = 1e-6

# Affine transforms as flat row-major 3x4 tuples (r00 r01 r02 tx r10 ... tz): the
# closed form touches a few dozen numbers, and tuples of floats are the cheapest
# container CPython has for that.
Affine = tuple[float, ...]


def _mul(a: Affine, b: Affine) -> Affine:
    a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11 = a
    b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11 = b
    return (
        a0 * b0 + a1 * b4 + a2 * b8, a0 * b1 + a1 * b5 + a2 * b9, a0 * b2 + a1 * b6 + a2 * b10,
        a0 * b3 + a1 * b7 + a2 * b11 + a3,
        a4 * b0 + a5 * b4 + a6 * b8, a4 * b1 + a5 * b5 + a6 * b9, a4 * b2 + a5 * b6 + a6 * b10,
        a4 * b3 + a5 * b7 + a6 * b11 + a7,
        a8 * b0 + a9 * b4 + a10 * b8, a8 * b1 + a9 * b5 + a10 * b9, a8 * b2 + a9 * b6 + a10 * b10,
        a8 * b3 + a9 * b7 + a10 * b11 + a11,
    )  # fmt: skip


def _pose_affine(position: tuple[float, ...], wxyz: tuple[float, ...]) -> Affine:
    """Quaternion to rotation matrix in scalars (compiled too, in :func:`studio.ur10.ik_kernel.solutions_world`).

    Deliberately not ``viser.transforms``: its SE3 round trip costs ~25 us, more than the
    whole IK budget; everywhere off this hot path we use viser.
    """
    w, x, y, z = wxyz
    px, py, pz = position
    return (
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y), px,
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x), py,
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y), pz,
    )  # fmt: skip
