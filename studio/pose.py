"""Rigid poses as the studio passes them around: a position and a wxyz quaternion.

Every layer speaks :class:`Pose` (task files, the dialogue, the robot interface,
MQTT payloads), so the JSON form ``{"position": [x, y, z], "wxyz": [w, x, y, z]}``
is defined once here, and so is the rotation maths every layer below the UI shares:
quaternion products, matrices and rotation vectors come from ``transforms3d`` (numpy
only, the library ROS 2's ``tf_transformations`` wraps), not from ``viser.transforms``,
whose import loads viser's whole web server (about 0.55 s) into every command.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np
import transforms3d.quaternions as tq

from studio.jsonio import MAX_MAGNITUDE, finite_number

Vec3 = tuple[float, float, float]
Wxyz = tuple[float, float, float, float]


def vec3(values: Iterable[Any]) -> Vec3:
    """Three floats from any three numbers (a list, a tuple, a numpy array)."""
    x, y, z = (float(v) for v in values)
    return x, y, z


def quat4(values: Iterable[Any]) -> Wxyz:
    """A ``wxyz`` quaternion as four floats."""
    w, x, y, z = (float(v) for v in values)
    return w, x, y, z


#: The gripper pointing straight down (TCP z axis along world -z), jaws along world y.
DOWN_WXYZ = (0.0, 1.0, 0.0, 0.0)


def canonical(q: Any) -> Wxyz:
    """A unit quaternion with w >= 0: one sign for each rotation, so equal poses compare equal."""
    arr = np.asarray(q, dtype=float)
    arr = arr / np.linalg.norm(arr)
    return quat4(-arr if arr[0] < 0 else arr)


def quat_multiply(a: Any, b: Any) -> Wxyz:
    """The rotation ``a`` then, in its frame, ``b`` (``a @ b``)."""
    return canonical(tq.qmult(np.asarray(a, float), np.asarray(b, float)))


def quat_from_matrix(rotation: Any) -> Wxyz:
    return canonical(tq.mat2quat(np.asarray(rotation, dtype=float)))


def rotation_matrix(wxyz: Any) -> np.ndarray:
    return np.asarray(tq.quat2mat(np.asarray(wxyz, dtype=float)), dtype=float)


def quat_about_axis(axis: Any, angle: float) -> Wxyz:
    return canonical(tq.axangle2quat(np.asarray(axis, dtype=float), float(angle)))


def quat_from_rotvec(rotvec: Any) -> Wxyz:
    """A rotation vector (axis times angle, radians: UR's rx, ry, rz) as a quaternion."""
    v = np.asarray(rotvec, dtype=float)
    angle = float(np.linalg.norm(v))
    return (1.0, 0.0, 0.0, 0.0) if angle < 1e-12 else quat_about_axis(v / angle, angle)


def rotvec(wxyz: Any) -> Vec3:
    """The rotation vector of a quaternion (axis times angle, angle in [0, pi])."""
    axis, angle = tq.quat2axangle(np.asarray(canonical(wxyz), dtype=float))
    return vec3(np.asarray(axis, float) * float(angle))


def yaw_of(wxyz: Any) -> float:
    """The heading about z (radians) of the rotation's x axis."""
    w, x, y, z = canonical(wxyz)
    return float(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))


def rotation_angle(a: Any, b: Any) -> float:
    """The angle (radians) of the rotation taking ``a`` to ``b``."""
    rel = tq.qmult(tq.qconjugate(np.asarray(a, float)), np.asarray(b, float))
    return 2.0 * float(np.arctan2(np.linalg.norm(rel[1:]), abs(rel[0])))


