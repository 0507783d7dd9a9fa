"""The 3D work cell in the browser: table, twins, the UR-10 with its gripper, highlights, ghosts.

Everything is drawn from the :class:`~studio.scene.Scene` (any work cell works) and
moved from snapshots of the session (robot state, twin poses), never from the
simulation directly: the view knows nothing of pybullet. Updates are sent only
when something moved, so an idle studio sends nothing and a slow browser is not
flooded (viser keeps only the latest value per node).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Mapping
from functools import lru_cache
from pathlib import Path
from typing import TypedDict, cast

import numpy as np
import trimesh
import viser
from viser.extras import ViserUrdf

from studio.geometry import color_rgba, open_box_parts, open_cylinder_parts, shelving_parts
from studio.pose import Pose, vec3
from studio.robot import RobotState
from studio.scene import Scene, Twin, resolve_mesh
from studio.ui.pose_labels import label_positions
from studio.ui.robot_pose import RobotPoser

#: Moves smaller than this (metres / radians) are not sent to the browsers.
POSITION_EPS = 2e-4
JOINT_EPS = 5e-4
HIGHLIGHT_RGB = (1.0, 0.85, 0.1)


class NodeStyle(TypedDict):
    """The look several scene nodes share: keyword arguments of viser's ``add_*`` methods."""

    color: tuple[float, float, float]
    opacity: float
    cast_shadow: bool
    receive_shadow: bool


GHOST_RGB: dict[str, tuple[float, float, float]] = {
    "pregrasp": (0.2, 0.6, 1.0),
    "grasp": (1.0, 0.45, 0.1),
    "postgrasp": (0.6, 0.3, 0.9),
    "destination": (0.1, 0.75, 0.35),
}


