"""The UR-10 and its gripper as spheres: fitted once to the URDF collision meshes, stored in
``robots/ur10_collision_spheres.json``, and posed for a batch of joint vectors.

Each link's spheres are fitted to its URDF collision mesh (a capsule of spheres along the
mesh's main axis, radius the farthest vertex from that axis, so the model is
conservative); the gripper's are from its boxes. Self-collision pairs are set once, as
MoveIt's setup assistant does: every pair of non-adjacent links, less those that overlap
in the home pose or in nearly every random pose (the fitted shapes of neighbours overlap
by construction). :mod:`studio.motion.collision` checks these spheres against the cell.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any, cast

import numpy as np

from studio.paths import ROBOTS_DIR
from studio.pose import Pose
from studio.scene import Twin
from studio.ur10.kinematics import ALPHA, A, D
from studio.ur10.model import (
    ARM_JOINTS,
    FINGER_MAX,
    HOME_JOINTS,
    URDF_PATH,
    mesh_filename_handler,
)

SPHERES_PATH = ROBOTS_DIR / "ur10_collision_spheres.json"
#: Clearance every sphere keeps from every obstacle (metres), on top of the fitted shapes.
MARGIN = 0.01
#: How far the upper arm's spheres may dip into the mount surface: the fit's overshoot at the
#: shoulder housing (a sphere covers its cluster, and more).
MOUNT_GRAZE = 0.04
#: Joint-space step (rad, max over the joints) between configurations checked on a segment.
SEGMENT_STEP = 0.03
#: Links by index: 0 base, 1 shoulder ... 6 wrist 3 (each rigid with its DH frame), 7 gripper,
#: 8 the held object.
LINK_NAMES = (
    "base",
    "shoulder",
    "upper arm",
    "forearm",
    "wrist 1",
    "wrist 2",
    "wrist 3",
    "gripper",
    "held object",
)
_URDF_LINKS = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)
GRIPPER, HELD = 7, 8
#: Gripper spheres farther than this from the flange (tool0 z, metres) are the finger pads.
PADS_FROM = 0.06


@dataclass(frozen=True)
class Spheres:
    """Sphere centres in their link's frame, their radii and the link index of each."""

    centers: np.ndarray  # (S, 3)
    radii: np.ndarray  # (S,)
    links: np.ndarray  # (S,) int


# ----- the robot's spheres ----------------------------------------------------


COS_ALPHA = np.cos(ALPHA)
SIN_ALPHA = np.sin(ALPHA)
DH_A = np.asarray(A)
DH_D = np.asarray(D)


def dh_frames(q: np.ndarray) -> np.ndarray:
    """DH frames 0..6 in the DH base frame for a batch of configurations: (N, 7, 4, 4)."""
    n = q.shape[0]
    ct, st = np.cos(q), np.sin(q)
    m = np.zeros((n, 6, 4, 4))
    m[..., 0, 0], m[..., 0, 1], m[..., 0, 2], m[..., 0, 3] = (
        ct,
        -st * COS_ALPHA,
        st * SIN_ALPHA,
        DH_A * ct,
    )
    m[..., 1, 0], m[..., 1, 1], m[..., 1, 2], m[..., 1, 3] = (
        st,
        ct * COS_ALPHA,
        -ct * SIN_ALPHA,
        DH_A * st,
    )
    m[..., 2, 1], m[..., 2, 2], m[..., 2, 3], m[..., 3, 3] = SIN_ALPHA, COS_ALPHA, DH_D, 1.0
    frames = np.empty((n, 7, 4, 4))
    frames[:, 0] = np.eye(4)
    for i in range(6):
        frames[:, i + 1] = frames[:, i] @ m[:, i]
    return frames


