"""Simulation speed: one full headless pick-and-place, against bare ``stepSimulation``.

Prints simulated seconds per wall second, and the project's overhead (motion
control, contact checks, execution logic) over bare ``stepSimulation`` of the
same world for the same number of steps. The bare run replays the very motor
set-points the project sent (recorded), so both worlds carry the same physics
load (a moving arm and a grasped object cost more per step than a world at rest).
The same tasks also run on the ideal kinematic arm (``--robot kinematic``: no
physics, the same trajectories), for the factor a weak machine gains. Planning is on
(every free move checked, planned where blocked), as in the studio.

Each figure is given by wall time and by this process's CPU time: on a loaded 2-core
machine the wall clock measures the neighbours as much as us, the CPU time what the
pick-and-place itself costs (what it runs at on an idle core). One untimed pick first
warms the caches (collision spheres, the compiled IK).
Run by hand: ``python bench/sim_speed.py``.
"""

from __future__ import annotations

import time

import pybullet as pb

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.kinematic import kinematic_cell
from studio.scene import load_scene
from studio.sim.robot import ARM_EFFORT, SimRobot
from studio.sim.world import World


def clocks() -> tuple[float, float]:
    """Wall and CPU seconds now."""
    return time.perf_counter(), time.process_time()


def since(t: tuple[float, float]) -> tuple[float, float]:
    now = clocks()
    return now[0] - t[0], now[1] - t[1]


def replay_bare(world: World, trace: list, first_step: int, steps: int) -> tuple[float, float]:
    """Step a bare world ``steps`` times, sending the recorded set-points at their steps."""
    world.restore(world_initial[id(world)])
    c, rid, arm, fingers = world.client, world.robot, world.arm_joints, world.finger_joints
    step_sim, control = c.stepSimulation, c.setJointMotorControlArray
    due = {s - first_step: (a, f) for s, a, f in trace}
    t0 = clocks()
    for i in range(steps):
        if i in due:
            a, f = due[i]
            control(
                rid,
                arm,
                pb.POSITION_CONTROL,
                targetPositions=a,
                forces=ARM_EFFORT,
                positionGains=[0.3] * 6,
            )
            control(rid, fingers, pb.POSITION_CONTROL, targetPositions=[f[0]] * 2, forces=[f[1]] * 2,
                    positionGains=[0.05] * 2, velocityGains=[1.0] * 2)  # fmt: skip
        step_sim()
    return since(t0)


world_initial: dict[int, int] = {}


def main(repeats: int = 3) -> None:
    """Ours and bare stepping alternate, so the machine's noise hits both alike."""
    scene = load_scene()
    robot = SimRobot(scene)
    bare = World(scene)
    world_initial[id(bare)] = bare.snapshot()

    def pick(cell, obj: str, dest: str):
        task = PickPlace.with_defaults(scene, obj, dest)
        return run_blocking(cell, Execution(cell, scene, task, planning=True))

    pick(robot.cell, "red_cube", "box")  # warm-up, untimed
    runs, bares = [], []
    kinematic: list[tuple[str, float, tuple[float, float]]] = []
    for _ in range(repeats):
        for obj, dest in (("red_cube", "box"), ("mug", "tray")):
            robot.reset()
            robot.trace = []
            steps0 = robot._step_count  # noqa: SLF001 - the bench reads the step counter
            t0 = clocks()
            out = pick(robot.cell, obj, dest)
            runs.append((obj, dest, out.status, out.sim_seconds, since(t0)))
            steps = robot._step_count - steps0  # noqa: SLF001
            bares.append(replay_bare(bare, robot.trace, steps0, steps))
            kin = kinematic_cell(scene)
            t0 = clocks()
            k = pick(kin, obj, dest)
            kinematic.append((k.status, k.sim_seconds, since(t0)))
    robot.close()
    bare.close()
    sim = sum(r[3] for r in runs)
    ours = [sum(r[4][i] for r in runs) for i in (0, 1)]
    bare_t = [sum(b[i] for b in bares) for i in (0, 1)]
    k_sim = sum(k[1] for k in kinematic)
    k_t = [sum(k[2][i] for k in kinematic) for i in (0, 1)]
    k_ok = sum(k[0] == "success" for k in kinematic)
    print(f"{'run':22s} {'status':8s} {'sim s':>7s} {'wall s':>7s} {'cpu s':>7s} "
          f"{'bare wall':>9s} {'bare cpu':>9s} {'x real time (wall/cpu)':>23s}")  # fmt: skip
    for (obj, dest, st, s_, (w, c)), (bw, bc) in zip(runs, bares, strict=True):
        print(f"{obj + ' -> ' + dest:22s} {st:8s} {s_:7.2f} {w:7.3f} {c:7.3f} {bw:9.3f} {bc:9.3f} "
              f"{s_ / w:11.1f} {s_ / c:11.1f}")  # fmt: skip
    print(f"{'bare stepSimulation':22s} {'':8s} {sim:7.2f} {bare_t[0]:7.3f} {bare_t[1]:7.3f} "
          f"{'':9s} {'':9s} {sim / bare_t[0]:11.1f} {sim / bare_t[1]:11.1f}")  # fmt: skip
    print(f"{'kinematic arm':22s} {f'{k_ok}/{len(kinematic)} ok':8s} {k_sim:7.2f} {k_t[0]:7.3f} "
          f"{k_t[1]:7.3f} {'':9s} {'':9s} {k_sim / k_t[0]:11.1f} {k_sim / k_t[1]:11.1f}")  # fmt: skip
    print(
        f"ratios: real-time factor {sim / ours[0]:.1f}x wall, {sim / ours[1]:.1f}x cpu; overhead "
        f"vs bare stepSimulation {ours[0] / bare_t[0]:.2f}x wall, {ours[1] / bare_t[1]:.2f}x cpu; "
        f"kinematic arm {k_sim / k_t[1]:.0f}x real time cpu "
        f"({(k_sim / k_t[1]) / (sim / ours[1]):.1f}x pybullet)"
    )


if __name__ == "__main__":
    main()