def camera_start(scene: Scene) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Camera position and look-at: behind and above the person, looking at the table's middle.

    The person stands on the +x side of the table (``scene.person_position``), so
    the studio opens the way the person sees the cell: robot at the far side.
    """
    px, py, _ = scene.person_position
    centre = _table_centre(scene)
    away = np.array([px - centre[0], py - centre[1]])
    away = away / (np.linalg.norm(away) or 1.0)
    eye = (centre[0] + away[0] * 1.45, centre[1] + away[1] * 1.45, 1.05)
    # look a little to the right of the table's middle: the control panel covers the right side
    side = np.array([-away[1], away[0]]) * 0.3
    look = (float(centre[0] + side[0]), float(centre[1] + side[1]), 0.05)
    eye_shifted = (eye[0] + side[0], eye[1] + side[1], eye[2])
    return vec3(eye_shifted), look


def _table_centre(scene: Scene) -> tuple[float, float]:
    surfaces = [t for t in scene.twins if t.surface]
    if surfaces:
        biggest = max(surfaces, key=lambda t: t.size[0] * t.size[1])
        return biggest.position[0], biggest.position[1]
    return 0.55, 0.0


class CellView:
    """The scene nodes of the work cell and the methods that move them."""

    def __init__(self, server: viser.ViserServer, scene: Scene, urdf=None) -> None:
        self.server = server
        self.scene = scene
        self._setup_stage()
        self._twin_nodes = {t.id: self._add_twin(t) for t in scene.twins}
        self._twin_shown: dict[str, Pose] = {t.id: t.pose for t in scene.twins}
        self._robot = self._add_robot(urdf)
        self._poser = RobotPoser(self._robot)
        self._joints_shown: np.ndarray | None = None
        self._highlight: viser.BoxHandle | None = None
        self._highlighted: str | None = None
        self._ghosts: dict[str, viser.FrameHandle] = {}
        self._ghosts_shown: dict[str, Pose] = {}
        self._labels: dict[str, viser.LabelHandle] = {}

    # ----- building ---------------------------------------------------------
    def _setup_stage(self) -> None:
        scene_api = self.server.scene
        scene_api.set_up_direction("+z")
        # no environment map: software-rendered browsers draw the first frame seconds sooner
        scene_api.configure_environment_map(None)
        # no shadow maps either: they multiply the cost of every frame in a software renderer,
        # and while a frame renders the page handles no messages (replies would show late)
        scene_api.configure_default_lights(enabled=True, cast_shadow=False)
        scene_api.add_grid(
            "/floor", width=6.0, height=6.0, position=(0.5, 0.0, -0.75), cell_size=0.25
        )
        eye, look = camera_start(self.scene)
        self.server.initial_camera.position = eye
        self.server.initial_camera.look_at = look

    def _add_twin(self, t: Twin) -> viser.FrameHandle:
        """A frame at the twin's pose with its shape as children, so moving it is one update."""
        frame = self.server.scene.add_frame(
            f"/twins/{t.id}", show_axes=False, position=t.pose.position, wxyz=t.pose.wxyz
        )
        rgb = tuple(color_rgba(t.color)[:3])
        for i, (name, kwargs) in enumerate(twin_parts(t, self.scene.base_file_dir())):
            self._add_part(f"/twins/{t.id}/{name}{i}", name, rgb, kwargs)
        return frame

    def _add_part(self, path: str, kind: str, rgb: tuple, kwargs: dict) -> None:
        api = self.server.scene
        if kind == "box":
            api.add_box(path, color=rgb, **kwargs)
        elif kind == "cylinder":
            api.add_cylinder(path, color=rgb, **kwargs)
        elif kind == "sphere":
            api.add_icosphere(path, color=rgb, subdivisions=3, **kwargs)
        else:
            api.add_mesh_simple(path, color=rgb, **kwargs)

    def _add_robot(self, urdf) -> ViserUrdf:
        if urdf is None:
            from studio.ur10.model import load_yourdfpy

            urdf = load_yourdfpy()
        base = self.scene.robot_base
        self._robot_frame = self.server.scene.add_frame(
            "/robot", show_axes=False, position=base.position, wxyz=base.wxyz
        )
        return ViserUrdf(self.server, urdf, root_node_name="/robot")

    def set_visible(self, visible: bool) -> None:
        """Show or hide the whole cell (another studio mode draws its own)."""
        for node in (
            *self._twin_nodes.values(),
            self._robot_frame,
            *self._ghosts.values(),
            *self._labels.values(),
        ):
            node.visible = visible
        if self._highlight is not None:
            self._highlight.visible = visible

    # ----- updates ----------------------------------------------------------
    def show_robot(self, state: RobotState) -> bool:
        """Move the arm and fingers; returns whether anything was sent."""
        cfg = robot_cfg(state)
        if self._joints_shown is not None and np.max(np.abs(cfg - self._joints_shown)) < JOINT_EPS:
            return False
        self._poser.show(cfg)
        self._joints_shown = cfg
        return True

    def show_twins(self, poses: Mapping[str, Pose]) -> int:
        """Move the twins that moved; returns how many were sent."""
        sent = 0
        for tid, pose in poses.items():
            node = self._twin_nodes.get(tid)
            if node is None or not _moved(self._twin_shown.get(tid), pose):
                continue
            node.position, node.wxyz = pose.position, pose.wxyz
            self._twin_shown[tid] = pose
            sent += 1
        return sent

    def highlight(self, twin_id: str | None) -> None:
        """A translucent halo around the candidate under confirmation (None removes it)."""
        if twin_id == self._highlighted:
            return
        if self._highlight is not None:
            self._highlight.remove()
            self._highlight = None
        self._highlighted = twin_id
        if twin_id is None or not self.scene.has(twin_id):
            return
        size = np.asarray(self.scene.twin(twin_id).size) * 1.3 + 0.02
        self._highlight = self.server.scene.add_box(
            f"/twins/{twin_id}/highlight",
            color=HIGHLIGHT_RGB,
            dimensions=tuple(size),
            opacity=0.35,
            cast_shadow=False,
            receive_shadow=False,
        )

    @property
    def highlighted(self) -> str | None:
        return self._highlighted

    def show_taught(self, poses: Mapping[str, Pose]) -> None:
        """Ghost grippers at the taught poses: add new ones, move changed ones, drop forgotten ones."""
        for label in list(self._ghosts):
            if label not in poses:
                self._ghosts.pop(label).remove()
                self._ghosts_shown.pop(label, None)
                self._labels.pop(label).remove()
        moved = False
        for label, pose in poses.items():
            if label not in self._ghosts:
                self._ghosts[label] = self._add_ghost(label, pose)
                moved = True
            elif _moved(self._ghosts_shown.get(label), pose):
                self._ghosts[label].position, self._ghosts[label].wxyz = pose.position, pose.wxyz
                moved = True
            self._ghosts_shown[label] = pose
        if moved:
            self._place_labels(poses)

    def _place_labels(self, poses: Mapping[str, Pose]) -> None:
        """The labels in a column where ghosts stand together (studio.ui.pose_labels)."""
        for label, xyz in label_positions(poses).items():
            if label in self._labels:
                self._labels[label].position = xyz
            else:
                self._labels[label] = self.server.scene.add_label(
                    f"/taught_labels/{label}", label, position=xyz, font_screen_scale=0.7
                )

    @property
    def label_positions(self) -> dict[str, tuple[float, float, float]]:
        """Where each taught pose's label stands (world frame), as last sent."""
        return {k: tuple(h.position) for k, h in self._labels.items()}

    @property
    def ghost_labels(self) -> list[str]:
        return sorted(self._ghosts)

    def _add_ghost(self, label: str, pose: Pose) -> viser.FrameHandle:
        """A small see-through gripper (palm and two fingers closing along y, TCP at the tips)."""
        api, root = self.server.scene, f"/taught/{label}"
        rgb = GHOST_RGB.get(label, (0.7, 0.7, 0.7))
        frame = api.add_frame(
            root, axes_length=0.05, axes_radius=0.003, position=pose.position, wxyz=pose.wxyz
        )
        ghost: NodeStyle = {
            "color": rgb,
            "opacity": 0.45,
            "cast_shadow": False,
            "receive_shadow": False,
        }
        api.add_box(f"{root}/palm", dimensions=(0.03, 0.13, 0.02), position=(0, 0, -0.07), **ghost)
        for side in (-1, 1):
            api.add_box(
                f"{root}/finger{side}",
                dimensions=(0.02, 0.012, 0.06),
                position=(0, side * 0.05, -0.03),
                **ghost,
            )
        return frame


