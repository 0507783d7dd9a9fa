"""How far apart the back ends run a planned move: simulator/Preview, RTDE and the export.

For every planned move (a path round an obstacle) of every graspable twin of
``scenes/shelves.json`` and ``scenes/storage.json``, taken from the studio's own
execution on the ideal arm, it compares:

- the **simulator** (and Preview, which draws the same timing): the via points with
  their corners rounded where collision-free, timed by TOPP-RA
  (:func:`studio.motion.timing.timed_path`, as :mod:`studio.motion.commands` runs it);
- **RTDE**: what ``RtdeRobot`` sends for that same command, recorded by the stand-in
  (``tests/ur_rtde_standin.py``): one ``moveJ`` through the via points with blend 0;
- the **export**: the ``movej`` via points the URScript program carries (``r`` = 0), parsed
  back from its text, and the joints pybullet reached at them running the program.

One plan each: the planner is randomised, so the moves are those the export itself
recorded, and the same command is handed to each back end (a back end that planned
again would find another path).

Printed: the via points RTDE and the export carry against the planner's (rad), the
largest distance of the simulator's rounded path from that polyline (the corners cut,
rad), and the durations (the simulator's against stopping at every via point, which is
what RTDE and the program do; a controller times its own ``moveJ``, so the RTDE and
export durations here are the studio's TOPP-RA timing of the stopped polyline).

Run by hand: ``python bench/trajectory_fidelity.py``. The last line holds the ratios.
"""

from __future__ import annotations

import re
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

from ur_rtde_standin import StandInController  # noqa: E402

from studio import __version__  # noqa: E402
from studio.execution.placement import pick_place_of  # noqa: E402
from studio.formats.taskfile import TaughtTask, task_from_json  # noqa: E402
from studio.kinematic import kinematic_cell  # noqa: E402
from studio.motion.timing import (  # noqa: E402
    acceleration_limits,
    timed_path,
    velocity_limits,
)
from studio.motion.trajectory import CONTROL_PERIOD, speed_fraction  # noqa: E402
from studio.paths import SCENES_DIR  # noqa: E402
from studio.robot import Command, Joints, run_to_completion  # noqa: E402
from studio.rtde.robot import RtdeRobot  # noqa: E402
from studio.scene import Scene, load_scene  # noqa: E402
from studio.sim.robot import sim_cell  # noqa: E402
from studio.ur10.kinematics import UR10Kinematics  # noqa: E402
from studio.urscript.dry_run import DryRun  # noqa: E402
from studio.urscript.emit import ExportOptions, Header, emit  # noqa: E402
from studio.urscript.parse import parse_script  # noqa: E402
from studio.urscript.recorded import Log, record_program  # noqa: E402

SCENES = ("shelves", "storage")
_MOVEJ = re.compile(r"movej\(\[([^\]]*)\].*via (\d+) of (\d+)")


def taught(scene: Scene, obj: str, dest: str) -> TaughtTask:
    doc = {
        "format": "teachin-task/1",
        "scene": {"name": scene.name, "hash": scene.content_hash},
        "parameters": {"object": {"value": obj}, "destination": {"value": dest}},
    }
    return task_from_json(doc, scene)


def exported(scene: Scene, task: TaughtTask) -> tuple[str, list[tuple[Joints, Command]]]:
    """The program text, and each planned move its export recorded with the joints it began at."""
    cell = kinematic_cell(scene)
    log = Log()
    program = record_program(cell, scene, pick_place_of(task.to_state(scene), cell.world), log)
    cell.close()
    header = Header("t", scene.name, scene.content_hash, __version__, "now")
    text = emit(program, UR10Kinematics(scene.robot_base), header, ExportOptions())
    steps = log.steps
    moves = [(a.joints, b.command) for a, b in zip(steps, steps[1:], strict=False)
             if b.command.kind == "move_joints" and b.command.via]  # fmt: skip
    return text, moves


def rtde_path(scene: Scene, start: Joints, cmd: Command) -> np.ndarray:
    """The moveJ path RtdeRobot sends for ``cmd`` from ``start``, as the stand-in recorded it."""
    ctl = StandInController(scene)
    ctl.arm.q = np.asarray(start, dtype=float)  # the stand-in's arm where the move begins
    robot = RtdeRobot(scene, "standin", ctl.interfaces, sleep=ctl.sleep, clock=lambda: ctl.now)
    res = run_to_completion(robot.cell, replace(cmd, id=f"{cmd.id}-rtde"), 1 / 30, timeout=120)
    assert res.status == "ok", res
    sent = [c for c in ctl.named("moveJ") if isinstance(c.args[0][0], list)]
    return np.array([e[:6] for e in sent[-1].args[0]])


