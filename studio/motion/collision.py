"""The cell's collision model for planning and guiding: the UR-10 and its gripper as spheres,
the scene's twins as oriented boxes, the held object attached to the TCP (the spheres
themselves are fitted in :mod:`studio.motion.arm_spheres`).

Spheres, not meshes, because the planner asks thousands of times per motion and a batch
of configurations is a handful of numpy calls (every arm back end plans with it, a real
UR-10 too, so it never touches pybullet). Each link's spheres are fitted once to its
URDF collision mesh (a capsule of spheres along the mesh's main axis, radius the farthest
vertex from that axis, so the model is conservative); the gripper's are from its boxes.
Self-collision pairs are set once, as MoveIt's setup assistant does: every pair of
non-adjacent links, less those that overlap in the home pose or in nearly every random
pose (the fitted shapes of neighbours overlap by construction).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from studio.geometry import open_box_parts, shelving_parts
from studio.motion.arm_spheres import (
    COS_ALPHA,
    DH_A,
    DH_D,
    GRIPPER,
    HELD,
    MARGIN,
    MOUNT_GRAZE,
    PADS_FROM,
    SEGMENT_STEP,
    SIN_ALPHA,
    Spheres,
    dh_frames,
    held_spheres,
    robot_spheres,
    self_collision_pairs,
    sphere_centers,
)
from studio.pose import Pose
from studio.scene import Scene, Twin
from studio.ur10.kinematics import UR10Kinematics

if TYPE_CHECKING:  # the compiled check is imported at the first check (see CollisionModel)
    from studio.motion.collision_kernel import KernelData


@dataclass(frozen=True)
class Box:
    """An obstacle: an oriented box in the world frame, named for what the dialogue says."""

    name: str
    center: np.ndarray
    rotation: np.ndarray  # 3x3, box frame -> world
    half: np.ndarray
    #: the surface the robot stands on: the upper arm's fitted spheres graze it at the
    #: shoulder by construction (MOUNT_GRAZE is allowed there), and it reaches down to the floor
    mount: bool = False


# ----- obstacles ----------------------------------------------------------------


def twin_boxes(twin: Twin, pose: Pose) -> list[Box]:
    """A twin as boxes: a solid one, an open container's floor and four walls, or a rack's
    boards and side panels."""
    m = pose.matrix()
    rot, pos = m[:3, :3], m[:3, 3]
    if twin.shelving:
        halves, offsets = shelving_parts(twin)
    elif twin.container:
        halves, offsets = open_box_parts(twin.size, twin.wall)
    else:
        return [Box(twin.name, pos, rot, np.asarray(twin.size, dtype=float) / 2)]
    return [
        Box(twin.name, pos + rot @ np.asarray(o, dtype=float), rot, np.asarray(h, dtype=float))
        for h, o in zip(halves, offsets, strict=True)
    ]


def _as_mount(box: Box) -> Box:
    """The mount surface, reaching down 1 m: nothing the arm may pass through is under it."""
    top = box.center[2] + box.half[2]
    half = np.array([box.half[0], box.half[1], 0.5])
    return replace(box, center=np.array([*box.center[:2], top - 0.5]), half=half, mount=True)


def _is_mount(twin: Twin, pose: Pose, base: np.ndarray) -> bool:
    """Whether ``twin`` is the surface the robot's base stands on."""
    if not twin.surface:
        return False
    local = pose.matrix()[:3, :3].T @ (base - np.asarray(pose.position))
    top = pose.position[2] + twin.size[2] / 2
    inside = bool(np.all(np.abs(local[:2]) <= np.asarray(twin.size[:2]) / 2))
    return inside and abs(top - float(base[2])) < 0.02


# ----- the model ----------------------------------------------------------------


