""" "Put all the cubes in the box" with 499 cubes (issue 22, defect 3).

Each move was taught by a recursive call (``session._next_move`` into
``intents.handle`` and back), so 499 cubes were a RecursionError: a traceback in
``studio run``, a half-applied teaching in ``studio serve``. Moves are now taught
in a loop; the list confirmation is one pass over the moves.
"""

from __future__ import annotations

import sys

import pytest
from cells import new_session

from studio.dialogue.language import MAX_MOVES
from studio.scene import MAX_TWINS, scene_from_dict

CUBES = MAX_TWINS - 1


def crowded_scene():
    """499 small cubes on a grid in front of the arm, and a box: the 500-twin cap."""
    twins = [
        {"id": f"c{i}", "name": "cube", "shape": "box", "size": [0.02, 0.02, 0.02],
         "position": [0.35 + 0.03 * (i % 20), -0.75 + 0.06 * (i // 20), 0.01]}
        for i in range(CUBES)
    ]  # fmt: skip
    twins.append(
        {"id": "box", "name": "box", "shape": "box", "size": [0.3, 0.3, 0.12],
         "position": [-0.5, 0.5, 0.06], "container": True, "static": True}
    )  # fmt: skip
    return scene_from_dict({"format": "teachin-scene/1", "name": "crowded", "twins": twins})


@pytest.fixture(scope="module")
def crowded():
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # some cubes are out of reach: only the dialogue is tested
        return crowded_scene()


def test_all_499_cubes_are_taught_by_a_loop_not_recursion(crowded):
    session = new_session(crowded)
    hovers = []  # each hover plans around all 500 twins: one per move made the list n²
    real_hover = session.executor.hover
    session.executor.hover = lambda p, v: (hovers.append(v), real_hover(p, v))
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(400)  # a recursion per move could not pass 499 moves under this
    try:
        session.say("put all the cubes in the box")
        assert session.program.listed is not None and len(session.program.listed) == CUBES
        session.confirm(True)  # the list
        hovers.clear()
        answers = 0
        while session.dialogue_state == "Confirm" and answers < 5:
            session.confirm(True)  # "Should it go into the box?": asked once for the program
            answers += 1
    finally:
        sys.setrecursionlimit(limit)
        session.cell.close()
    assert session.program.program is not None
    assert len(session.program.program.steps) == CUBES
    assert len(hovers) <= 2 * (answers + 1), len(hovers)  # per answer, not per move
    assert not any("error" in t.text.lower() for t in session.transcript if t.who == "robot")


def test_one_sentence_expands_to_at_most_the_twin_cap():
    assert MAX_MOVES <= MAX_TWINS
