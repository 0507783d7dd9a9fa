"""The shortest route on a small dense graph, compiled (numba): the hub roadmap of
:mod:`studio.motion.planner` asks for one after every blocked edge it finds, a dozen
times a plan, where a numpy Dijkstra costs half a millisecond a time."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _dijkstra(cost: np.ndarray, start: int, goal: int) -> np.ndarray:  # pragma: no cover
    n = cost.shape[0]
    dist = np.full(n, np.inf)
    prev = np.full(n, -1, dtype=np.int64)
    done = np.zeros(n, dtype=np.bool_)
    dist[start] = 0.0
    for _ in range(n):
        u, best = -1, np.inf
        for i in range(n):
            if not done[i] and dist[i] < best:
                u, best = i, dist[i]
        if u < 0:
            return np.zeros(0, dtype=np.int64)
        if u == goal:
            break
        done[u] = True
        for v in range(n):
            d = best + cost[u, v]
            if not done[v] and d < dist[v]:
                dist[v], prev[v] = d, u
    route = [goal]
    while route[-1] != start:
        route.append(prev[route[-1]])
    return np.array(route[::-1], dtype=np.int64)


def shortest_route(cost: np.ndarray, start: int, goal: int) -> list[int] | None:
    """Node indices from ``start`` to ``goal`` (``cost[i, j]``: inf where there is no edge),
    or None when ``goal`` cannot be reached."""
    route = _dijkstra(np.ascontiguousarray(cost, dtype=np.float64), start, goal)
    return [int(i) for i in route] if len(route) else None
