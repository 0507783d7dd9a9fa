"""IK speed and accuracy: the UR-10 IK we use (our numba-compiled closed form, fitted into
the joint limits), the previous one (ur-analytic-ik's C++ solve, fitted into the limits in
Python), our older scalar closed form, and pybullet's numeric IK.

1000 seeded table-top targets, gripper pointing down. Run by hand:
``python bench/ik_speed.py``. The last line holds ratios measured side by side.
"""

from __future__ import annotations

import math
import subprocess
import sys
import time

import numpy as np
import pybullet as pb
import ur_analytic_ik

from studio.pose import Pose
from studio.sim.world import native_output_silenced
from studio.ur10.kinematics import (
    LOWER,
    UPPER,
    UR10Kinematics,
    fk_tool0,
    ik_tool0,
    ik_tool0_closed_form,
)
from studio.ur10.model import ARM_JOINTS, HOME_JOINTS, resolved_urdf

N = 1000


def previous_ik_tool0(m: np.ndarray, ref: tuple[float, ...]) -> list[tuple[float, ...]]:
    """The previous ``ik_tool0``, kept here for the side-by-side figure: the library's solve,
    then each angle fitted near ``ref`` and into the limits by a scalar Python loop."""
    out = []
    for raw in ur_analytic_ik.ur10.inverse_kinematics(m):
        q = []
        for a, r, lo, hi in zip(raw.tolist(), ref, LOWER, UPPER, strict=True):
            while r - a > math.pi:
                a += 2 * math.pi
            while a - r > math.pi:
                a -= 2 * math.pi
            a = a - 2 * math.pi if a > hi else a + 2 * math.pi if a < lo else a
            if not lo - 1e-9 <= a <= hi + 1e-9:
                break
            q.append(a)
        else:
            out.append(tuple(q))
    return out


def targets(n: int, seed: int = 0) -> list[Pose]:
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        r, a = rng.uniform(0.4, 1.0), rng.uniform(-np.pi, np.pi)
        yaw = rng.uniform(-np.pi, np.pi)
        p = Pose.from_xyz_yaw((r * np.cos(a), r * np.sin(a), rng.uniform(0.02, 0.4)), yaw)
        out.append(
            Pose(
                p.position,
                Pose((0, 0, 0), p.wxyz).compose(Pose((0, 0, 0), (0.0, 1.0, 0.0, 0.0))).wxyz,
            )
        )
    return out


#: Each timing loop runs this often and the fastest counts: on a loaded 2-core machine one
#: pass can lose a scheduler slice, and every row is measured the same way.
REPEATS = 5


def timed(solve, args: list) -> tuple[float, list]:
    """Seconds per call of the fastest of :data:`REPEATS` passes, and the answers."""
    best, out = float("inf"), []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        out = [solve(a) for a in args]
        best = min(best, (time.perf_counter() - t0) / len(args))
    return best, out


def bench_ours(kin: UR10Kinematics, goals: list[Pose]) -> tuple[float, list[float]]:
    dt, sols = timed(lambda g: kin.ik(g, HOME_JOINTS), goals)
    errs = [
        kin.fk(s.joints).distance(g)[0] if s.ok else float("inf")
        for s, g in zip(sols, goals, strict=True)
    ]
    return dt, errs


def bench_solver(solve, kin: UR10Kinematics, goals: list[Pose]) -> tuple[float, list[float]]:
    """One 8-solution solve per goal in the DH base frame; the error is the worst solution's."""
    mats = [kin._dh_world @ g.matrix() @ np.linalg.inv(kin._tcp) for g in goals]
    dt, sols = timed(solve, mats)
    errs = [
        max((float(np.abs(fk_tool0(s)[:3, 3] - m[:3, 3]).max()) for s in ss), default=float("inf"))
        for ss, m in zip(sols, mats, strict=True)
    ]
    return dt, errs