@dataclass(frozen=True)
class Pose:
    """A rigid transform: ``position`` in metres, orientation as a unit ``wxyz`` quaternion."""

    position: Vec3
    wxyz: Wxyz = (1.0, 0.0, 0.0, 0.0)

    @staticmethod
    def from_matrix(matrix: np.ndarray) -> Pose:
        m = np.asarray(matrix, dtype=float)
        return Pose(vec3(m[:3, 3]), quat_from_matrix(m[:3, :3]))

    @staticmethod
    def from_xyz_yaw(position: Any, yaw_rad: float = 0.0) -> Pose:
        return Pose(vec3(position), quat_about_axis((0.0, 0.0, 1.0), float(yaw_rad)))

    def rotation(self) -> np.ndarray:
        """The 3 x 3 rotation matrix."""
        return rotation_matrix(self.wxyz)

    def matrix(self) -> np.ndarray:
        m = np.eye(4)
        m[:3, :3] = self.rotation()
        m[:3, 3] = self.position
        return m

    def apply(self, point: Any) -> Vec3:
        """A point given in this frame, in the frame this pose is expressed in."""
        return vec3(self.rotation() @ np.asarray(point, float) + np.asarray(self.position))

    def compose(self, other: Pose) -> Pose:
        """``self @ other``: ``other`` expressed in the frame ``self``."""
        return Pose(self.apply(other.position), quat_multiply(self.wxyz, other.wxyz))

    def inverse(self) -> Pose:
        inv = tq.qconjugate(np.asarray(self.wxyz, float))
        return Pose(vec3(-(rotation_matrix(inv) @ np.asarray(self.position))), canonical(inv))

    def relative_to(self, frame: Pose) -> Pose:
        """This pose expressed in ``frame`` (so that it can follow the frame when it moves)."""
        return frame.inverse().compose(self)

    def upright(self) -> Pose:
        """The same position, turned only about z: an object's frame for grasp poses, which
        must stay z up even when physics tilted the object a little."""
        return Pose.from_xyz_yaw(self.position, yaw_of(self.wxyz))

    def translated(self, dx: float = 0.0, dy: float = 0.0, dz: float = 0.0) -> Pose:
        p = np.asarray(self.position) + (dx, dy, dz)
        return Pose(vec3(p), self.wxyz)

    def distance(self, other: Pose) -> tuple[float, float]:
        """Position error in metres and rotation error in radians."""
        dp = float(np.linalg.norm(np.subtract(self.position, other.position)))
        return dp, rotation_angle(self.wxyz, other.wxyz)

    def to_json(self) -> dict[str, list[float]]:
        return {
            "position": [round(v, 6) for v in self.position],
            "wxyz": [round(v, 6) for v in self.wxyz],
        }

    @staticmethod
    def from_json(data: Any) -> Pose:
        """Read ``{"position": [...], "wxyz": [...]}``; raises ``ValueError`` with a reason."""
        if not isinstance(data, dict):
            raise ValueError("a pose must be an object with 'position' and 'wxyz'")
        pos = data.get("position")
        wxyz = data.get("wxyz", [1.0, 0.0, 0.0, 0.0])
        if not is_vector(pos, 3):
            raise ValueError("'position' must be three numbers [x, y, z] in metres")
        if not is_vector(wxyz, 4):
            raise ValueError("'wxyz' must be four numbers [w, x, y, z]")
        q = np.asarray(wxyz, float)
        norm = float(np.linalg.norm(q))
        if not np.isfinite(norm) or norm < 1e-9:
            raise ValueError("'wxyz' must be a non-zero quaternion")
        return Pose(vec3(pos or ()), canonical(q / norm))


def is_number(value: Any) -> bool:
    """A finite int or float within the input bound (``studio.jsonio.MAX_MAGNITUDE``).

    A bool is not a number here; neither is a 400-digit int, which passes ``isinstance``
    but overflows the first float it meets."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    if isinstance(value, int):
        return abs(value) <= MAX_MAGNITUDE
    return finite_number(value)


def is_vector(value: Any, n: int) -> bool:
    """A list or tuple of ``n`` finite numbers, as JSON inputs must give positions and rays."""
    return isinstance(value, (list, tuple)) and len(value) == n and all(is_number(v) for v in value)
