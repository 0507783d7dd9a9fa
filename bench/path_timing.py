"""Timing a planned path: what each way costs per move and what motion it gives.

The paths are the planner's own (the moves with via points of the shelves picks, on the
kinematic arm). Each is timed four ways at the studio's default speed fraction:

- min-jerk through the via points (how planned paths were timed before): speed-bounded only;
  at a via point the direction turns within one control step;
- TOPP-RA along the path with its corners rounded (what runs now);
- TOPP-RA stopping at every via point (the fallback where a rounding is not free);
- Ruckig (community version), rest to rest between via points, phase-synchronised so that
  each segment stays the straight line that was checked: it has no intermediate waypoints
  offline, so stopping at each via point is all it can do here; jerk-limited in exchange.

Per way: milliseconds to compute the set-points of one move, the motion's duration, and the
worst joint velocity and acceleration of the set-points (finite differences at the control
period) as a fraction of the limits. Run by hand: ``python bench/path_timing.py``; the
last line holds ratios measured side by side.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
import ruckig

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.kinematic import kinematic_cell
from studio.motion.collision import CollisionModel
from studio.motion.timing import (
    BLEND,
    acceleration_limits,
    collision_free_blend,
    timed_path,
    velocity_limits,
)
from studio.motion.trajectory import CONTROL_PERIOD, speed_fraction, speed_limits, trajectory
from studio.paths import SCENES_DIR
from studio.scene import load_scene

SHELVES = SCENES_DIR / "shelves.json"
FRACTION = speed_fraction(1.0)
V, A = velocity_limits(FRACTION), acceleration_limits(FRACTION)
#: Ruckig's jerk limit (rad/s^3): ten times the acceleration limit per second.
J = 10 * A


def planned_paths() -> list[np.ndarray]:
    scene = load_scene(SHELVES)
    out = []
    for obj in ("cube", "bottle", "can", "shelf_box"):
        cell = kinematic_cell(scene)
        ex = Execution(cell, scene, PickPlace.with_defaults(scene, obj, "bin"))
        run_blocking(cell, ex)
        out += [np.asarray(p.path) for p in ex.planned if len(p.path) > 2]
    return out


def min_jerk(points: np.ndarray) -> np.ndarray:
    return trajectory(points[0], list(points[1:]), speed_limits(1.0), CONTROL_PERIOD)


def ruckig_stops(points: np.ndarray) -> np.ndarray:
    rows = []
    otg = ruckig.Ruckig(6)
    for a, b in zip(points[:-1], points[1:], strict=True):
        inp = ruckig.InputParameter(6)
        inp.current_position, inp.target_position = a.tolist(), b.tolist()
        inp.current_velocity = inp.current_acceleration = [0.0] * 6
        inp.target_velocity = inp.target_acceleration = [0.0] * 6
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = V.tolist(), A.tolist(), J.tolist()
        inp.synchronization = ruckig.Synchronization.Phase
        traj = ruckig.Trajectory(6)
        otg.calculate(inp, traj)
        n = max(1, int(np.ceil(traj.duration / CONTROL_PERIOD)))
        rows += [traj.at_time(traj.duration * i / n)[0] for i in range(1, n + 1)]
    return np.asarray(rows)


WAYS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "min-jerk (before)": min_jerk,
    "TOPP-RA rounded (now)": lambda p: timed_path(p, BLEND, V, A, CONTROL_PERIOD),
    "TOPP-RA stopping": lambda p: timed_path(p, 0.0, V, A, CONTROL_PERIOD),
    "Ruckig stopping": ruckig_stops,
}


def measure(way: Callable[[np.ndarray], np.ndarray], paths: list[np.ndarray]) -> tuple:
    ms, seconds, v_worst, a_worst = [], 0.0, 0.0, 0.0
    for p in paths:
        t0 = time.perf_counter()
        q = way(p)
        ms.append((time.perf_counter() - t0) * 1e3)
        full = np.vstack([p[:1], q])
        seconds += len(q) * CONTROL_PERIOD
        v_worst = max(v_worst, float(np.max(np.abs(np.diff(full, axis=0)) / CONTROL_PERIOD / V)))
        acc = np.abs(np.diff(full, n=2, axis=0)) / CONTROL_PERIOD**2
        a_worst = max(a_worst, float(np.max(acc / A)))
    return float(np.median(ms)), float(np.max(ms)), seconds, v_worst, a_worst


def main() -> None:
    paths = planned_paths()
    scene = load_scene(SHELVES)
    model = CollisionModel.of_cell(
        kinematic_cell(scene).arm.kinematics, scene, [(t, t.pose) for t in scene.twins]
    )
    free = [p for p in paths if model.path_free(p)]
    t0 = time.perf_counter()
    blends = [collision_free_blend(model, p) for p in free]
    check_ms = (time.perf_counter() - t0) * 1e3 / max(1, len(free))
    vias = sum(len(p) - 2 for p in paths)
    print(f"{len(paths)} planned moves, {vias} via points; limits at {FRACTION:.2f} of the "
          f"UR-10's: {np.round(V, 2).tolist()} rad/s, {np.round(A, 2).tolist()} rad/s^2")  # fmt: skip
    print(
        f"collision check of the rounding: {check_ms:.1f} ms per move, "
        f"{sum(b == BLEND for b in blends)}/{len(free)} rounded by the full {BLEND} rad"
    )
    print(f"{'timing':24s} {'ms median':>9s} {'ms max':>7s} {'motion s':>9s} "
          f"{'v/limit':>8s} {'a/limit':>8s}")  # fmt: skip
    rows = {name: measure(way, paths) for name, way in WAYS.items()}
    for name, (med, worst, s, v, a) in rows.items():
        print(f"{name:24s} {med:9.1f} {worst:7.1f} {s:9.2f} {v:8.2f} {a:8.2f}")
    now, before = rows["TOPP-RA rounded (now)"], rows["min-jerk (before)"]
    stop, ruck = rows["TOPP-RA stopping"], rows["Ruckig stopping"]
    print(
        f"ratios: rounded/min-jerk motion time {now[2] / before[2]:.2f}, rounded/stopping "
        f"{now[2] / stop[2]:.2f}, Ruckig/TOPP-RA stopping {ruck[2] / stop[2]:.2f}; compute "
        f"ms TOPP-RA/min-jerk {now[0] / before[0]:.0f}x, Ruckig/TOPP-RA {ruck[0] / stop[0]:.2f}; "
        f"min-jerk acceleration {before[4]:.1f}x the limit, TOPP-RA {now[4]:.2f}x"
    )


if __name__ == "__main__":
    main()
