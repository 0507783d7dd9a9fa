"""Planning speed and success in ``scenes/shelves.json``: our planner against OMPL's defaults.

Start/goal pairs: random gripper-down TCP poses (seeded) drawn region after region (in the
cabinet, over the bin behind the wall, over the shelf, round the post, on the bench), each
solved by the collision-free IK solution nearest the home pose (the elbow-up family a
task's moves stay in); consecutive ones make a pair. For each pair it reports whether the
straight joint line collides, and the time and success of

- ours (``studio.motion.planner.plan_path``): the straight line where free, else the lazy
  hub roadmap, else RRT-Connect bridging what the roadmap knows, then a greedy shortcut;
- the previous planner's search (straight line, three "tuck, turn, reach" hub paths, then
  RRT-Connect from start to goal, range 0.6 rad), on the same compiled collision check:
  what the search changes alone;
- OMPL's defaults: ``SimpleSetup`` + RRT-Connect with its default range, a per-state
  validity checker (the same compiled check) and OMPL's own edge discretisation, then
  ``simplifySolution()``.

Every path returned is checked again at SEGMENT_STEP (``path_hits``) before it counts as
solved. A pair ours does not solve counts as having no path only if a 30 s RRT-Connect
reference run finds none either (printed). Times are wall clock (what a person waits) and
process CPU time (what the planner costs when other processes share the machine), after a
warm-up: the one-off cost of loading the compiled check is measured in a fresh process.

Run by hand: ``python bench/plan_speed.py [--pairs 200] [--default-pairs 60]
[--previous-pairs 60]``. The last line holds the figures measured side by side in this run.
"""

from __future__ import annotations

import argparse
import math
import subprocess
import sys
import time
from collections.abc import Callable

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from studio.motion import planner, rrt
from studio.motion.collision import CollisionModel
from studio.motion.planner import JointPath, plan_path, shortcut
from studio.paths import SCENES_DIR
from studio.pose import Pose
from studio.scene import load_scene
from studio.ur10.kinematics import LOWER, UPPER, UR10Kinematics, travel_time
from studio.ur10.model import HOME_JOINTS

TIMEOUT = 2.0
REFERENCE_TIMEOUT = 30.0

#: Where the goals are drawn from, in turn (x, y, z ranges, metres): consecutive goals lie
#: in different places, so many pairs have a shelf, the post, the wall or the cabinet between.
REGIONS = (
    ((0.80, 0.92), (-0.20, 0.12), (0.15, 0.35)),  # in the cabinet
    ((0.35, 0.50), (-0.70, -0.55), (0.20, 0.45)),  # over the bin, behind the wall
    ((0.40, 0.56), (0.45, 0.60), (0.36, 0.55)),  # over the shelf
    ((0.55, 0.75), (-0.30, 0.30), (0.08, 0.40)),  # round the post
    ((0.35, 0.60), (0.10, 0.40), (0.10, 0.20)),  # under the shelf's side, on the bench
)

COLD_START = """
import time
t0 = time.perf_counter()
import numpy as np
from studio.motion.collision import CollisionModel
from studio.paths import SCENES_DIR
from studio.scene import load_scene
from studio.ur10.kinematics import UR10Kinematics
scene = load_scene(SCENES_DIR / "shelves.json")
kin = UR10Kinematics(scene.robot_base)
model = CollisionModel.of_cell(kin, scene, [(t, t.pose) for t in scene.twins])
t1 = time.perf_counter()
model.free(np.zeros((1, 6))); model.segment_free(np.zeros(6), np.ones(6))
print(f"{t1 - t0:.3f} {time.perf_counter() - t1:.3f}")
"""


def configurations(model: CollisionModel, kin: UR10Kinematics, n: int, seed: int = 0) -> list:
    """``n`` collision-free joint vectors reaching gripper-down poses, region after region."""
    rng = np.random.default_rng(seed)
    out, q = [tuple(HOME_JOINTS)], tuple(HOME_JOINTS)
    tries = 0
    while len(out) < n:
        (x0, x1), (y0, y1), (z0, z1) = REGIONS[len(out) % len(REGIONS)]
        tries += 1
        xyz = (rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(z0, z1))
        yaw = rng.uniform(-np.pi, np.pi) if tries % 20 else 0.0
        turn = Pose.from_xyz_yaw((0.0, 0.0, 0.0), yaw)
        down = Pose(xyz, turn.compose(Pose((0, 0, 0), (0.0, 1.0, 0.0, 0.0))).wxyz)
        ik = kin.ik(down, q)
        free = [s for s in ik.solutions if model.hits(s) is None]
        if free:  # the one a task's move would take: the arm's home family (elbow up)
            q = min(free, key=lambda s: travel_time(s, HOME_JOINTS))
            out.append(q)
    return out


