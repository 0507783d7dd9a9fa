"""The collision check compiled (numba): the UR-10's forward kinematics, its spheres against
the obstacles' boxes and against each other, one configuration at a time with an early exit.

Why compiled: the planner asks about one state at a time (OMPL's validity callback) and
about short edges, where numpy pays its per-operation overhead (microseconds on arrays of a
few hundred numbers) twenty times over; compiled, a state costs about a microsecond, and an
edge stops at its first colliding sample. The arrays come from
:class:`studio.motion.collision.CollisionModel`, which keeps a numpy formulation of the
same test for naming what a configuration hits (and a test keeps the two equal).
Compiled once and cached on disk (``cache=True``): later processes load it in a blink.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit


@dataclass(frozen=True)
class KernelData:
    """Everything the compiled check reads, packed in one float64 and one int64 array: numba
    checks the type of every argument on every call (about 0.4 us each), and a state costs
    about a microsecond, so the check takes two arrays rather than sixteen.

    Spheres are in their link's DH frame (link 7 and 8 ride on frame 6); boxes in the DH
    base frame. ``offset[m, b]``: the distance moving sphere ``m`` keeps from box ``b``'s
    surface (its radius plus the clearance, negative where it may graze).
    """

    floats: np.ndarray
    ints: np.ndarray

    @staticmethod
    def pack(
        dh: np.ndarray,  # (4, 6): cos alpha, sin alpha, a, d
        centers: np.ndarray,  # (S, 3)
        frame: np.ndarray,  # (S,) DH frame each sphere rides on
        moving: np.ndarray,  # (M,) sphere index of each sphere checked against the boxes
        offset: np.ndarray,  # (M, B)
        box_rot: np.ndarray,  # (B, 3, 3) DH base -> box axes
        box_pos: np.ndarray,  # (B, 3)
        half: np.ndarray,  # (B, 3)
        group_centers: np.ndarray,  # (G, 3) balls around neighbouring moving spheres
        group_frame: np.ndarray,  # (G,)
        group_offset: np.ndarray,  # (G, B)
        group_members: list[np.ndarray],  # positions in ``moving`` of each group's spheres
        pair_a: np.ndarray,  # (P,) sphere indices of the self-collision pairs
        pair_b: np.ndarray,  # (P,)
        pair_reach: np.ndarray,  # (P,) squared sum of the two radii
        link_centers: np.ndarray,  # (L, 3) one ball per link around its groups' balls
        link_frame: np.ndarray,  # (L,)
        link_offset: np.ndarray,  # (L, B)
        link_start: np.ndarray,  # (L + 1,) the groups of link l: link_start[l]:link_start[l+1]
        box_lo: np.ndarray,  # (B, 3) each box's axis-aligned bounds in the DH base frame
        box_hi: np.ndarray,  # (B, 3)
    ) -> KernelData:
        own = np.unique(np.concatenate([pair_a, pair_b])) if len(pair_a) else np.zeros(0)
        sizes = [len(centers), len(moving), len(half), len(group_centers), len(pair_a)]
        sizes += [len(link_centers), len(own)]
        start = np.cumsum([0] + [len(m) for m in group_members])
        members = np.concatenate(group_members) if group_members else np.zeros(0)
        ints = [sizes, frame, moving, group_frame, start, members, pair_a, pair_b]
        ints += [link_frame, link_start, own]
        floats = [dh, centers, offset, box_rot, box_pos, half, group_centers, group_offset]
        floats += [pair_reach, link_centers, link_offset, box_lo, box_hi]
        return KernelData(
            np.concatenate([np.ravel(np.asarray(a, dtype=np.float64)) for a in floats]),
            np.concatenate([np.ravel(np.asarray(a, dtype=np.int64)) for a in ints]),
        )


@njit(cache=True)
def _unpack(fl: np.ndarray, it: np.ndarray) -> tuple[np.ndarray, ...]:  # pragma: no cover
    """The views :meth:`KernelData.pack` laid out, in its order."""
    s, m, b, g, p, n_links, n_own = it[0], it[1], it[2], it[3], it[4], it[5], it[6]
    i = 7
    frame = it[i : i + s]
    i += s
    moving = it[i : i + m]
    i += m
    group_frame = it[i : i + g]
    i += g
    group_start = it[i : i + g + 1]
    i += g + 1
    group_members = it[i : i + m]
    i += m
    pair_a = it[i : i + p]
    i += p
    pair_b = it[i : i + p]
    i += p
    link_frame = it[i : i + n_links]
    i += n_links
    link_start = it[i : i + n_links + 1]
    i += n_links + 1
    own = it[i : i + n_own]
    j = 0
    dh = fl[j : j + 24].reshape(4, 6)
    j += 24
    centers = fl[j : j + 3 * s].reshape(s, 3)
    j += 3 * s
    offset = fl[j : j + m * b].reshape(m, b)
    j += m * b
    box_rot = fl[j : j + 9 * b].reshape(b, 3, 3)
    j += 9 * b
    box_pos = fl[j : j + 3 * b].reshape(b, 3)
    j += 3 * b
    half = fl[j : j + 3 * b].reshape(b, 3)
    j += 3 * b
    group_centers = fl[j : j + 3 * g].reshape(g, 3)
    j += 3 * g
    group_offset = fl[j : j + g * b].reshape(g, b)
    j += g * b
    pair_reach = fl[j : j + p]
    j += p
    link_centers = fl[j : j + 3 * n_links].reshape(n_links, 3)
    j += 3 * n_links
    link_offset = fl[j : j + n_links * b].reshape(n_links, b)
    j += n_links * b
    box_lo = fl[j : j + 3 * b].reshape(b, 3)
    j += 3 * b
    box_hi = fl[j : j + 3 * b].reshape(b, 3)
    return (
        dh, centers, frame, moving, offset, box_rot, box_pos, half, group_centers,
        group_frame, group_offset, group_start, group_members, pair_a, pair_b, pair_reach,
        link_centers, link_frame, link_offset, link_start, own, box_lo, box_hi,
    )  # fmt: skip


@njit(cache=True)
def _frames(q: np.ndarray, dh: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """DH frames 0..6 as (7, 3, 4) affines in the DH base frame."""
    for r in range(3):
        for c in range(4):
            out[0, r, c] = 1.0 if r == c else 0.0
    for i in range(6):
        ct, st = math.cos(q[i]), math.sin(q[i])
        ca, sa, a, d = dh[0, i], dh[1, i], dh[2, i], dh[3, i]
        m00, m01, m02, m03 = ct, -st * ca, st * sa, a * ct
        m10, m11, m12, m13 = st, ct * ca, -ct * sa, a * st
        m21, m22, m23 = sa, ca, d
        for r in range(3):
            p0, p1, p2, p3 = out[i, r, 0], out[i, r, 1], out[i, r, 2], out[i, r, 3]
            out[i + 1, r, 0] = p0 * m00 + p1 * m10
            out[i + 1, r, 1] = p0 * m01 + p1 * m11 + p2 * m21
            out[i + 1, r, 2] = p0 * m02 + p1 * m12 + p2 * m22
            out[i + 1, r, 3] = p0 * m03 + p1 * m13 + p2 * m23 + p3


@njit(cache=True)
def _place(f: np.ndarray, c: np.ndarray, out: np.ndarray) -> None:  # pragma: no cover
    """A point ``c`` (3,) in frame ``f`` (3, 4), in the base frame."""
    for r in range(3):
        out[r] = f[r, 0] * c[0] + f[r, 1] * c[1] + f[r, 2] * c[2] + f[r, 3]


@njit(cache=True)
def _closer(
    p: np.ndarray, rot: np.ndarray, pos: np.ndarray, half: np.ndarray, keep: float
) -> bool:  # pragma: no cover
    """Whether point ``p`` is nearer than ``keep`` to the box's surface (or inside it)."""
    if keep <= 0.0:
        return False
    d2 = 0.0
    for r in range(3):
        local = (
            rot[r, 0] * (p[0] - pos[0]) + rot[r, 1] * (p[1] - pos[1]) + rot[r, 2] * (p[2] - pos[2])
        )
        out = abs(local) - half[r]
        if out > 0.0:
            d2 += out * out
    return d2 < keep * keep