@lru_cache(maxsize=32)
def _sphere_groups(
    centers_b: bytes, links_b: bytes, radii_b: bytes
) -> tuple[tuple[np.ndarray, ...], np.ndarray, np.ndarray, np.ndarray]:
    """Groups of at most about six neighbouring spheres of one link (runs along the link's main
    axis), with each group's bounding ball: (members, ball centres, ball radii, links)."""
    centers = np.frombuffer(centers_b).reshape(-1, 3)
    links = np.frombuffer(links_b, dtype=np.int64)
    radii = np.frombuffer(radii_b)
    members: list[np.ndarray] = []
    for link in np.unique(links):
        idx = np.flatnonzero(links == link)
        k = max(1, int(math.ceil(len(idx) / 6)))
        if k == 1:
            members.append(idx)
            continue
        pts = centers[idx]
        _, _, vt = np.linalg.svd(pts - pts.mean(axis=0), full_matrices=False)
        order = idx[np.argsort((pts - pts.mean(axis=0)) @ vt[0])]
        members += list(np.array_split(order, k))
    g_centers = np.array([centers[m].mean(axis=0) for m in members])
    g_radii = np.array(
        [float((np.linalg.norm(centers[m] - c, axis=1) + radii[m]).max())
         for m, c in zip(members, g_centers, strict=True)]
    )  # fmt: skip
    g_links = np.array([int(links[m[0]]) for m in members])
    return tuple(members), g_centers, g_radii, g_links


