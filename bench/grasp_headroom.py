"""The least headroom under a low shelf at which an object is picked and placed into the bin.

A low shelf as in ``scenes/shelves.json`` (a board on two side panels, open towards the
robot), one object standing on the bench under it at a given depth behind the board's
front edge, and the bin. For each object and depth the board is lowered centimetre by
centimetre (headroom = the board's underside less the object's top) while the pick into the
bin still succeeds on the kinematic arm (the grasp fitting and the planner decide there),
side by side: with the default grasp from above only (what the studio had), and with the
grasp fitted to the place. The least headroom fitted is then run again on pybullet, which
must succeed too with no contact of the arm, the gripper or the held object with the shelf.

Run by hand: ``python bench/grasp_headroom.py`` (a few minutes). The last line holds the
least headroom of every case, both ways, measured in this run.
"""

from __future__ import annotations

import argparse
import copy
import time
from typing import Any

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, Outcome, run_blocking
from studio.kinematic import kinematic_cell
from studio.scene import Scene, scene_from_dict

#: The shelf: board centre (x, y), size (x, y), the front edge faces -y (towards the robot).
SHELF_XY, BOARD = (0.48, 0.52), (0.36, 0.30)
OBJECTS = {
    "box": {"shape": "box", "size": [0.05, 0.05, 0.05], "mass": 0.1},
    "can": {"shape": "cylinder", "size": [0.06, 0.06, 0.1], "mass": 0.15},
}
DEPTHS = (0.05, 0.08, 0.12)
#: The highest headroom tried, metres.
TOP = 0.6


def shelf_scene(obj: str, depth: float, headroom: float) -> dict[str, Any]:
    """The document: bench, bin, the shelf whose underside is ``headroom`` over the object."""
    o = copy.deepcopy(OBJECTS[obj])
    under = o["size"][2] + headroom
    bx, by = SHELF_XY
    front = by - BOARD[1] / 2
    twins: list[dict[str, Any]] = [
        {"id": "item", "name": obj, **o, "position": [bx, front + depth, o["size"][2] / 2]},
        {"id": "shelf", "name": "shelf", "shape": "box", "size": [*BOARD, 0.02],
         "position": [bx, by, under + 0.01], "surface": True, "static": True},
        *({"id": f"side_{i}", "name": "shelf side", "shape": "box",
           "size": [0.02, BOARD[1], under], "position": [bx + s * (BOARD[0] / 2 - 0.01), by,
                                                        under / 2], "static": True}
          for i, s in enumerate((-1, 1))),
        {"id": "bin", "name": "bin", "shape": "box", "size": [0.3, 0.22, 0.12],
         "position": [0.42, -0.62, 0.06], "container": True, "static": True, "mass": 2.0},
        {"id": "bench", "name": "bench", "shape": "box", "size": [1.6, 1.8, 0.04],
         "position": [0.6, 0.0, -0.02], "surface": True, "static": True},
    ]  # fmt: skip
    return {"format": "teachin-scene/1", "name": "headroom", "twins": twins}


def pick(scene: Scene, physics: bool, above_only: bool = False) -> tuple[Outcome, set[str]]:
    """The pick into the bin; on pybullet also every contact with the shelf or its sides.
    ``above_only``: the default grasp from above, checked but never swapped (as a taught one)."""
    task = PickPlace.with_defaults(scene, "item", "bin", taught_grasp=above_only)
    if not physics:
        cell = kinematic_cell(scene)
        return run_blocking(cell, Execution(cell, scene, task)), set()
    from studio.sim.robot import SimRobot

    robot = SimRobot(scene)
    w, contacts = robot.world, set()
    shelf = {w.bodies[t].body: t for t in ("shelf", "side_0", "side_1")}
    try:
        ex = Execution(robot.cell, scene, task)
        ex.start()
        t = 0.0
        while (out := ex.poll()) is None and t < 60:
            robot.cell.advance(1 / 120)
            t += 1 / 120
            for body in (w.robot, w.bodies["item"].body):
                contacts |= {shelf[cp[2]] for cp in w.contacts(body) if cp[2] in shelf}
        return out or ex.abort("error", "timed out"), contacts
    finally:
        robot.close()


def least_headroom(obj: str, depth: float, above_only: bool = False) -> tuple[float | None, str]:
    """The lowest headroom (centimetre steps, from ``TOP`` down) the kinematic pick still
    succeeds at, and why it fails below."""
    best, note = None, ""
    for cm in range(int(TOP * 100), 0, -1):
        scene = scene_from_dict(shelf_scene(obj, depth, cm / 100))
        out, _ = pick(scene, physics=False, above_only=above_only)
        if out.status != "success":
            note = out.message
            break
        best = cm / 100
    return best, note


def main() -> None:
    argparse.ArgumentParser(description=__doc__).parse_args()
    figures = []
    for obj in OBJECTS:
        for depth in DEPTHS:
            t0 = time.perf_counter()
            above, _ = least_headroom(obj, depth, above_only=True)
            h, why = least_headroom(obj, depth)
            line = f"{obj} {depth * 100:.0f} cm under the board: from above only " + (
                f"{above * 100:.0f} cm; " if above else f"never up to {TOP * 100:.0f} cm; "
            )
            if h is None:
                print(line + f"fitted never ({why})")
                figures.append(f"{obj}@{depth * 100:.0f}cm {_cm(above)}→none")
                continue
            out, touched = pick(scene_from_dict(shelf_scene(obj, depth, h)), physics=True)
            ok = out.status == "success" and not touched
            print(
                line + f"fitted {h * 100:.0f} cm (kinematic), pybullet there: {out.status}"
                f"{' touching ' + ','.join(sorted(touched)) if touched else ''}; "
                f"below it: {why} [{time.perf_counter() - t0:.0f} s]"
            )
            ratio = f" ({above / h:.1f}× less)" if above else ""
            sim = "" if ok else " (sim ✘)"
            figures.append(f"{obj}@{depth * 100:.0f}cm {_cm(above)}→{_cm(h)}{ratio}{sim}")
    print("least headroom, from above only → fitted: " + "; ".join(figures))


def _cm(h: float | None) -> str:
    return "none" if h is None else f"{h * 100:.0f} cm"


if __name__ == "__main__":
    main()
