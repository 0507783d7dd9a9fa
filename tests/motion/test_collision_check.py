"""The compiled collision check (studio/motion/collision_kernel.py) answers exactly as the
numpy formulation that names what a configuration hits, state by state and along edges."""

from __future__ import annotations

import math

import numpy as np
import pytest

from studio.motion.collision import SEGMENT_STEP, CollisionModel
from studio.paths import SCENES_DIR
from studio.scene import load_scene
from studio.ur10.kinematics import UR10Kinematics


def _model(scene_name: str, held: bool = False) -> CollisionModel:
    scene = load_scene(SCENES_DIR / f"{scene_name}.json")
    kin = UR10Kinematics(scene.robot_base)
    poses = [(t, t.pose) for t in scene.twins]
    if not held:
        return CollisionModel.of_cell(kin, scene, poses)
    from studio.pose import Pose

    obj = next(t for t in scene.twins if not t.static)
    return CollisionModel.of_cell(kin, scene, poses, (obj, Pose((0.0, 0.0, 0.02), (1, 0, 0, 0))))


def _random_states(n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-math.pi, math.pi, (n, 6))
    qs[:, 1] = rng.uniform(-math.pi, 0.0, n)
    return qs


@pytest.mark.parametrize(
    "scene_name, held", [("shelves", False), ("shelves", True), ("kitchen", False)]
)
def test_the_compiled_check_agrees_with_the_numpy_one(scene_name, held):
    """1500 random states: free() (compiled, broad phase, early exit) is True exactly where
    hits() (numpy, every sphere against every box) finds nothing; both kinds occur."""
    model = _model(scene_name, held)
    qs = _random_states(1500, 3)
    free = model.free(qs)
    named = np.array([model.hits(q) is None for q in qs])
    assert 100 < free.sum() < len(qs) - 100
    assert np.array_equal(free, named)


def test_an_edge_is_free_exactly_when_every_sample_is():
    """segment_free/path_free visit the samples coarse to fine and stop early; the answer is
    the one of checking all of linspace(0, 1, n + 1) at SEGMENT_STEP."""
    model = _model("shelves")
    qs = _random_states(2400, 4)
    qs = qs[model.free(qs)]
    blocked = 0
    for k, (a, b) in enumerate(zip(qs[:-1], qs[1:], strict=True)):
        b = a + (b - a) * (0.2 if k % 2 else 1.0)  # short and long edges, some free, some not
        n = max(1, math.ceil(float(np.max(np.abs(b - a))) / SEGMENT_STEP))
        dense = bool(model.free(a + np.outer(np.linspace(0.0, 1.0, n + 1), b - a)).all())
        assert model.segment_free(a, b) == dense
        blocked += not dense
    assert 10 < blocked < len(qs) - 20
    path = [qs[0], qs[0] + 0.01, qs[0] + 0.02]
    assert model.path_free(path) == (
        model.segment_free(path[0], path[1]) and model.segment_free(path[1], path[2])
    )


def test_a_cell_without_obstacles_only_checks_the_arm_itself():
    scene = load_scene(SCENES_DIR / "workbench.json")
    kin = UR10Kinematics(scene.robot_base)
    model = CollisionModel(kin, [])
    qs = _random_states(300, 5)
    assert np.array_equal(model.free(qs), np.array([model.hits(q) is None for q in qs]))
