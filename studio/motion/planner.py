"""Collision-free joint paths for the free-space motions of a task: hub moves first, OMPL's
RRT-Connect where they find no way.

A motion is first tried as the straight joint-space line (today's min-jerk move): most
are free, and then nothing changes for the person watching. A blocked line goes, in
turn, through the folded home pose ("tuck, turn, reach"), then through a small roadmap
of such hub poses searched lazily (deterministic, a few milliseconds), and only where
that finds no way is there a search: RRT-Connect (OMPL 2, the official bindings) from
what the roadmap knows is reachable from the start to what it knows reaches the goal.
Every state and edge is checked by :class:`studio.motion.collision.CollisionModel`'s
compiled check (an edge in one call: a Python motion validator, so OMPL never steps
through it state by state); then a pass drops every via point the straight line can
skip. The path is timed by the same trajectory every back end follows (within the joint
speed limits), so sim, kinematic and MQTT arms run the same joint path.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from studio.motion.collision import CollisionModel
from studio.pose import Pose
from studio.robot import Joints
from studio.ur10.kinematics import LOWER, UPPER, VELOCITY_LIMITS, UR10Kinematics, travel_time
from studio.ur10.model import HOME_JOINTS

#: CPU seconds (of the planning thread) a plan may take before the motion is declared
#: impossible. CPU time, not wall time: on a loaded machine the same search gets the same
#: budget, so whether a move plans does not depend on what else the machine is doing.
PLAN_TIMEOUT = 2.0
#: The shoulder lift stays in [-pi, 0]: the upper arm above the shoulder's horizontal, where
#: the collision model's mount-surface allowance holds (and where UR arms work anyway).
LIFT_RANGE = (-math.pi, 0.0)

#: The folded arm the hub moves pass through (the home pose's shoulder, elbow and wrists).
TUCKED: Joints = tuple(HOME_JOINTS)
#: The arm standing straight up (shoulder and elbow): where the arm changes branch (elbow up
#: or down, over the shoulder), with the wrists of either end or of home.
UPRIGHT = (-math.pi / 2, 0.0)
#: Where the TCP backs off to before a hub move (m toward the base's axis, m up): out of
#: a cabinet or from under a shelf.
ESCAPES = ((0.0, 0.3), (0.4, 0.0), (0.35, 0.3))
#: The via points along each escape: the joint line between neighbours stays near the TCP's
#: straight line (a cabinet's walls leave a few centimetres).
ESCAPE_STEPS = 4
#: Seconds a via point costs on top of its joints' travel time: fewer corners for the same time.
VIA_COST = 0.1
#: Routes the hub roadmap tries before the search takes over.
MAX_ROUTES = 400


@dataclass(frozen=True)
class JointPath:
    """A planned motion: joint vectors from start to goal (straight segments between them).

    ``planned`` is False when the straight line was free; ``blocked_by`` names what the
    straight line would have hit; ``reason`` says why no path exists (``path`` empty).
    """

    path: tuple[Joints, ...]
    planned: bool = False
    blocked_by: str | None = None
    seconds: float = 0.0
    reason: str = ""

    @property
    def ok(self) -> bool:
        return bool(self.path)

    @property
    def via(self) -> tuple[Joints, ...]:
        """The intermediate points, without start and goal."""
        return self.path[1:-1]


def _bounds(start: np.ndarray, goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Joint limits, narrowed to half a turn beyond start and goal (no full-circle detours)."""
    lo = np.maximum(np.asarray(LOWER), np.minimum(start, goal) - math.pi)
    hi = np.minimum(np.asarray(UPPER), np.maximum(start, goal) + math.pi)
    lo[1], hi[1] = max(lo[1], LIFT_RANGE[0]), min(hi[1], LIFT_RANGE[1])
    return lo, hi


def plan_path(
    model: CollisionModel,
    start: Sequence[float],
    goal: Sequence[float],
    timeout: float = PLAN_TIMEOUT,
    retrace: Sequence[Joints] = (),
) -> JointPath:
    """A collision-free joint path from ``start`` to ``goal``, or why there is none.

    ``retrace``: a way out known to be free (the reverse of the way in, when leaving a
    cabinet or a shelf): planned from its end when it is free with what is held now, so
    the search starts in the open rather than in a narrow passage.
    """
    t0 = time.perf_counter()
    a, b = np.asarray(start, dtype=float), np.asarray(goal, dtype=float)
    q0, q1 = _joints(a), _joints(b)
    # the compiled check first (~2 us); the numpy one, which names the obstacle, only then
    if not model.state_free(b) and (hit := model.hits(b)) is not None:
        return JointPath((), reason=f"the goal pose touches {the(hit)}", blocked_by=hit)
    if model.segment_free(a, b):
        return JointPath((q0, q1), seconds=time.perf_counter() - t0)
    blocked = model.path_hits([q0, q1])
    if not model.state_free(a) and (hit := model.hits(a)) is not None:
        return JointPath((), reason=f"the arm starts touching {the(hit)}", blocked_by=hit)
    path = _retraced(model, [q0, *retrace], b, timeout) if retrace else None
    if path is None:
        path = _via_hubs(model, q0, q1, timeout)
    seconds = time.perf_counter() - t0
    if path is None:
        why = f"no collision-free path within {timeout:.1f} s of search around {the(blocked)}"
        return JointPath((), planned=True, blocked_by=blocked, seconds=seconds, reason=why)
    return JointPath(tuple(path), planned=True, blocked_by=blocked, seconds=seconds)


