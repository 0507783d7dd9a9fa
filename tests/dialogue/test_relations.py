"""The registry of relations: one entry per relation, its words, its test and its spot.

A relation the studio does not ship is added here to a registry of the test's own, with one
entry and nothing else, and is then read, grounded and placed like the shipped ones.
"""

from __future__ import annotations

import pytest
from cells import new_session

from studio.dialogue.grounding import Grounder
from studio.dialogue.language import LanguageModel
from studio.dialogue.lexicon import phrases
from studio.dialogue.relations import REGISTRY, Anchor, Registry, Relation
from studio.formats.taskfile import SurfacePoint
from studio.paths import ROOT
from studio.pose import Pose, Vec3
from studio.scene import load_scene
from studio.task.model import Param


def _in_line(g: Grounder, _twin: str, p: Vec3, a: Anchor, _part: str | None) -> bool:
    """Straight ahead of or behind the landmark, as the person sees it."""
    return abs(g.leftness(p) - g.leftness(a.position)) < 0.04


IN_LINE = Relation("in_line_with", phrases("in line with", "lined up with"), fits=_in_line)


@pytest.fixture(scope="module")
def bench_scene():
    return load_scene(ROOT / "scenes" / "workbench.json")


def test_each_relation_is_one_entry_with_its_words():
    names = [e.name for e in REGISTRY.entries]
    assert len(names) == len(set(names))
    for name in ("left_of", "right_of", "near", "far", "behind", "in_front_of", "under", "in"):
        assert REGISTRY.get(name) is not None and REGISTRY.get(name).arity == 1
    assert REGISTRY.get("between").arity == 2
    assert REGISTRY.extremes["leftmost"] == "left" and REGISTRY.get("middle").arity == 0
    assert dict(REGISTRY.relations)[("to", "the", "right", "of")] == "right_of"
    with pytest.raises(ValueError, match="registered twice"):
        REGISTRY.with_entry(Relation("near", phrases("by")))


def test_a_new_relation_is_one_entry_in_a_registry_of_its_own(bench_scene):
    model = LanguageModel(bench_scene, REGISTRY.with_entry(IN_LINE))
    # the red cube straight in front of the ball, the blue cube well to its side
    ahead = {"red_cube": (0.45, -0.05, 0.025)}
    u = model.understand("pick up the cube in line with the ball", ahead)
    assert u.object is not None and u.object.best == "red_cube"
    assert u.object.description.relation == "in_line_with"
    ahead = {"blue_cube": (0.45, -0.06, 0.025)}
    assert (
        model.understand("take the cube lined up with the ball", ahead).object.best == "blue_cube"
    )
    # the shipped registry does not know it: the words are no relation there
    plain = LanguageModel(bench_scene).understand("pick up the cube in line with the ball", ahead)
    assert plain.object is None or plain.object.description.relation != "in_line_with"


def test_a_registry_with_one_entry_reads_only_that_relation(bench_scene):
    only = Registry((IN_LINE,))
    model = LanguageModel(bench_scene, only)
    u = model.understand(
        "pick up the cube in line with the ball", {"red_cube": (0.45, -0.05, 0.025)}
    )
    assert u.object.best == "red_cube"
    assert model.understand("the cube left of the ball").object.description.relation is None


def spot_taught(scene, said: str) -> tuple[float, float, float]:  # noqa: ANN001
    """Where on the table the red ball is taught to go (world frame), confirming all."""
    s = new_session(scene)
    try:
        s.say(said)
        while s.dialogue_state == "Confirm":
            s.confirm(True)
        dest = s.state.memory[Param.D]
        assert isinstance(dest, SurfacePoint) and dest.twin == "table"
        return s.cell.world.pose_of("table").compose(Pose(dest.point)).position
    finally:
        s.cell.close()


DUCK = (0.78, 0.2)  # where scenes/workbench.json puts it


@pytest.mark.parametrize(("side", "sign"), [("right", 1.0), ("left", -1.0), ("behind", 0.0)])
def test_a_relation_as_destination_is_a_spot_on_that_side(bench_scene, side, sign):
    """The person stands at +x facing the robot: their left is world -y, their right +y, and
    behind the duck is further from them (-x). The spot is beside the landmark on the side
    named, on the table it stands on, not the landmark itself."""
    said = f"put the red ball {'behind' if side == 'behind' else f'to the {side} of'} the duck"
    x, y, _ = spot_taught(bench_scene, said)
    if sign:
        assert (y - DUCK[1]) * sign > 0.03
    else:
        assert x < DUCK[0] - 0.03


def test_a_spot_beside_a_landmark_takes_the_robots_view_when_asked(bench_scene):
    """'to the left of the duck, seen from you' is the robot's left: the person's right (+y)."""
    _, y, _ = spot_taught(bench_scene, "put the red ball to the left of the duck, seen from you")
    assert y > DUCK[1] + 0.03
