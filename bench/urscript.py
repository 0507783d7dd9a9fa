"""URScript export and dry run against the studio's own execution: the paper's task, a
task among the shelves (its program carries the planned path round them) and one in
the storage cell.

Prints: the export time (task file -> program text), the dry run's wall time on the
pybullet UR-10 beside the studio's own execution of the same task there, and the
evidence that the program does what was taught:

- joint targets: the joints the arm reaches after each motion, dry run against the
  studio's execution, both on the ideal kinematic arm (which ends every motion exactly
  on its target); goal <= 1e-6 rad. The release and the retreat are reported apart:
  the studio places by a guarded move until contact, the program by a move to the
  planned resting pose 2 mm above contact;
- the object's end position, dry run against studio, both in pybullet; goal <= 1 cm.

Run by hand: ``python bench/urscript.py``. The last line holds the ratios.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from studio import __version__
from studio.cli.export import dry_run_in_sim
from studio.execution.placement import pick_place_of
from studio.execution.skill import Execution, Outcome, run_blocking
from studio.formats.taskfile import TaughtTask, load_task, task_from_json
from studio.kinematic import kinematic_cell
from studio.paths import ROOT, SCENES_DIR
from studio.robot import Arm, ArmState, Cell, Command, CommandResult, Joints
from studio.scene import Scene, load_scene
from studio.sim.robot import sim_cell
from studio.ur10.kinematics import UR10Kinematics
from studio.urscript.dry_run import DryRun
from studio.urscript.emit import ExportOptions
from studio.urscript.export import export_urscript
from studio.urscript.parse import parse_script

TASK = ROOT / "tests" / "data" / "paper_task.json"
#: The paper's task in the open workbench, and one among the shelves (planned round them).
CASES = ("paper", "shelves:cube:bin", "storage:blue_cube:box")


class ArrivalLog:
    """An :class:`~studio.robot.Arm` that notes the joints where each motion command ended."""

    def __init__(self, arm: Arm) -> None:
        self.arm, self.arrived, self._motions = arm, [], set()
        self.arrived: list[Joints]

    @property
    def kinematics(self) -> UR10Kinematics:
        return self.arm.kinematics

    def submit(self, command: Command) -> str:
        cid = self.arm.submit(command)
        if command.kind in ("move", "move_joints"):
            self._motions.add(cid)
        return cid

    def result(self, command_id: str) -> CommandResult | None:
        res = self.arm.result(command_id)
        if res is not None and command_id in self._motions:
            self._motions.discard(command_id)
            self.arrived.append(self.arm.state().joints)
        return res

    def jog(self, joints: Joints) -> None:
        self.arm.jog(joints)

    def advance(self, seconds: float) -> None:
        self.arm.advance(seconds)

    def state(self) -> ArmState:
        return self.arm.state()

    def close(self) -> None:
        self.arm.close()


def taught(name: str) -> tuple[Scene, TaughtTask]:
    """A case's scene and task: the paper's task file, or a twin taught to a destination."""
    if name == "paper":
        return load_scene(), load_task(TASK)
    scene_name, obj, dest = name.split(":")
    scene = load_scene(SCENES_DIR / f"{scene_name}.json")
    doc = {
        "format": "teachin-task/1",
        "scene": {"name": scene.name, "hash": scene.content_hash},
        "parameters": {"object": {"value": obj}, "destination": {"value": dest}},
    }
    return scene, task_from_json(doc, scene)


def studio_run(cell: Cell, scene: Scene, taught_task: TaughtTask) -> tuple[Outcome, list[Joints]]:
    log = ArrivalLog(cell.arm)
    logged = Cell(log, cell.gripper, cell.world)
    task = pick_place_of(taught_task.to_state(scene), cell.world)
    return run_blocking(logged, Execution(logged, scene, task)), log.arrived


def dry_run(cell: Cell, scene: Scene, text: str) -> tuple[Outcome, list[Joints], float]:
    """The program's outcome, the joints after each motion that ends a studio motion (the
    via points of a planned path left out), and the wall time."""
    t0 = time.perf_counter()
    dry = DryRun(parse_script(text), cell, scene)
    out = dry.run()
    motions = [ln for ln in text.splitlines() if ln.strip().startswith(("movej(", "movel("))]
    ends = [q for q, ln in zip(dry.arrived, motions, strict=False) if ": via " not in ln]
    return out, ends, time.perf_counter() - t0


def measure(name: str, repeats: int) -> dict[str, float]:
    scene, task = taught(name)
    exports, checks = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        text = export_urscript(
            task, scene, ExportOptions(), "task.json", __version__, ideal_cell=kinematic_cell
        )
        exports.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        assert dry_run_in_sim(text, scene).status == "success"
        checks.append(time.perf_counter() - t0)
    # joint targets on the ideal arm
    studio_out, studio_q = studio_run(kinematic_cell(scene), scene, task)
    dry_out, dry_q, _ = dry_run(kinematic_cell(scene), scene, text)
    ours = np.array(dry_q[1:])  # the program's first movej is the start pose
    theirs = np.array(studio_q)
    n = len(theirs) - 2  # before the release (guarded move) and the retreat
    joint_diff = float(np.abs(ours[:n] - theirs[:n]).max())
    release_diff = float(np.abs(ours[n:] - theirs[n:]).max())
    # wall time and the object's end position in pybullet, alternating
    walls_studio, walls_dry, ends = [], [], []
    for _ in range(repeats):
        cell = sim_cell(scene)
        cell.advance(0.5)
        s_out, _ = studio_run(cell, scene, task)
        cell.close()
        cell = sim_cell(scene)
        cell.advance(0.5)
        d_out, _, wall = dry_run(cell, scene, text)
        cell.close()
        assert s_out.status == d_out.status == "success", (s_out, d_out)
        walls_studio.append(s_out.wall_seconds)
        walls_dry.append(wall)
        ends.append(float(np.linalg.norm(np.subtract(s_out.final_position, d_out.final_position))))
    export_ms = statistics.median(exports) * 1e3
    studio_s, dry_s = statistics.median(walls_studio), statistics.median(walls_dry)
    planned = text.count(": via 1 of")
    print(
        f"{name}: {studio_out.status} (studio), {dry_out.status} (dry run), "
        f"{len(text.splitlines())} lines, {planned} planned path(s)"
    )
    print(
        f"  export: median {export_ms:.1f} ms over {repeats}; "
        f"`studio export`'s pybullet check {statistics.median(checks):.3f} s"
    )
    print(f"  pybullet wall time: studio {studio_s:.3f} s, dry run {dry_s:.3f} s (median)")
    print(f"  joint targets, {n} motions up to the release: max |dq| = {joint_diff:.2e} rad")
    print(
        f"  release and retreat (guarded move vs resting pose): max |dq| = {release_diff:.2e} rad"
    )
    print(f"  object end position, dry run vs studio (pybullet): max {max(ends) * 100:.2f} cm")
    return {
        "dry_wall": dry_s / studio_s,
        "export_wall": export_ms / 1e3 / studio_s,
        "joints": joint_diff / 1e-6,
        "end": max(ends) / 0.01,
    }


def main(repeats: int = 3) -> None:
    ratios = {name: measure(name, repeats) for name in CASES}
    print(
        "ratios: "
        + ", ".join(
            f"{name.split(':')[0]} dry_run/studio_wall {r['dry_wall']:.2f} "
            f"export/studio_wall {r['export_wall']:.3f} joint_diff/1e-6 {r['joints']:.3f} "
            f"end_distance/1cm {r['end']:.3f}"
            for name, r in ratios.items()
        )
    )


if __name__ == "__main__":
    main()
