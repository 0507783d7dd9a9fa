"""The world model of a cell without perception: the scene file plus what the robot did.

Nothing measures where twins are, so they stay where the scene file put them
until the robot moves them: a grasped twin rides with the tool (its pose relative
to the TCP fixed at grasp time), a released one drops straight down onto what is
below it. The ideal kinematic arm uses it, and so will a real UR-10 over RTDE, so
a taught task runs on an arm that cannot see.

Geometry comes from :mod:`studio.geometry` (the same "in a container" test and
support heights as the simulator), so both back ends agree on where a thing rests.
Plain numpy and viser's transforms: no pybullet.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from studio.geometry import inside_container, inverse_matrix, support_height
from studio.grasp import TCP_TO_TIP, default_grasp
from studio.pose import Pose
from studio.scene import Scene, Twin

#: The object's bottom this close to a support's top counts as resting on it, metres.
REST_TOLERANCE = 0.005
#: An object's footprint may overlap a container's walls this much and still drop in, metres.
FIT_SLACK = 0.002
#: The TCP this close to a twin's default grasp point (plus a quarter of its size) is "on" it:
#: the session's GUIDE_NEAR rule for a guided grasp.
GRASP_NEAR = 0.04


class TrackedWorld:
    """Twin poses tracked from the scene and the robot's own grasps and releases.

    ``tcp`` is the arm's current TCP pose, read only when an attached twin's pose is
    asked for: the arm need not report every control step, and a twin's pose can
    never lag behind the tool. ``on_reset`` puts back whatever else the cell can
    (the kinematic arm goes home; a real arm cannot be teleported, so it passes none).
    """

    def __init__(
        self,
        scene: Scene,
        tcp: Callable[[], Pose],
        on_reset: Callable[[], None] | None = None,
    ) -> None:
        self.scene = scene
        self._tcp = tcp
        self._on_reset = on_reset
        self._poses: dict[str, Pose] = {}
        self._held: str | None = None
        self._grip = Pose((0.0, 0.0, 0.0))  # the held twin in the TCP frame
        self._grip_matrix = np.eye(4)
        self._restore()

    # ----- the WorldModel protocol -------------------------------------------
    def pose_of(self, twin_id: str) -> Pose:
        """Where the twin is now: carried with the tool while attached, else where it lies."""
        if twin_id == self._held:
            return self._tcp().compose(self._grip)
        return self._poses[twin_id]

    def resting_in(self, twin_id: str) -> str | None:
        """The container it is inside, else the surface or twin it sits on, else None."""
        obj = self.scene.twin(twin_id)
        pose = self.pose_of(twin_id)
        for t in self.scene.twins:
            if (
                t.container
                and t.id != twin_id
                and inside_container(obj, pose, t, self.pose_of(t.id))
            ):
                return t.id
        bottom = lowest_z(obj, pose)
        best: tuple[float, str] | None = None
        for t in self._others(twin_id):
            if t.container:  # on a container's rim is not in it, and on nothing else known
                continue
            top = support_height(t, self.pose_of(t.id), pose.position, bottom + REST_TOLERANCE)
            if top is not None and abs(bottom - top) <= REST_TOLERANCE:
                if best is None or top > best[0]:
                    best = (top, t.id)
        return best[1] if best else None

    def reset(self) -> None:
        """Every twin back where the scene file puts it, nothing attached; then the cell's hook."""
        self._restore()
        if self._on_reset is not None:
            self._on_reset()

    # ----- what the robot tells it ----------------------------------------
    @property
    def held(self) -> str | None:
        """The twin attached to the tool, if any."""
        return self._held

    def attach(self, twin_id: str, tcp: Pose) -> None:
        """The gripper closed on ``twin_id`` with the TCP at ``tcp``: from now on it rides along."""
        if self._held is not None and self._held != twin_id:
            self.release(tcp)
        self._grip = self.pose_of(twin_id).relative_to(tcp)
        self._grip_matrix = self._grip.matrix()
        self._held = twin_id

    def release(self, tcp: Pose) -> str | None:
        """Let go with the TCP at ``tcp``: the twin drops straight down, upright, yaw kept.

        It lands on the highest support under its centre (a container's floor when it
        fits between the walls, its rim when it does not; another twin's top; the
        table), or at z = 0 over nothing. Returns the twin released, if any.
        """
        twin_id = self._held
        if twin_id is None:
            return None
        carried = tcp.compose(self._grip).upright()
        self._held = None
        obj = self.scene.twin(twin_id)
        floor = self.support_below(obj, carried)
        x, y, _ = carried.position
        self._poses[twin_id] = Pose((x, y, floor + obj.size[2] / 2), carried.wxyz)
        return twin_id

    # ----- queries the arm and the gripper need ----------------------------
    def twin_at(self, tcp: Pose) -> str | None:
        """The graspable twin between the jaws at ``tcp``: its grasp point nearest and near enough.

        For grippers that cannot sense what they hold; the same rule as the
        session's guided grasp (GUIDE_NEAR plus a quarter of the twin's size).
        """
        best: tuple[float, str] | None = None
        for t in self.scene.graspable:
            grasp = self.pose_of(t.id).upright().compose(default_grasp(t).grasp)
            d = float(np.linalg.norm(np.subtract(tcp.position, grasp.position)))
            if d < GRASP_NEAR + max(t.size) / 4 and (best is None or d < best[0]):
                best = (d, t.id)
        return best[1] if best else None

    def clearance(self, tcp: Pose) -> float:
        """How far the held twin's bottom (or the fingertips, holding nothing) is above
        what is below it, with the TCP at ``tcp``; zero or less is contact.

        The guarded lowering stops where this reaches zero.
        """
        return self.clearance_matrix(tcp.matrix())

    def clearance_matrix(self, tcp: np.ndarray) -> float:
        """:meth:`clearance` for the TCP as a 4x4 world matrix: once per control step in a
        guarded lowering, so it stays in numpy (no pose objects)."""
        if self._held is not None:
            obj = self.scene.twin(self._held)
            m = tcp @ self._grip_matrix
            return _lowest_z(obj, m) - self._support_below(obj, m)
        tip = tcp[:3, :3] @ (0.0, 0.0, TCP_TO_TIP) + tcp[:3, 3]
        xy = (float(tip[0]), float(tip[1]))
        return float(tip[2]) - self.height_below(xy, float(tcp[2, 3]), exclude=None)

    def support_below(self, obj: Twin, pose: Pose) -> float:
        """The height ``obj`` at ``pose`` would come to rest at if it dropped straight down."""
        return self._support_below(obj, pose.matrix())

    def _support_below(self, obj: Twin, m: np.ndarray) -> float:
        x, y, z = (float(v) for v in m[:3, 3])
        best = 0.0
        for t in self._others(obj.id):
            tpose = self.pose_of(t.id)
            top = support_height(t, tpose, (x, y), z)
            if top is None:
                continue
            if t.container and not _fits_inside(obj, m, t, tpose):
                top = tpose.position[2] + t.size[2] / 2  # across the rim, not in
            if top <= z:  # supports above its centre are not "below" it
                best = max(best, top)
        return best

    def height_below(self, xy: Sequence[float], ceiling: float, exclude: str | None) -> float:
        """The highest support top under ``xy`` that is not above ``ceiling`` (0 over nothing)."""
        best = 0.0
        for t in self._others(exclude):
            top = support_height(t, self.pose_of(t.id), xy, ceiling)
            if top is not None and top <= ceiling:
                best = max(best, top)
        return best

    # ----- helpers -------------------------------------------------------------
    def _others(self, twin_id: str | None) -> list[Twin]:
        return [t for t in self.scene.twins if t.id != twin_id and t.id != self._held]

    def _restore(self) -> None:
        self._poses = {t.id: t.pose for t in self.scene.twins}
        self._held = None


