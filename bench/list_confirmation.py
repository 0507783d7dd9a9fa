""" "Put all the cubes in the box": the cost of confirming a list of n moves, n = 100 and 400.

Issue 22: each move was taught by a recursive call (a RecursionError near 500) and
hovered the arm over its object, each hover planning around every twin, so a list
cost n². Moves are now a loop and only the last hover is planned. This times the
answer that teaches all the moves (kinematic arm, CPU time) for 100 and 400 cubes
side by side and prints, last, the ratio of the cost per move (1.0: linear).
Run by hand: ``python bench/list_confirmation.py``.
"""

from __future__ import annotations

import time
import warnings

from studio.engine.session import Session
from studio.kinematic.robot import kinematic_cell
from studio.scene import scene_from_dict


def crowded(cubes: int) -> dict:
    twins = [
        {"id": f"c{i}", "name": "cube", "shape": "box", "size": [0.02, 0.02, 0.02],
         "position": [0.35 + 0.03 * (i % 20), -0.75 + 0.06 * (i // 20), 0.01]}
        for i in range(cubes)
    ]  # fmt: skip
    twins.append({"id": "box", "name": "box", "shape": "box", "size": [0.3, 0.3, 0.12],
                  "position": [-0.5, 0.5, 0.06], "container": True, "static": True})  # fmt: skip
    return {"format": "teachin-scene/1", "name": "crowded", "twins": twins}


def confirm_cost(cubes: int) -> float:
    """CPU seconds of the answers that teach every move of the list."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # cubes out of reach: only the dialogue is timed
        scene = scene_from_dict(crowded(cubes))
    session = Session(scene, kinematic_cell(scene), ghost_cell=kinematic_cell)
    try:
        session.say("put all the cubes in the box")
        t0 = time.process_time()
        for _ in range(4):  # the list, then the box once
            if session.dialogue_state != "Confirm" and session.program.listed is None:
                break
            session.confirm(True)
        spent = time.process_time() - t0
        program = session.program.program
        assert program is not None and len(program.steps) == cubes, "not every move was taught"
        return spent
    finally:
        session.cell.close()


def main() -> None:
    small, large = 100, 400
    confirm_cost(20)  # warm-up: first plans and imports are not the list's cost
    a, b = confirm_cost(small), confirm_cost(large)
    print(f"{small} cubes: {a:.2f} s CPU ({1000 * a / small:.2f} ms a move)")
    print(f"{large} cubes: {b:.2f} s CPU ({1000 * b / large:.2f} ms a move)")
    print(
        f"per-move cost, {large} vs {small} cubes: {(b / large) / (a / small):.2f}x (1.0 = linear)"
    )


if __name__ == "__main__":
    main()
