"""Simulation speed: one full headless pick-and-place, against bare ``stepSimulation``.

Prints simulated seconds per wall second, and the project's overhead (motion
control, contact checks, execution logic) over stepping the same world for the
same number of steps with nothing else. Run by hand: ``python bench/sim_speed.py``.
"""

from __future__ import annotations

import time

from studio.scene import load_scene
from studio.sim.robot import SimRobot
from studio.sim.world import TIME_STEP, World
from studio.task.plan import Execution, PickPlace, run_blocking


def main(repeats: int = 3) -> None:
    """Ours and bare stepping alternate, so the machine's noise hits both alike."""
    scene = load_scene()
    robot = SimRobot(scene)
    bare = World(scene)
    runs, bare_walls = [], []
    for _ in range(repeats):
        for obj, dest in (("red_cube", "box"), ("mug", "tray")):
            robot.reset()
            t0 = time.perf_counter()
            out = run_blocking(robot, Execution(robot, scene, PickPlace.with_defaults(scene, obj, dest)))
            runs.append((obj, dest, out.status, out.sim_seconds, time.perf_counter() - t0))
            t0 = time.perf_counter()
            for _ in range(int(out.sim_seconds / TIME_STEP)):
                bare.client.stepSimulation()
            bare_walls.append(time.perf_counter() - t0)
    robot.close()
    bare.close()
    ours_wall, bare_wall = sum(r[4] for r in runs), sum(bare_walls)
    sim = sum(r[3] for r in runs)
    print(f"{'run':22s} {'status':8s} {'sim s':>7s} {'wall s':>7s} {'bare s':>7s} {'x real time':>11s}")
    for (obj, dest, st, s_, w), b in zip(runs, bare_walls, strict=True):
        print(f"{obj + ' -> ' + dest:22s} {st:8s} {s_:7.2f} {w:7.3f} {b:7.3f} {s_ / w:11.1f}")
    print(f"{'bare stepSimulation':22s} {'':8s} {sim:7.2f} {bare_wall:7.3f} {'':7s} {sim / bare_wall:11.1f}")
    print(f"ratios: real-time factor {sim / ours_wall:.1f}x, overhead vs bare stepSimulation {ours_wall / bare_wall:.2f}x")


if __name__ == "__main__":
    main()