def lowest_z(obj: Twin, pose: Pose) -> float:
    """The lowest point of the twin's bounding box at ``pose`` (tilted or not)."""
    return _lowest_z(obj, pose.matrix())


def _lowest_z(obj: Twin, m: np.ndarray) -> float:
    return float(m[2, 3] - np.abs(m[2, :3]) @ (np.asarray(obj.size, float) / 2))


def fits_inside(obj: Twin, pose: Pose, box: Twin, box_pose: Pose) -> bool:
    """Whether the object's footprint at ``pose`` lies within the container's walls."""
    return _fits_inside(obj, pose.matrix(), box, box_pose)


def _fits_inside(obj: Twin, m: np.ndarray, box: Twin, box_pose: Pose) -> bool:
    local = inverse_matrix(box_pose) @ m
    cx, cy = float(local[0, 3]), float(local[1, 3])
    if obj.shape in ("cylinder", "sphere"):
        r = obj.size[0] / 2
        corners = [(cx + r * math.cos(a), cy + r * math.sin(a)) for a in _RING]
    else:
        yaw = math.atan2(local[1, 0], local[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        hx, hy = obj.size[0] / 2, obj.size[1] / 2
        corners = [
            (cx + c * dx - s * dy, cy + s * dx + c * dy) for dx in (-hx, hx) for dy in (-hy, hy)
        ]
    if box.shape == "cylinder":
        inner = box.size[0] / 2 - box.wall + FIT_SLACK
        return all(math.hypot(x, y) <= inner for x, y in corners)
    ix, iy = box.size[0] / 2 - box.wall + FIT_SLACK, box.size[1] / 2 - box.wall + FIT_SLACK
    return all(abs(x) <= ix and abs(y) <= iy for x, y in corners)


_RING = tuple(2 * math.pi * k / 16 for k in range(16))