@njit(cache=True)
def _state_free(
    q: np.ndarray, d: tuple[np.ndarray, ...], frames: np.ndarray, world: np.ndarray
) -> bool:  # pragma: no cover
    """One configuration: boxes (a broad phase on each link's ball against each box's bounds,
    then on the link's groups), then the arm itself. ``d``: the views of :func:`_unpack`;
    ``frames`` and ``world`` are scratch space."""
    dh, centers, frame, moving, offset, box_rot, box_pos, half = d[:8]
    group_centers, group_frame, group_offset, group_start, group_members = d[8:13]
    pair_a, pair_b, pair_reach = d[13:16]
    link_centers, link_frame, link_offset, link_start, own, box_lo, box_hi = d[16:]
    _frames(q, dh, frames)
    p = np.empty(3)
    c = np.empty(3)
    for lk in range(link_centers.shape[0]):
        _place(frames[link_frame[lk]], link_centers[lk], p)
        for b in range(half.shape[0]):
            keep = link_offset[lk, b]
            if keep <= 0.0:
                continue
            if (
                p[0] < box_lo[b, 0] - keep or p[0] > box_hi[b, 0] + keep
                or p[1] < box_lo[b, 1] - keep or p[1] > box_hi[b, 1] + keep
                or p[2] < box_lo[b, 2] - keep or p[2] > box_hi[b, 2] + keep
            ):  # fmt: skip
                continue
            for g in range(link_start[lk], link_start[lk + 1]):
                _place(frames[group_frame[g]], group_centers[g], c)
                if not _closer(c, box_rot[b], box_pos[b], half[b], group_offset[g, b]):
                    continue
                for k in range(group_start[g], group_start[g + 1]):
                    m = group_members[k]
                    sm = moving[m]
                    _place(frames[frame[sm]], centers[sm], c)
                    if _closer(c, box_rot[b], box_pos[b], half[b], offset[m, b]):
                        return False
    for s in own:
        _place(frames[frame[s]], centers[s], world[s])
    for k in range(pair_a.shape[0]):
        i, j = pair_a[k], pair_b[k]
        dx = world[i, 0] - world[j, 0]
        dy = world[i, 1] - world[j, 1]
        dz = world[i, 2] - world[j, 2]
        if dx * dx + dy * dy + dz * dz < pair_reach[k]:
            return False
    return True


