"""What Preview shows is what the URScript export carries, whatever ran before either.

Round the shelves, the cube and the bottle need the planner's RRT-Connect stage. OMPL
draws each new sampler's seed from one generator, so a plan depended on how many plans
the process had made before it: two exports of the same task, in one process, emitted
two different paths, and neither was the one Preview had drawn. The planner now seeds
OMPL from the query itself (``studio/motion/rrt.py``).
"""

from __future__ import annotations

import json

import pytest
from cells import new_session

from studio.kinematic import kinematic_cell
from studio.paths import SCENES_DIR
from studio.scene import Scene, load_scene
from studio.urscript.export import task_program
from studio.urscript.segments import PlannedMove

#: twins of shelves.json whose way to the tray is found by RRT-Connect
AROUND_THE_SHELVES = ("cube", "bottle")


def task_text(scene: Scene, obj: str, dest: str) -> str:
    return json.dumps(
        {
            "format": "teachin-task/1",
            "scene": {"name": scene.name, "hash": scene.content_hash},
            "parameters": {"object": {"value": obj}, "destination": {"value": dest}},
        }
    )


def rounded(via, goal) -> tuple:
    """Via points and goal to 0.1 mrad: what both sides must agree on."""
    return tuple(tuple(round(v, 4) for v in q) for q in via), tuple(round(v, 4) for v in goal)


def planned_moves(scene: Scene, session) -> list[tuple]:
    """The export's planned moves as (via points, goal), rounded to 0.1 mrad."""
    program = task_program(session.docs.taught_task(), scene, kinematic_cell)
    return [
        rounded(seg.via, seg.joints) for seg in program.segments if isinstance(seg, PlannedMove)
    ]


@pytest.mark.parametrize("obj", AROUND_THE_SHELVES)
def test_the_export_carries_the_path_preview_drew_and_the_same_every_time(obj):
    scene = load_scene(SCENES_DIR / "shelves.json")
    session = new_session(scene)
    try:
        session.import_task_text(task_text(scene, obj, "tray"))
        session.show_plan()
        preview = session.executor.preview
        assert preview is not None and preview.outcome.status == "success"
        drawn = [rounded(p.via, p.path[-1]) for p in preview.planned if p.planned]
        assert drawn, "this task must need the planner (else it tests nothing)"
        first = planned_moves(scene, session)
        assert first == planned_moves(scene, session)  # the same task, the same program
        assert first == drawn  # and it is the path Preview drew
    finally:
        session.cell.close()