def export_paths(text: str) -> list[np.ndarray]:
    """The via points of each planned path in the program (its end left out)."""
    paths: list[list[list[float]]] = []
    for line in text.splitlines():
        m = _MOVEJ.search(line)
        if m:
            if m.group(2) == "1":
                paths.append([])
            paths[-1].append([float(v) for v in m.group(1).split(",")])
    return [np.array(p) for p in paths]


def dry_run_via(scene: Scene, text: str) -> list[np.ndarray]:
    """The joints the pybullet arm reached at each planned path's via points, running the program."""
    cell = sim_cell(scene)
    try:
        cell.advance(0.5)
        dry = DryRun(parse_script(text), cell, scene)
        assert dry.run().status == "success"
    finally:
        cell.close()
    motions = [ln for ln in text.splitlines() if ln.strip().startswith(("movej(", "movel("))]
    out: list[list[Joints]] = []
    for q, line in zip(dry.arrived, motions, strict=False):
        if ": via 1 of" in line:
            out.append([])
        if ": via " in line:
            out[-1].append(q)
    return [np.array(p) for p in out]


def corner_cut(points: np.ndarray, samples: np.ndarray) -> float:
    """The largest distance of any sample from the polyline through ``points`` (rad)."""
    worst = 0.0
    for q in samples:
        best = np.inf
        for a, b in zip(points, points[1:], strict=False):
            d = b - a
            t = float(np.clip((q - a) @ d / max(float(d @ d), 1e-18), 0.0, 1.0))
            best = min(best, float(np.linalg.norm(q - (a + t * d))))
        worst = max(worst, best)
    return worst


def main() -> None:
    via_export, via_rtde, via_sim, cuts, ratios = [], [], [], [], []
    for name in SCENES:
        scene = load_scene(SCENES_DIR / f"{name}.json")
        dest = max((t for t in scene.twins if t.container), key=lambda t: t.size[0] * t.size[1])
        for twin in (t for t in scene.twins if t.graspable):
            text, moves = exported(scene, taught(scene, twin.id, dest.id))
            if not moves:
                continue
            carried, reached = export_paths(text), dry_run_via(scene, text)
            for i, (start, cmd) in enumerate(moves):
                via = np.array(cmd.via)
                via_export.append(float(np.abs(carried[i] - via).max()))
                via_sim.append(float(np.abs(reached[i] - via).max()))
                via_rtde.append(float(np.abs(rtde_path(scene, start, cmd)[:-1] - via).max()))
                points = np.vstack([start, *cmd.via, cmd.joints])
                f = speed_fraction(cmd.speed)
                v, a = velocity_limits(f), acceleration_limits(f)
                sim = timed_path(points, cmd.blend, v, a, CONTROL_PERIOD)
                stop = timed_path(points, 0.0, v, a, CONTROL_PERIOD)
                cuts.append(corner_cut(points, sim))
                ratios.append(len(sim) / len(stop))
                print(
                    f"{name} {twin.id} move {i + 1}: {len(via)} via point(s), blend {cmd.blend:.3f}; "
                    f"simulator {len(sim) * CONTROL_PERIOD:.2f} s, stopping at each "
                    f"{len(stop) * CONTROL_PERIOD:.2f} s; corner cut {cuts[-1]:.4f} rad"
                )
    print(
        f"{len(cuts)} planned moves, one plan each: the program carries the via points within "
        f"{max(via_export):.1e} rad, the stand-in received them within {max(via_rtde):.1e} rad, "
        f"pybullet running the program reached them within {max(via_sim):.1e} rad"
    )
    print(
        f"the simulator's rounded path off the RTDE/program polyline: max {max(cuts):.4f} rad, "
        f"median {float(np.median(cuts)):.4f} rad"
    )
    print(
        f"ratios: simulator/stopping duration median {float(np.median(ratios)):.2f} "
        f"(min {min(ratios):.2f}, max {max(ratios):.2f}), program_via/1mrad "
        f"{max(via_export) / 1e-3:.4f}, standin_via/1mrad {max(via_rtde) / 1e-3:.4f}, "
        f"pybullet_via/1mrad {max(via_sim) / 1e-3:.3f}, corner_cut/1mrad {max(cuts) / 1e-3:.1f}"
    )


if __name__ == "__main__":
    main()