@njit(cache=True)
def _one_free(q: np.ndarray, fl: np.ndarray, it: np.ndarray) -> bool:  # pragma: no cover
    d = _unpack(fl, it)
    return _state_free(q, d, np.empty((7, 3, 4)), np.empty((d[1].shape[0], 3)))


@njit(cache=True)
def _batch_free(qs: np.ndarray, fl: np.ndarray, it: np.ndarray) -> np.ndarray:  # pragma: no cover
    d = _unpack(fl, it)
    frames = np.empty((7, 3, 4))
    world = np.empty((d[1].shape[0], 3))
    ok = np.empty(qs.shape[0], dtype=np.bool_)
    for n in range(qs.shape[0]):
        ok[n] = _state_free(qs[n], d, frames, world)
    return ok


@njit(cache=True)
def _path_free(
    path: np.ndarray, step: float, fl: np.ndarray, it: np.ndarray
) -> bool:  # pragma: no cover
    """Straight segments between the rows of ``path``, each sampled every ``step`` (max over
    the joints) as ``linspace(0, 1, n + 1)``; the samples visited coarse to fine (the ends,
    then halves, quarters...), so a blocked segment is found after a few."""
    d = _unpack(fl, it)
    frames = np.empty((7, 3, 4))
    world = np.empty((d[1].shape[0], 3))
    q = np.empty(6)
    for e in range(path.shape[0] - 1):
        a, b = path[e], path[e + 1]
        span = 0.0
        for j in range(6):
            span = max(span, abs(b[j] - a[j]))
        n = max(1, int(math.ceil(span / step)))
        stride = 1
        while stride < n:
            stride *= 2
        i, level = n, stride  # first the end, then the start, then odd multiples of each stride
        while True:
            t = i / n
            for j in range(6):
                q[j] = a[j] + t * (b[j] - a[j])
            if not _state_free(q, d, frames, world):
                return False
            if i == n:
                i = 0
                continue
            i += 2 * level
            while i >= n:
                level //= 2
                if level == 0:
                    break
                i = level
            if level == 0:
                break
    return True


def batch_free(k: KernelData, qs: np.ndarray) -> np.ndarray:
    """For configurations (N, 6): which are free, a bool array."""
    return np.asarray(_batch_free(np.ascontiguousarray(qs, dtype=np.float64), k.floats, k.ints))


def state_free(k: KernelData, q: np.ndarray) -> bool:
    """Whether one configuration (6,) float64 is free: the planner's per-state question, with
    as little around the compiled call as can be."""
    return bool(_one_free(q, k.floats, k.ints))


def path_free(k: KernelData, path: np.ndarray, step: float) -> bool:
    """Whether every sample of the straight segments through ``path`` (K, 6) is free."""
    return bool(_path_free(np.ascontiguousarray(path, dtype=np.float64), step, k.floats, k.ints))
