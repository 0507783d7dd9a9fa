"""OMPL's RRT-Connect over the cell's collision model: the planner's last resort.

Loaded only when a move finds no way through the hub roadmap (about one blocked move in
five), so that importing the planner loads no OMPL. Every state and edge is checked by
:class:`studio.motion.collision.CollisionModel`'s compiled check, an edge in one call
(a Python motion validator, so OMPL never steps through it state by state). The search's
budget is CPU time of the planning thread, so a loaded machine gets the same search.
"""

from __future__ import annotations

import time
import zlib

import numpy as np
from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from studio.motion.collision import CollisionModel

#: Longest edge RRT-Connect grows (rad): short edges are cheap to check in one batch.
PLANNER_RANGE = 0.6

ou.setLogLevel(ou.LogLevel.LOG_WARN)


class _BatchedMotionValidator(ob.MotionValidator):
    """OMPL asks whether an edge is free; one batched check answers."""

    def __init__(self, si: ob.SpaceInformation, model: CollisionModel) -> None:
        super().__init__(si)
        self._model = model

    def checkMotion(self, s1: ob.State, s2: ob.State, *_: object) -> bool:  # noqa: N802 (OMPL's name)
        return self._model.path_free(np.array([s1[0:6], s2[0:6]]))


def rrt_connect(
    model: CollisionModel,
    starts: np.ndarray,
    goals: np.ndarray,
    timeout: float,
    limits: tuple[np.ndarray, np.ndarray],
) -> list[np.ndarray] | None:
    """RRT-Connect from any of ``starts`` (K, 6) to any of ``goals``, within ``limits`` (widened
    to hold them all), None if nothing is found within ``timeout``."""
    _seed_for(starts, goals)
    space = ob.RealVectorStateSpace(6)
    bounds = ob.RealVectorBounds(6)
    ends = np.vstack([starts, goals])
    lo, hi = np.minimum(limits[0], ends.min(axis=0)), np.maximum(limits[1], ends.max(axis=0))
    for i in range(6):
        bounds.setLow(i, float(lo[i]))
        bounds.setHigh(i, float(hi[i]))
    space.setBounds(bounds)
    setup = og.SimpleSetup(space)
    si = setup.getSpaceInformation()
    setup.setStateValidityChecker(lambda s: model.state_free(s[0:6]))
    validator = _BatchedMotionValidator(si, model)
    si.setMotionValidator(validator)
    goal = ob.GoalStates(si)
    for q in starts:
        setup.addStartState(_state(space, q))
    for q in goals:
        goal.addState(_state(space, q))
    setup.setGoal(goal)
    planner = og.RRTConnect(si)
    planner.setRange(PLANNER_RANGE)
    setup.setPlanner(planner)
    deadline = time.thread_time() + timeout
    done = ob.PlannerTerminationCondition(lambda: time.thread_time() > deadline)
    solved = setup.solve(done)
    del done  # the condition holds a Python callable: let it go before the setup does
    if not solved or not setup.haveExactSolutionPath():
        return None
    found = setup.getSolutionPath()
    return [np.array(found.getState(k)[0:6], dtype=float) for k in range(found.getStateCount())]


def _seed_for(starts: np.ndarray, goals: np.ndarray) -> None:
    """Seed OMPL from the query itself, so the same query plans the same path in any process
    and in any order (a preview, its Run, an export, a replay). OMPL draws each new sampler's
    seed from one generator; reseeding it before the planner is built fixes them all. OMPL
    logs an error when reseeded after its first draw, which is the point here: silenced."""
    key = np.ascontiguousarray(np.round(np.vstack([starts, goals]), 6)).tobytes()
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    ou.RNG.setSeed(zlib.crc32(key) or 1)
    ou.setLogLevel(ou.LogLevel.LOG_WARN)


def _state(space: ob.RealVectorStateSpace, q: np.ndarray) -> ob.State:
    state = space.allocState()
    for i in range(6):
        state[i] = float(q[i])
    return state