def robot_cfg(state: RobotState) -> np.ndarray:
    """ViserUrdf's configuration: the six arm joints, then ``finger_left_joint`` (half the opening)."""
    return np.array([*state.joints[:6], state.gripper_width / 2.0], dtype=float)


def _moved(shown: Pose | None, now: Pose) -> bool:
    if shown is None:
        return True
    dp, da = shown.distance(now)
    return dp > POSITION_EPS or da > JOINT_EPS


def twin_parts(t: Twin, base_dir: Path) -> list[tuple[str, dict]]:
    """The primitives that draw a twin, in its own frame: (kind, keyword arguments)."""
    if (t.container and t.shape == "box") or t.shelving:
        halves, offsets = shelving_parts(t) if t.shelving else open_box_parts(t.size, t.wall)
        return [
            ("box", {"dimensions": tuple(2 * h for h in half), "position": tuple(off)})
            for half, off in zip(halves, offsets, strict=True)
        ]
    if t.container and t.shape == "cylinder":  # an open pot: drawn as the simulation builds it
        halves, offsets, turns = open_cylinder_parts(t.size, t.wall)
        return [
            ("box", {"dimensions": tuple(2 * h for h in half), "position": tuple(off),
                     "wxyz": (q[3], q[0], q[1], q[2])})
            for half, off, q in zip(halves, offsets, turns, strict=True)
        ]  # fmt: skip
    if t.shape == "cylinder":
        return [("cylinder", {"radius": t.size[0] / 2, "height": t.size[2]})]
    if t.shape == "sphere":
        return [("sphere", {"radius": t.size[0] / 2})]
    if t.shape == "mesh" and t.mesh:
        mesh = twin_mesh(t, base_dir)
        if mesh is not None:
            return [
                (
                    "mesh",
                    {
                        "vertices": mesh.vertices.astype(np.float32),
                        "faces": mesh.faces.astype(np.uint32),
                    },
                )
            ]
    return [("box", {"dimensions": tuple(t.size)})]


def twin_mesh(t: Twin, base_dir: Path) -> trimesh.Trimesh | None:
    """A mesh twin's visual mesh in the twin frame; None (drawn as its box) when it cannot be read."""
    path = resolve_mesh(t.mesh or "", base_dir)
    if path is None:
        return None
    try:
        return _load_mesh(str(path), t.mesh_scale, tuple(t.mesh_rpy)).copy()
    except Exception:  # noqa: BLE001 - any unreadable mesh is drawn as its bounding box
        return None


@lru_cache(maxsize=32)
def _load_mesh(path: str, scale: float, rpy_deg: tuple[float, float, float]) -> trimesh.Trimesh:
    """Load once per process. URDF twins are centred on their bounding box, as in the simulation."""
    if path.lower().endswith(".urdf"):
        import yourdfpy

        quiet = logging.getLogger("yourdfpy.urdf")
        level, quiet.level = (
            quiet.level,
            logging.CRITICAL,
        )  # pybullet_data's URDFs say version "0.0"
        try:
            urdf = yourdfpy.URDF.load(
                path, build_collision_scene_graph=False, load_collision_meshes=False
            )
        finally:
            quiet.setLevel(level)
        mesh = urdf.scene.to_geometry()
        rx, ry, rz = (math.radians(v) for v in rpy_deg)
        rot = trimesh.transformations.euler_matrix(rx, ry, rz, axes="sxyz")
        mesh.apply_scale(scale)
        mesh.apply_transform(rot)
        mesh.apply_translation(-mesh.bounds.mean(axis=0))
        return mesh
    # force="mesh" makes trimesh.load return a Trimesh; its annotation says any Geometry
    mesh = cast(trimesh.Trimesh, trimesh.load(path, force="mesh"))
    mesh.apply_scale(scale)
    return mesh