class CollisionModel:
    """Whether arm configurations are free of the cell's obstacles and of the arm itself."""

    def __init__(
        self,
        kin: UR10Kinematics,
        obstacles: Sequence[Box],
        held: tuple[np.ndarray, np.ndarray] | None = None,
        margin: float = MARGIN,
        pads_touch: bool = False,
    ) -> None:
        self.kin = kin
        self.obstacles = list(obstacles)
        self.margin = margin
        fine, coarse = robot_spheres(), robot_spheres(coarse=True)
        parts = [fine, coarse]
        if held is not None:
            # the held object's spheres: TCP frame -> tool0 (DH frame 6)
            c = held[0] + np.array([0.0, 0.0, kin.tcp_offset])
            parts.append(Spheres(c, held[1], np.full(len(c), HELD)))
        self.spheres = Spheres(
            np.vstack([p.centers for p in parts]),
            np.concatenate([p.radii for p in parts]),
            np.concatenate([p.links for p in parts]),
        )
        nf, nc = len(fine.radii), len(coarse.radii)
        links, radii = self.spheres.links, self.spheres.radii
        # against the world: the fine spheres beyond the shoulder (the base never moves, the
        # shoulder only turns in place over it) and the held object
        pads = (links == GRIPPER) & (self.spheres.centers[:, 2] > PADS_FROM)
        self._moving = np.array(
            [
                i
                for i in range(len(radii))
                if (i < nf and links[i] > 1 and not (pads_touch and pads[i])) or i >= nf + nc
            ]
        )
        self._init_boxes(kin, links[self._moving], radii[self._moving])
        # against itself: the coarse spheres of the link pairs set once, and the held object
        own = np.array([i for i in range(len(radii)) if i >= nf])
        pairs = list(self_collision_pairs()) + ([(a, HELD) for a in range(6)] if held else [])
        ia, ib = [], []
        for a, b in pairs:
            for i in own[links[own] == a]:
                for j in own[links[own] == b]:
                    ia.append(i)
                    ib.append(j)
        self._ia, self._ib = np.array(ia, dtype=int), np.array(ib, dtype=int)
        self._pair_reach = (radii[self._ia] + radii[self._ib]) ** 2
        self._kernel: KernelData | None = None

    def _init_boxes(self, kin: UR10Kinematics, links: np.ndarray, radii: np.ndarray) -> None:
        """Every box as a DH-base -> box-frame affine, stacked, with the clearance each keeps."""
        to_dh = kin.dh_from_world
        self._names = [b.name for b in self.obstacles]
        rows = []
        for box in self.obstacles:
            rot = to_dh[:3, :3] @ box.rotation
            pos = to_dh[:3, :3] @ box.center + to_dh[:3, 3]
            rows.append(np.hstack([rot.T, (-rot.T @ pos)[:, None]]))
        self._to_boxes = np.vstack(rows).T.copy() if rows else np.zeros((4, 0))  # (4, 3B)
        self._half = np.array([b.half for b in self.obstacles]).reshape(-1, 3)
        # the clearance each sphere-box pair keeps: the margin, less at the shoulder's mount
        allow = np.full((len(links), len(self.obstacles)), self.margin)
        for j, box in enumerate(self.obstacles):
            if box.mount:
                allow[links <= 2, j] = -MOUNT_GRAZE
        self._offset = radii[:, None] + allow  # distance from a box's surface a centre keeps
        self._box_rot = np.array([r[:, :3] for r in rows]).reshape(-1, 3, 3)  # DH -> box axes
        self._box_pos = np.array(
            [to_dh[:3, :3] @ b.center + to_dh[:3, 3] for b in self.obstacles]
        ).reshape(-1, 3)
        self._init_groups(links, radii, allow)

    def _init_groups(self, links: np.ndarray, radii: np.ndarray, allow: np.ndarray) -> None:
        """A broad phase: groups of nearby spheres of one link, each inside one bounding ball;
        a box is checked sphere by sphere only against the groups whose ball comes near it.
        The partition depends on the arm's spheres only, so it is made once per sphere set
        (every Confirm hover builds a model: it cost 1.6 ms of each)."""
        centers = np.ascontiguousarray(self.spheres.centers[self._moving])
        members, g_centers, g_radii, g_links = _sphere_groups(
            centers.tobytes(), links.astype(np.int64).tobytes(), radii.tobytes()
        )
        self._groups = Spheres(g_centers, g_radii, g_links)
        self._group_members = list(members)
        offset = [g_radii[i] + allow[m].max(axis=0) for i, m in enumerate(members)]
        self._group_offset = np.array(offset).reshape(len(members), -1)  # (G, B)

    def _compiled(self) -> KernelData:
        """The arrays the compiled check reads (see :mod:`studio.motion.collision_kernel`),
        made at the first check: importing numba and loading the cached kernel take about a
        second, which the commands that never check a motion should not pay."""
        if self._kernel is None:
            self._kernel = self._kernel_data()
        return self._kernel

    def _kernel_data(self) -> KernelData:
        from studio.motion.collision_kernel import KernelData

        sph, groups = self.spheres, self._groups
        n_boxes = len(self.obstacles)
        return KernelData.pack(
            dh=np.vstack([COS_ALPHA, SIN_ALPHA, DH_A, DH_D]),
            centers=sph.centers,
            frame=np.minimum(sph.links, 6),
            moving=self._moving,
            offset=self._offset.reshape(len(self._moving), n_boxes),
            box_rot=self._box_rot,
            box_pos=self._box_pos,
            half=self._half,
            group_centers=groups.centers,
            group_frame=np.minimum(groups.links, 6),
            group_offset=self._group_offset.reshape(len(groups.radii), n_boxes),
            group_members=self._group_members,
            pair_a=self._ia,
            pair_b=self._ib,
            pair_reach=self._pair_reach,
            **self._link_balls(),
        )

    def _link_balls(self) -> dict[str, np.ndarray]:
        """The broad phase's first level: one ball per link around its groups' balls (the
        groups are in link order), and each box's axis-aligned bounds in the DH base frame."""
        groups, n_boxes = self._groups, len(self.obstacles)
        g_offset = self._group_offset.reshape(len(groups.radii), n_boxes)
        links = list(dict.fromkeys(int(v) for v in groups.links))
        centers, offsets, starts = [], [], [0]
        for link in links:
            idx = np.flatnonzero(groups.links == link)
            assert idx[-1] - idx[0] == len(idx) - 1, "groups are in link order"
            c = groups.centers[idx].mean(axis=0)
            reach = np.linalg.norm(groups.centers[idx] - c, axis=1)[:, None] + g_offset[idx]
            centers.append(c)
            offsets.append(reach.max(axis=0) if len(idx) else np.zeros(n_boxes))
            starts.append(int(idx[-1]) + 1)
        extent = np.abs(self._box_rot.transpose(0, 2, 1)) @ self._half[:, :, None]
        return {
            "link_centers": np.array(centers).reshape(-1, 3),
            "link_frame": np.minimum(np.array(links, dtype=int), 6),
            "link_offset": np.array(offsets).reshape(len(links), n_boxes),
            "link_start": np.array(starts),
            "box_lo": self._box_pos - extent[..., 0],
            "box_hi": self._box_pos + extent[..., 0],
        }

    @staticmethod
    def of_cell(
        kin: UR10Kinematics,
        scene: Scene,
        poses: Iterable[tuple[Twin, Pose]],
        held: tuple[Twin, Pose] | None = None,
        margin: float = MARGIN,
        pads_touch: bool = False,
    ) -> CollisionModel:
        """The model for the twins at ``poses``; ``held`` is (twin, its pose in the TCP frame).

        ``pads_touch``: the finger pads are not checked against the world (guiding: they may
        rest on the table beside a flat object, as a grasp puts them)."""
        base = kin.world_from_dh[:3, 3]
        boxes = [
            _as_mount(b) if _is_mount(twin, pose, base) else b
            for twin, pose in poses
            for b in twin_boxes(twin, pose)
        ]
        attached = held_spheres(*held) if held is not None else None
        return CollisionModel(kin, boxes, attached, margin, pads_touch)

    def hits(self, q: Sequence[float] | np.ndarray) -> str | None:
        """What configuration ``q`` collides with (a twin's name, or "itself"), else None."""
        qs = np.asarray(q, dtype=float).reshape(1, 6)
        world = sphere_centers(self.spheres, dh_frames(qs))[0]
        d = self._obstacle_distance(world[None])[0]
        if d.size and d.min() < 0.0:
            return self._names[int(np.unravel_index(np.argmin(d), d.shape)[1])]
        if not self._self_free(world[None])[0]:
            return "itself"
        return None

    def free(self, qs: np.ndarray) -> np.ndarray:
        """For a batch of configurations (N, 6): which are collision-free (compiled)."""
        from studio.motion.collision_kernel import batch_free

        return batch_free(self._compiled(), np.asarray(qs, dtype=float).reshape(-1, 6))

    def _box_distance(self, centers: np.ndarray, offset: np.ndarray) -> np.ndarray:
        """Distance of each centre (N, G, 3) from each box's surface, less ``offset`` (G, B)."""
        n, g = centers.shape[:2]
        m = self._to_boxes
        local = (np.einsum("nsj,jk->nsk", centers, m[:3]) + m[3]).reshape(n, g, -1, 3)
        outside = np.maximum(np.abs(local) - self._half, 0.0)
        return np.sqrt((outside * outside).sum(axis=-1)) - offset

    def state_free(self, q: Sequence[float] | np.ndarray) -> bool:
        """Whether one configuration is collision-free (the planner's per-state question)."""
        from studio.motion.collision_kernel import state_free

        return state_free(self._compiled(), np.asarray(q, dtype=np.float64))

    def segment_free(
        self, q0: Sequence[float] | np.ndarray, q1: Sequence[float] | np.ndarray
    ) -> bool:
        """The straight joint-space segment from ``q0`` to ``q1``, checked every SEGMENT_STEP
        (coarse to fine, stopping at the first sample that collides)."""
        return self.path_free(np.vstack([np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)]))

    def path_free(self, path: Sequence[Sequence[float]] | np.ndarray) -> bool:
        """Whether a joint path (straight segments) touches nothing, every SEGMENT_STEP."""
        from studio.motion.collision_kernel import path_free

        qs = np.asarray(path, dtype=float).reshape(-1, 6)
        return path_free(self._compiled(), qs, SEGMENT_STEP)

    def path_hits(self, path: Sequence[Sequence[float]]) -> str | None:
        """The first obstacle a joint path (straight segments) touches, else None: the samples
        checked in one compiled batch, the first that collides named."""
        for q0, q1 in zip(path[:-1], path[1:], strict=True):
            a, b = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
            n = max(1, int(math.ceil(float(np.max(np.abs(b - a))) / SEGMENT_STEP)))
            samples = a + np.outer(np.linspace(0.0, 1.0, n + 1), b - a)
            blocked = np.flatnonzero(~self.free(samples))
            if len(blocked):
                return self.hits(samples[blocked[0]])
        return None

    def _obstacle_distance(self, world: np.ndarray) -> np.ndarray:
        """Each moving sphere's distance from each box beyond its allowed clearance: (N, S, B),
        negative where they collide."""
        return self._box_distance(world[:, self._moving], self._offset)

    def _self_free(self, world: np.ndarray) -> np.ndarray:
        d = world[:, self._ia] - world[:, self._ib]
        return np.all((d * d).sum(axis=-1) >= self._pair_reach, axis=1)