def _cluster_spheres(
    points: np.ndarray, spacing: float = 0.045, k: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Spheres covering a point cloud: k-means clusters (seeded, so the fit is repeatable),
    one sphere on each cluster's centroid reaching its farthest point. Tighter than a capsule
    on a link whose joint housings stick out sideways."""
    extent = float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))
    k = min(len(points), k or int(math.ceil(extent / spacing)) + 4)
    rng = np.random.default_rng(0)
    centers = points[rng.choice(len(points), k, replace=False)]
    for _ in range(30):
        which = np.argmin(((points[:, None] - centers[None]) ** 2).sum(-1), axis=1)
        centers = np.array([points[which == j].mean(axis=0) if np.any(which == j) else centers[j]
                            for j in range(k)])  # fmt: skip
    which = np.argmin(((points[:, None] - centers[None]) ** 2).sum(-1), axis=1)
    keep = [j for j in range(k) if np.any(which == j)]
    radii = [float(np.linalg.norm(points[which == j] - centers[j], axis=1).max()) for j in keep]
    return centers[keep], np.array(radii)


def _collision_mesh_points(link: str) -> np.ndarray:
    """Points covering one URDF link's collision mesh, in that link's frame."""
    import trimesh

    root = ET.parse(URDF_PATH).getroot()
    node = root.find(f"link[@name='{link}']/collision")
    assert node is not None, f"{link} has no collision element"
    mesh_el = node.find("geometry/mesh")
    assert mesh_el is not None
    # force="mesh" makes trimesh.load return a Trimesh; its annotation says any Geometry
    mesh = cast(
        trimesh.Trimesh,
        trimesh.load(mesh_filename_handler(mesh_el.attrib["filename"]), force="mesh"),
    )
    # vertices and points all over the faces: a tube's vertices are only at its two ends
    samples, _ = trimesh.sample.sample_surface(mesh, 4000, seed=0)
    pts = np.vstack([np.asarray(mesh.vertices), np.asarray(samples)]).astype(float)
    origin = node.find("origin")
    if origin is not None:
        xyz = np.array([float(v) for v in origin.attrib.get("xyz", "0 0 0").split()])
        rpy = [float(v) for v in origin.attrib.get("rpy", "0 0 0").split()]
        assert max(abs(v) for v in rpy) < 1e-9, "rotated collision origins are not handled"
        pts = pts + xyz
    return pts


def _link_to_dh(link: str) -> np.ndarray:
    """Constant transform from a URDF link frame to its DH frame (both at q = 0)."""
    import yourdfpy

    urdf = yourdfpy.URDF.load(str(URDF_PATH), load_meshes=False, build_scene_graph=True)
    urdf.update_cfg({j: 0.0 for j in ARM_JOINTS} | {"finger_left_joint": 0.0})
    base_link_t = np.asarray(urdf.get_transform(link, "base_link"))
    rz_pi = np.diag([-1.0, -1.0, 1.0, 1.0])  # DH base = base_link turned 180 deg about z
    i = _URDF_LINKS.index(link)
    frame = dh_frames(np.zeros((1, 6)))[0, i]
    return np.asarray(np.linalg.inv(frame) @ rz_pi @ base_link_t)


def _gripper_spheres() -> tuple[np.ndarray, np.ndarray]:
    """The gripper (in tool0 = DH frame 6): mount, palm bar, and the open fingers."""
    centers, radii = [(0.0, 0.0, 0.0125)], [0.045]
    centers += [(0.0, y, 0.0425) for y in np.linspace(-0.05, 0.05, 5)]
    radii += [0.035] * 5
    for side in (-1.0, 1.0):
        y = side * (FINGER_MAX * 0.9 + 0.007)
        centers += [(0.0, y, z) for z in np.linspace(0.07, 0.12, 4)]
        radii += [0.017] * 4
    return np.array(centers), np.array(radii)


def fit_robot_spheres(coarse: bool = False) -> Spheres:
    """Every link's spheres in its DH frame, fitted to the URDF's collision meshes (seconds).

    ``coarse``: three per link, for self-collision (pairs of links multiply the cost).
    """
    centers, radii, links = [], [], []
    for i, link in enumerate(_URDF_LINKS):
        pts = _collision_mesh_points(link)
        to_dh = _link_to_dh(link)
        pts = pts @ to_dh[:3, :3].T + to_dh[:3, 3]
        c, r = _cluster_spheres(pts, k=3 if coarse else None)
        centers.append(c)
        radii.append(r)
        links.append(np.full(len(r), i))
    c, r = _gripper_spheres()
    if coarse:  # one sphere around the gripper's fine ones
        mid = (c.min(axis=0) + c.max(axis=0)) / 2
        c, r = mid[None], np.array([float((np.linalg.norm(c - mid, axis=1) + r).max())])
    centers.append(c)
    radii.append(r)
    links.append(np.full(len(r), GRIPPER))
    return Spheres(np.vstack(centers), np.concatenate(radii), np.concatenate(links))


def write_robot_spheres(path: Path = SPHERES_PATH) -> None:
    """Refit and store the spheres (run after the URDF or the gripper changes)."""
    data: dict[str, Any] = {"format": "teachin-collision-spheres/1"}
    for key, coarse in (("spheres", False), ("self_collision_spheres", True)):
        sph = fit_robot_spheres(coarse)
        data[key] = [
            {
                "link": int(k),
                "center": [round(float(v), 5) for v in c],
                "radius": round(float(r), 5),
            }
            for c, r, k in zip(sph.centers, sph.radii, sph.links, strict=True)
        ]
        if coarse:
            data["self_collision_pairs"] = [list(p) for p in fit_self_collision_pairs(sph)]
    path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


@lru_cache(maxsize=2)
def robot_spheres(coarse: bool = False) -> Spheres:
    """The stored fit (fitting takes seconds; tests check the file equals a fresh fit)."""
    key = "self_collision_spheres" if coarse else "spheres"
    data = json.loads(SPHERES_PATH.read_text(encoding="utf-8"))[key]
    return Spheres(
        np.array([s["center"] for s in data], dtype=float),
        np.array([s["radius"] for s in data], dtype=float),
        np.array([s["link"] for s in data], dtype=int),
    )


def held_spheres(
    obj: Twin, obj_in_tcp: Pose, step: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The held object's box filled with spheres, in the TCP frame; ``step``: at most this far
    apart (a snug fill, for a lift with little room: the spheres overshoot the box by ~0.37
    of it), else as few as its smallest side allows."""
    size = np.asarray(obj.size, dtype=float)
    s = float(np.clip(size.min(), 0.01, 0.05)) if step is None else step
    counts = np.maximum(1, np.ceil(size / s).astype(int))
    axes = [np.linspace(-h + h / n, h - h / n, n) for h, n in zip(size / 2, counts, strict=True)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    cell = size / counts
    radius = float(np.linalg.norm(cell) / 2)
    m = obj_in_tcp.matrix()
    return grid @ m[:3, :3].T + m[:3, 3], np.full(len(grid), radius)


@lru_cache(maxsize=1)
def self_collision_pairs() -> tuple[tuple[int, int], ...]:
    """The stored link pairs checked against each other (see :func:`fit_self_collision_pairs`)."""
    data = json.loads(SPHERES_PATH.read_text(encoding="utf-8"))["self_collision_pairs"]
    return tuple((int(a), int(b)) for a, b in data)


def fit_self_collision_pairs(sph: Spheres) -> tuple[tuple[int, int], ...]:
    """Link pairs checked against each other: non-adjacent, and not overlapping by construction."""
    rng = np.random.default_rng(0)
    qs = np.vstack([np.asarray(HOME_JOINTS), rng.uniform(-math.pi, math.pi, (400, 6))])
    world = sphere_centers(sph, dh_frames(qs))
    pairs = []
    for a in range(GRIPPER + 1):
        for b in range(a + 2, GRIPPER + 1):
            ia, ib = np.flatnonzero(sph.links == a), np.flatnonzero(sph.links == b)
            d = np.linalg.norm(world[:, ia, None, :] - world[:, None, ib, :], axis=-1)
            hit = np.any(d < sph.radii[ia, None] + sph.radii[None, ib], axis=(1, 2))
            if not hit[0] and hit[1:].mean() < 0.9:
                pairs.append((a, b))
    return tuple(pairs)


def sphere_centers(sph: Spheres, frames: np.ndarray) -> np.ndarray:
    """World (DH base) sphere centres for a batch of DH frames: (N, S, 3)."""
    f = frames[:, np.minimum(sph.links, 6), :3]  # (N, S, 3, 4); gripper/held ride on frame 6
    return (f[..., :3] * sph.centers[None, :, None, :]).sum(axis=-1) + f[..., 3]