def bench_pybullet(kin: UR10Kinematics, goals: list[Pose], **kw) -> tuple[float, list[float]]:
    with native_output_silenced():
        cid = pb.connect(pb.DIRECT)
        rid = pb.loadURDF(str(resolved_urdf()), useFixedBase=True, physicsClientId=cid)
    n = pb.getNumJoints(rid, physicsClientId=cid)
    names = {pb.getJointInfo(rid, i, physicsClientId=cid)[1].decode(): i for i in range(n)}
    tcp = next(i for i in range(n) if pb.getJointInfo(rid, i, physicsClientId=cid)[12] == b"tcp")
    movable = [
        i for i in range(n) if pb.getJointInfo(rid, i, physicsClientId=cid)[2] != pb.JOINT_FIXED
    ]
    arm_idx = [movable.index(names[j]) for j in ARM_JOINTS]
    for j, q in zip(ARM_JOINTS, HOME_JOINTS, strict=True):
        pb.resetJointState(rid, names[j], q, physicsClientId=cid)
    sols = []
    t0 = time.perf_counter()
    for g in goals:
        w, x, y, z = g.wxyz
        sols.append(
            pb.calculateInverseKinematics(
                rid, tcp, g.position, [x, y, z, w], physicsClientId=cid, **kw
            )
        )
    dt = (time.perf_counter() - t0) / len(goals)
    pb.disconnect(cid)
    errs = [
        kin.fk([s[i] for i in arm_idx]).distance(g)[0] for s, g in zip(sols, goals, strict=True)
    ]
    return dt, errs


COLD_START = """
import time
t0 = time.perf_counter()
import studio.engine.session, studio.sim
from studio.pose import Pose
from studio.ur10.kinematics import UR10Kinematics
t1 = time.perf_counter()
UR10Kinematics().ik(Pose((0.6, 0.2, 0.3), (0.0, 1.0, 0.0, 0.0)))
t2 = time.perf_counter()
print(t1 - t0, t2 - t1)
"""


def cold_start() -> tuple[float, float]:
    """What a fresh studio process pays: importing the engine and the simulator (numba with
    them), then the first solve (numba's start-up and loading the cached machine code)."""
    out = subprocess.run([sys.executable, "-c", COLD_START], capture_output=True, text=True)
    imp, first = (float(v) for v in out.stdout.split())
    return imp, first


def main() -> None:
    kin = UR10Kinematics()
    goals = targets(N)
    kin.ik(goals[0])  # compiles once if the on-disk cache is stale, then every call is warm
    ik_tool0(np.eye(4))
    cold_start()  # the first fresh process may still write the cache
    imp, first = cold_start()
    rows = {
        "8 solutions: ur-analytic-ik raw": bench_solver(
            ur_analytic_ik.ur10.inverse_kinematics, kin, goals
        ),
        "8 solutions: compiled+limits (now)": bench_solver(
            lambda m: ik_tool0(m, HOME_JOINTS), kin, goals
        ),
        "8 solutions: lib+limits (previous)": bench_solver(
            lambda m: previous_ik_tool0(m, HOME_JOINTS), kin, goals
        ),
        "8 solutions: older closed form": bench_solver(
            lambda m: ik_tool0_closed_form(m, HOME_JOINTS), kin, goals
        ),
        "analytic (ours)": bench_ours(kin, goals),
        "pybullet default": bench_pybullet(kin, goals),
        "pybullet tuned (100 it, 1e-5)": bench_pybullet(
            kin, goals, maxNumIterations=100, residualThreshold=1e-5
        ),
    }
    print(f"{'IK':36s} {'us/solve':>10s} {'median err m':>14s} {'worst err m':>12s}")
    for name, (dt, errs) in rows.items():
        print(f"{name:36s} {dt * 1e6:10.1f} {np.median(errs):14.3e} {np.max(errs):12.3e}")
    print(f"a fresh process: engine import {imp:.2f} s, then its first solve {first:.2f} s")
    ours = rows["analytic (ours)"][0]
    new = rows["8 solutions: compiled+limits (now)"][0]
    previous = rows["8 solutions: lib+limits (previous)"][0]
    old = rows["8 solutions: older closed form"][0]
    print(
        f"ratios: ik_tool0 {new * 1e6:.1f} us/previous (lib+limits) {previous * 1e6:.1f} us "
        f"time {new / previous:.2f}, /lib raw {new / rows['8 solutions: ur-analytic-ik raw'][0]:.2f}, "
        f"/older closed form {new / old:.2f}, "
        f"ours/pybullet-default time {ours / rows['pybullet default'][0]:.2f}, "
        f"ours/pybullet-tuned time {ours / rows['pybullet tuned (100 it, 1e-5)'][0]:.2f}"
    )


if __name__ == "__main__":
    main()