def _via_hubs(model: CollisionModel, q0: Joints, q1: Joints, timeout: float) -> list[Joints] | None:
    """Back out, tuck in or stand up, turn, reach: the shortest way through a small roadmap of
    the poses a person would move the arm through (see :func:`_hubs`), its edges checked
    lazily (only those on the shortest route so far). Most moves between a shelf, a cabinet
    and a bin are found so, in a few straight segments, for far less than a search.

    Where the roadmap has no way, RRT-Connect searches between what it does know: from
    every pose known reachable from the start to every pose known to reach the goal (out
    of a cabinet to the nearest hub, say, rather than all the way to the goal)."""
    c0 = time.thread_time()
    tuck_a, tuck_b = (q0[0], *TUCKED[1:]), (q1[0], *TUCKED[1:])
    for hubs in ([tuck_a, tuck_b], [tuck_a], [tuck_b]):  # the common case, in three segments
        if model.path_free([q0, *hubs, q1]):
            return shortcut(model, [q0, *hubs, q1])
    nodes = [q0, q1, *_usable(model, q0, q1, _hub_poses(q0, q1))]
    free: set[tuple[int, int]] = set()
    blocked: set[tuple[int, int]] = set()
    route = _lazy_shortest_route(model, np.array(nodes), free, blocked)
    if route is None:  # the back-off moves cost IK solves: only where the hubs are not enough
        nodes += _usable(model, q0, q1, _escapes(model.kin, q0, q1))
        route = _lazy_shortest_route(model, np.array(nodes), free, blocked)
    if route is None:
        left = max(0.05, timeout - (time.thread_time() - c0))
        route = _bridged(model, np.array(nodes), free, left)
    return None if route is None else shortcut(model, route)


def _bridged(
    model: CollisionModel, nodes: np.ndarray, free: set[tuple[int, int]], timeout: float
) -> list[Joints] | None:
    """start -> (known free edges) -> RRT-Connect -> (known free edges) -> goal."""
    from studio.motion.route_kernel import shortest_route  # numba: loaded when first planning

    known = np.full((len(nodes), len(nodes)), np.inf)
    for i, j in free:
        known[i, j] = float(np.max(np.abs(nodes[i] - nodes[j])))
    near_start, near_goal = _component(known, 0), _component(known, 1)
    bridge = _rrt_connect(
        model, nodes[near_start], nodes[near_goal], timeout, _bounds(nodes[0], nodes[1])
    )
    if bridge is None:
        return None
    s = near_start[_nearest(nodes[near_start], bridge[0])]
    g = near_goal[_nearest(nodes[near_goal], bridge[-1])]
    head, tail = shortest_route(known, 0, s), shortest_route(known, g, 1)
    assert head is not None and tail is not None  # both within their component
    return [_joints(nodes[i]) for i in head[:-1]] + bridge + [_joints(nodes[i]) for i in tail[1:]]


def _component(known: np.ndarray, root: int) -> list[int]:
    """The nodes reachable from ``root`` over finite edges, ``root`` first."""
    seen, todo = [root], [root]
    while todo:
        for v in np.flatnonzero(np.isfinite(known[todo.pop()])):
            if int(v) not in seen:
                seen.append(int(v))
                todo.append(int(v))
    return seen


def _nearest(qs: np.ndarray, q: Joints) -> int:
    return int(np.argmin(np.max(np.abs(qs - np.asarray(q)), axis=1)))


def _hub_poses(q0: Joints, q1: Joints) -> list[Joints]:
    """Over each end's base angle: the arm tucked as at home in every IK branch (elbow up or
    down, wrist flipped, over the shoulder), and standing straight up with either end's or
    home's wrists."""
    out: list[Joints] = []
    wrists = dict.fromkeys((q0[3:], q1[3:], TUCKED[3:]))
    for base in dict.fromkeys((q0[0], q1[0])):
        out += [(base + h[0], *h[1:]) for h in _hub_branches()]
        out += [(base, *UPRIGHT, *w) for w in wrists]
    return out


