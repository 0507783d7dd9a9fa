"""The planner's search (#12): every path it returns is free at SEGMENT_STEP, the hub
roadmap gets out of the cabinet's over-the-shoulder branch, RRT-Connect bridges what the
roadmap knows, plans are repeatable, and numba loads only when something is checked."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from studio.motion import planner
from studio.motion.collision import SEGMENT_STEP, CollisionModel
from studio.motion.planner import plan_path
from studio.paths import SCENES_DIR
from studio.pose import Pose
from studio.scene import load_scene
from studio.ur10.kinematics import UR10Kinematics, travel_time
from studio.ur10.model import HOME_JOINTS

#: An over-the-shoulder reach into the cabinet (base turned half a turn, elbow down) and a
#: pose over the bin behind the wall on the usual branch: the elbow and the shoulder flip.
IN_CABINET = (3.12, -2.04, -1.55, -1.13, 1.57, 0.61)
OVER_BIN = (5.1, -1.45, 1.93, -2.05, -1.57, 0.07)


@pytest.fixture(scope="module")
def shelves() -> tuple[CollisionModel, UR10Kinematics]:
    scene = load_scene(SCENES_DIR / "shelves.json")
    kin = UR10Kinematics(scene.robot_base)
    return CollisionModel.of_cell(kin, scene, [(t, t.pose) for t in scene.twins]), kin


def _dense_free(model: CollisionModel, path: tuple) -> bool:
    """Every sample at SEGMENT_STEP, in one numpy-independent batch of single checks."""
    for a, b in zip(path[:-1], path[1:], strict=True):
        a, b = np.asarray(a), np.asarray(b)
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / SEGMENT_STEP)))
        for t in np.linspace(0.0, 1.0, n + 1):
            if model.hits(a + t * (b - a)) is not None:
                return False
    return True


def _pairs(model: CollisionModel, kin: UR10Kinematics, n: int) -> list[tuple]:
    """Gripper-down poses in the cabinet, over the bin, over the shelf, round the post."""
    rng = np.random.default_rng(7)
    regions = (
        ((0.80, 0.92), (-0.20, 0.12), (0.15, 0.35)),
        ((0.35, 0.50), (-0.70, -0.55), (0.20, 0.45)),
        ((0.40, 0.56), (0.45, 0.60), (0.36, 0.55)),
        ((0.55, 0.75), (-0.30, 0.30), (0.08, 0.40)),
    )
    qs, q = [tuple(HOME_JOINTS)], tuple(HOME_JOINTS)
    while len(qs) <= n:
        (x0, x1), (y0, y1), (z0, z1) = regions[len(qs) % len(regions)]
        xyz = (rng.uniform(x0, x1), rng.uniform(y0, y1), rng.uniform(z0, z1))
        free = [s for s in kin.ik(Pose(xyz, (0.0, 1.0, 0.0, 0.0)), q).solutions
                if model.hits(s) is None]  # fmt: skip
        if free:
            q = min(free, key=lambda s: travel_time(s, HOME_JOINTS))
            qs.append(q)
    return list(zip(qs[:-1], qs[1:], strict=True))


def test_every_planned_path_is_free_at_the_segment_step(shelves):
    """30 moves between the cabinet, the bin, the shelf and the post, most blocked on the
    straight line: each is planned, and every sample of its path at SEGMENT_STEP is free by
    the numpy check that names obstacles (not the compiled one the planner used)."""
    model, kin = shelves
    pairs = _pairs(model, kin, 30)
    blocked = 0
    for a, b in pairs:
        plan = plan_path(model, a, b)
        assert plan.ok, plan.reason
        assert plan.path[0] == tuple(a) and np.allclose(plan.path[-1], b)
        assert _dense_free(model, plan.path)
        blocked += plan.planned
    assert blocked >= 20


def test_the_roadmap_flips_the_arm_out_of_the_cabinet(shelves):
    """From the over-the-shoulder reach in the cabinet to over the bin: the three tuck paths
    are blocked, the hub roadmap (back off, stand up, turn) or its RRT bridge finds a way."""
    model, _ = shelves
    a, b = IN_CABINET, OVER_BIN
    assert model.hits(a) is None and model.hits(b) is None
    tuck_a, tuck_b = (a[0], *planner.TUCKED[1:]), (b[0], *planner.TUCKED[1:])
    for hubs in ([tuck_a, tuck_b], [tuck_a], [tuck_b]):
        assert not model.path_free([a, *hubs, b])
    plan = plan_path(model, a, b)
    assert plan.ok and plan.planned
    assert _dense_free(model, plan.path)


def test_a_roadmap_route_is_the_same_every_time(shelves):
    """The hub roadmap is deterministic: the same scene and move give the same route (what
    preview-then-run and the tests rely on; only the RRT bridge behind it is random)."""
    model, kin = shelves
    found = 0
    for a, b in _pairs(model, kin, 12):
        routes = []
        for _ in range(2):
            a, b = tuple(a), tuple(b)
            poses = planner._hub_poses(a, b) + planner._escapes(model.kin, a, b)
            nodes = np.array([a, b, *planner._usable(model, a, b, poses)])
            routes.append(planner._lazy_shortest_route(model, nodes, set(), set()))
        assert routes[0] == routes[1]
        found += routes[0] is not None
    assert found >= 6


def test_the_lazy_route_skips_a_blocked_edge():
    """A three-node roadmap whose direct edge is blocked: the route goes through the hub."""

    class Wall:
        def segment_free(self, a, b) -> bool:  # x of joint 0 may not cross 0.5 at joint 1 = 0
            return not (min(a[0], b[0]) < 0.5 < max(a[0], b[0]) and max(a[1], b[1]) < 0.5)

    nodes = np.array([[0.0, 0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0, 0], [0.5, 1.0, 0, 0, 0, 0]])
    free: set[tuple[int, int]] = set()
    blocked: set[tuple[int, int]] = set()
    route = planner._lazy_shortest_route(Wall(), nodes, free, blocked)  # type: ignore[arg-type]
    assert route == [tuple(nodes[0]), tuple(nodes[2]), tuple(nodes[1])]
    assert (0, 2) in free and (2, 1) in free and (0, 1) in blocked


def test_importing_the_studio_does_not_load_numba():
    """The compiled check loads at the first check, so commands that never plan start fast."""
    code = "import sys, studio.engine.session, studio.cli, studio.execution.skill; print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