def ompl_defaults(
    model: CollisionModel, a: tuple, b: tuple, timeout: float = TIMEOUT, range_: float = 0.0
) -> list | None:
    """Plain OMPL: RRT-Connect, default range and resolution, per-state checks, simplify."""
    space = ob.RealVectorStateSpace(6)
    bounds = ob.RealVectorBounds(6)
    for i in range(6):
        bounds.setLow(i, LOWER[i])
        bounds.setHigh(i, UPPER[i])
    bounds.setLow(1, -np.pi)
    bounds.setHigh(1, 0.0)
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: model.state_free(s[0:6]))
    start, goal = space.allocState(), space.allocState()
    for i in range(6):
        start[i], goal[i] = a[i], b[i]
    ss.setStartAndGoalStates(start, goal)
    rrt = og.RRTConnect(ss.getSpaceInformation())
    if range_:
        rrt.setRange(range_)
    ss.setPlanner(rrt)
    if not (ss.solve(timeout) and ss.haveExactSolutionPath()):
        return None
    ss.simplifySolution()
    found = ss.getSolutionPath()
    return [tuple(found.getState(k)[0:6]) for k in range(found.getStateCount())]


def previous_planner(model: CollisionModel, a: tuple, b: tuple) -> list | None:
    """The search before #12's speed work: straight, three tuck-turn-reach paths, RRT-Connect."""
    if model.segment_free(a, b):
        return [a, b]
    tucked = planner.TUCKED
    tuck_a, tuck_b = (a[0], *tucked[1:]), (b[0], *tucked[1:])
    for hubs in ([tuck_a, tuck_b], [tuck_a], [tuck_b]):
        if model.path_free([a, *hubs, b]):
            return shortcut(model, [a, *hubs, b])
    qa, qb = np.asarray(a), np.asarray(b)
    return planner._rrt_connect(model, qa[None], qb[None], TIMEOUT, planner._bounds(qa, qb))


def timed(fn: Callable[[], object]) -> tuple[object, float, float]:
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def solved(model: CollisionModel, found: object) -> bool:
    """A path counts once it is checked again, densely, from end to end."""
    path = list(found.path) if isinstance(found, JointPath) else found
    return isinstance(path, list) and bool(path) and model.path_hits(path) is None


def cold_start() -> tuple[float, float]:
    """Seconds a fresh process takes to build the model, then to load the compiled check."""
    out = subprocess.run([sys.executable, "-c", COLD_START], capture_output=True, text=True)
    build, load = (float(v) for v in out.stdout.split())
    return build, load


def numpy_vs_compiled(model: CollisionModel, n: int = 2000) -> tuple[float, float]:
    """Microseconds per state: the numpy formulation (as ``hits`` uses), the compiled one."""
    rng = np.random.default_rng(1)
    qs = rng.uniform(-math.pi, math.pi, (n, 6))
    qs[:, 1] = rng.uniform(-math.pi, 0.0, n)
    c = time.process_time()
    for q in qs[:200]:
        model.hits(q)
    per_numpy = (time.process_time() - c) / 200
    c = time.process_time()
    for q in qs:
        model.state_free(q)
    return per_numpy * 1e6, (time.process_time() - c) / n * 1e6