def _escapes(kin: UR10Kinematics, q0: Joints, q1: Joints) -> list[Joints]:
    """Each end's TCP backed off toward the base's axis and/or up (ESCAPES), in short steps
    each solved near the last, so the joint line between neighbours stays near the TCP's
    straight line and on the same arm branch."""
    out: list[Joints] = []
    axis = kin.world_from_dh[:3, 3]
    for q in (q0, q1):
        tcp = kin.fk(q)
        inward = axis[:2] - np.asarray(tcp.position[:2])
        inward /= max(float(np.linalg.norm(inward)), 1e-9)
        for back, up in ESCAPES:
            step, near = np.array([*(inward * back), up]) / ESCAPE_STEPS, q
            for k in range(1, ESCAPE_STEPS + 1):
                p = np.asarray(tcp.position) + k * step
                ik = kin.ik(Pose((float(p[0]), float(p[1]), float(p[2])), tcp.wxyz), near)
                if ik.joints is None or travel_time(ik.joints, near) > 0.5:
                    break  # out of reach, or the arm would change branch
                near = ik.joints
                out.append(near)
    return out


def _usable(model: CollisionModel, q0: Joints, q1: Joints, poses: list[Joints]) -> list[Joints]:
    """The poses within the search's joint bounds that are collision-free."""
    lo, hi = _bounds(np.asarray(q0), np.asarray(q1))
    inside = [p for p in dict.fromkeys(poses) if np.all((lo <= p) & (np.asarray(p) <= hi))]
    if not inside:
        return []
    return [p for p, ok in zip(inside, model.free(np.array(inside)), strict=True) if ok]


@lru_cache(maxsize=1)
def _hub_branches() -> tuple[Joints, ...]:
    """The tucked arm over base angle 0, in every IK branch: the same joint vectors whatever
    the base angle and wherever the robot stands (only the base turns)."""
    kin = UR10Kinematics()
    hub = (0.0, *TUCKED[1:])
    return tuple(_joints(np.asarray(s)) for s in kin.ik(kin.fk(hub), hub).solutions)


def _lazy_shortest_route(
    model: CollisionModel,
    nodes: np.ndarray,
    known_free: set[tuple[int, int]],
    known_blocked: set[tuple[int, int]],
) -> list[Joints] | None:
    """The quickest route from node 0 to node 1 over straight edges that are free (LazyPRM's
    idea: find the shortest route assuming every edge free, check its edges, drop a blocked
    one, again). Edge cost: the slowest joint's travel time, plus a little per via point.
    ``known_free`` and ``known_blocked`` gather the edges checked (for a second round with
    more nodes appended, and for :func:`_bridged`)."""
    from studio.motion.route_kernel import shortest_route  # numba: loaded when first planning

    gap = np.abs(nodes[:, None, :] - nodes[None, :, :]) / np.asarray(VELOCITY_LIMITS)
    cost = gap.max(axis=-1) + VIA_COST
    np.fill_diagonal(cost, np.inf)
    for i, j in known_blocked:
        cost[i, j] = np.inf
    for _ in range(MAX_ROUTES):
        route = shortest_route(cost, 0, 1)
        if route is None:
            return None
        blocked = False  # every edge of the route checked: fewer rounds
        for i, j in zip(route[:-1], route[1:], strict=True):
            if (i, j) in known_free:
                continue
            if model.segment_free(nodes[i], nodes[j]):
                known_free |= {(i, j), (j, i)}
            else:
                cost[i, j] = cost[j, i] = np.inf
                known_blocked |= {(i, j), (j, i)}
                blocked = True
        if not blocked:
            return [_joints(nodes[i]) for i in route]
    return None


def _retraced(
    model: CollisionModel, way_out: list[Joints], b: np.ndarray, timeout: float
) -> list[Joints] | None:
    """Out along ``way_out``, then planned from there; None if the way out is not free."""
    if not model.path_free(way_out):
        return None
    end = np.asarray(way_out[-1])
    if model.segment_free(end, b):
        rest: list[Joints] | None = [way_out[-1], _joints(b)]
    else:
        rest = _rrt_connect(model, end[None], b[None], timeout, _bounds(end, b))
    return None if rest is None else shortcut(model, way_out + rest[1:])


def _rrt_connect(
    model: CollisionModel,
    starts: np.ndarray,
    goals: np.ndarray,
    timeout: float,
    limits: tuple[np.ndarray, np.ndarray],
) -> list[Joints] | None:
    """RRT-Connect (OMPL, loaded at the first search) from any start to any goal, shortcut."""
    from studio.motion.rrt import rrt_connect

    raw = rrt_connect(model, starts, goals, timeout, limits)
    return None if raw is None else shortcut(model, [_joints(np.asarray(q)) for q in raw])


def shortcut(model: CollisionModel, path: list[Joints]) -> list[Joints]:
    """Drop every via point the straight line from the last kept one can skip (greedy)."""
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        while j > i + 1 and not model.segment_free(path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    return out


def _joints(q: np.ndarray) -> Joints:
    return tuple(float(v) for v in q)


def the(name: str | None) -> str:
    """'the post', but 'itself' for a self-collision."""
    return "itself" if name in (None, "itself") else f"the {name}"