def row(name: str, ok: np.ndarray, wall: np.ndarray, cpu: np.ndarray) -> str:
    return (
        f"{name:34s} {len(ok):5d} {ok.mean():7.1%} {np.median(wall) * 1e3:9.1f} "
        f"{np.percentile(wall, 95) * 1e3:8.1f} {wall.max() * 1e3:8.1f} "
        f"{np.median(cpu) * 1e3:9.1f} {np.percentile(cpu, 95) * 1e3:8.1f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=200)
    ap.add_argument("--default-pairs", type=int, default=60)
    ap.add_argument("--previous-pairs", type=int, default=60)
    args = ap.parse_args()
    build, load = cold_start()
    scene = load_scene(SCENES_DIR / "shelves.json")
    kin = UR10Kinematics(scene.robot_base)
    model = CollisionModel.of_cell(kin, scene, [(t, t.pose) for t in scene.twins])
    qs = configurations(model, kin, args.pairs + 1)
    pairs = list(zip(qs[:-1], qs[1:], strict=True))
    plan_path(model, *pairs[1])  # warm-up: the compiled check is loaded once per process
    blocked = np.array([not model.segment_free(a, b) for a, b in pairs])

    runs = [timed(lambda a=a, b=b: plan_path(model, a, b, timeout=TIMEOUT)) for a, b in pairs]
    ok = np.array([solved(model, p) for p, _, _ in runs])
    wall, cpu = np.array([r[1] for r in runs]), np.array([r[2] for r in runs])
    unsolved = np.flatnonzero(~ok)
    no_path = [
        k
        for k in unsolved
        if ompl_defaults(model, *pairs[k], REFERENCE_TIMEOUT, rrt.PLANNER_RANGE) is None
    ]
    has_path = np.ones(len(pairs), dtype=bool)
    has_path[no_path] = False

    n_prev, n_def = args.previous_pairs, args.default_pairs
    prev = [timed(lambda a=a, b=b: previous_planner(model, a, b)) for a, b in pairs[:n_prev]]
    ok_prev = np.array([solved(model, p) for p, _, _ in prev])
    base = [timed(lambda a=a, b=b: ompl_defaults(model, a, b)) for a, b in pairs[:n_def]]
    ok_base = np.array([solved(model, p) for p, _, _ in base])
    per_numpy, per_compiled = numpy_vs_compiled(model)

    print(
        f"scene shelves.json, {len(pairs)} pairs; the straight joint line collides in "
        f"{blocked.mean():.1%}; {len(unsolved)} pairs unsolved by ours, of which "
        f"{len(no_path)} have no path a {REFERENCE_TIMEOUT:.0f} s RRT-Connect run finds either"
    )
    print(
        f"collision check per state: numpy {per_numpy:.1f} us, compiled {per_compiled:.2f} us "
        f"(CPU); a fresh process: model {build * 1e3:.0f} ms, then loading the compiled "
        f"check {load * 1e3:.0f} ms (once)"
    )
    head = f"{'planner':34s} {'pairs':>5s} {'solved':>7s} {'median ms':>9s} {'p95 ms':>8s}"
    print(f"{head} {'max ms':>8s} {'cpu med':>9s} {'cpu p95':>8s}")
    print(row("ours, all pairs", ok, wall, cpu))
    print(row("ours, pairs the line blocks", ok[blocked], wall[blocked], cpu[blocked]))
    print(row("ours, first pairs", ok[:n_def], wall[:n_def], cpu[:n_def]))
    w_prev, c_prev = np.array([r[1] for r in prev]), np.array([r[2] for r in prev])
    print(row("previous search, first pairs", ok_prev, w_prev, c_prev))
    w_base, c_base = np.array([r[1] for r in base]), np.array([r[2] for r in base])
    print(row("OMPL defaults, first pairs", ok_base, w_base, c_base))
    ours_same = np.median(wall[:n_def])
    print(
        f"ratios: straight-line collision rate {blocked.mean():.2f}, "
        f"ours solved {ok.mean():.3f} ({ok[has_path].mean():.3f} where a path exists), "
        f"ours median {np.median(wall) * 1e3:.1f} ms p95 {np.percentile(wall, 95) * 1e3:.1f} ms "
        f"(CPU {np.median(cpu) * 1e3:.1f} / {np.percentile(cpu, 95) * 1e3:.1f} ms), "
        f"OMPL-defaults/ours median time on the same pairs {np.median(w_base) / ours_same:.1f}, "
        f"solved {ok_base.mean():.3f} vs {ok[:n_def].mean():.3f}, "
        f"previous-search/ours {np.median(w_prev) / np.median(wall[:n_prev]):.1f}, "
        f"numpy/compiled check {per_numpy / per_compiled:.0f}"
    )


if __name__ == "__main__":
    main()
