"""Planned moves timed by TOPP-RA along their rounded corners: within the UR-10's joint
velocity and acceleration limits, at rest at both ends, near every via point, still free;
a straight move keeps its min-jerk timing."""

from __future__ import annotations

import json

import numpy as np
import pytest

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.kinematic import kinematic_cell
from studio.motion.collision import CollisionModel
from studio.motion.timing import (
    BLEND,
    acceleration_limits,
    blend_samples,
    collision_free_blend,
    pieces,
    timed_path,
    velocity_limits,
)
from studio.motion.trajectory import CONTROL_PERIOD, speed_fraction, speed_limits, trajectory
from studio.paths import SCENES_DIR
from studio.robot import Cell, Command, Joints
from studio.scene import load_scene, scene_from_dict
from studio.ur10.limits import JOINT_ACCELERATION_LIMITS, JOINT_SPEED_LIMITS
from studio.ur10.model import HOME_JOINTS

SHELVES = SCENES_DIR / "shelves.json"


@pytest.fixture(scope="module")
def planned() -> list[tuple[Joints, ...]]:
    """The planner's own paths (with via points) for two shelves picks on the kinematic arm."""
    scene = load_scene(SHELVES)
    paths = []
    for obj in ("cube", "shelf_box"):
        cell = kinematic_cell(scene)
        ex = Execution(cell, scene, PickPlace.with_defaults(scene, obj, "bin"))
        assert run_blocking(cell, ex).status == "success"
        paths += [p.path for p in ex.planned if len(p.path) > 2]
    assert max(len(p) for p in paths) >= 4  # a path with several via points is among them
    return paths


def _followed(cell: Cell, cmd: Command) -> np.ndarray:
    """The arm's joints at every control period while it runs ``cmd``, its start first."""
    rows = [np.asarray(cell.state().joints)]
    cid = cell.submit(cmd)
    while cell.result(cid) is None:
        cell.advance(CONTROL_PERIOD)
        rows.append(np.asarray(cell.state().joints))
    assert cell.result(cid).status == "ok"
    return np.asarray(rows)


def _fine(path: tuple[Joints, ...], step: float = 0.005) -> np.ndarray:
    """The planned polyline itself at about the density the arm runs it (the planner checks it
    every 0.03 rad: a graze between its checks is the planner's, not the rounding's)."""
    out = []
    for a, b in zip(np.asarray(path[:-1]), np.asarray(path[1:]), strict=True):
        n = max(1, int(np.ceil(np.max(np.abs(b - a)) / step)))
        out += [a + (b - a) * i / n for i in range(n + 1)]
    return np.asarray(out)


def _at(cell: Cell, q: Joints) -> None:
    _followed(cell, Command("move_joints", joints=q))


def test_a_planned_move_keeps_the_limits_rests_at_both_ends_and_passes_its_via_points(planned):
    scene = load_scene(SHELVES)
    model = CollisionModel.of_cell(
        kinematic_cell(scene).arm.kinematics, scene, [(t, t.pose) for t in scene.twins]
    )
    cell = kinematic_cell(scene)
    fraction = speed_fraction(1.0)
    v_max, a_max = velocity_limits(fraction), acceleration_limits(fraction)
    assert np.all(v_max <= JOINT_SPEED_LIMITS) and np.all(a_max <= JOINT_ACCELERATION_LIMITS)
    for path in planned:
        _at(cell, path[0])
        blend = collision_free_blend(model, path) if model.path_free(path) else BLEND
        q = _followed(cell, Command("move_joints", joints=path[-1], via=path[1:-1], blend=blend))
        vel = np.diff(q, axis=0) / CONTROL_PERIOD
        acc = np.diff(q, n=2, axis=0) / CONTROL_PERIOD**2
        assert np.all(np.abs(vel) <= v_max * (1 + 1e-6)), np.max(np.abs(vel) / v_max)
        assert np.all(np.abs(acc) <= a_max * (1 + 1e-6)), np.max(np.abs(acc) / a_max)
        # from rest and to rest: the first and the last step are one step of acceleration
        assert np.all(np.abs(vel[0]) <= a_max * CONTROL_PERIOD * 1.01)
        assert np.all(np.abs(vel[-1]) <= a_max * CONTROL_PERIOD * 1.01)
        assert q[-1] == pytest.approx(path[-1], abs=1e-9)
        near = blend / 2 + float(np.max(v_max)) * CONTROL_PERIOD
        for via in path[1:-1]:
            assert np.min(np.linalg.norm(q - np.asarray(via), axis=1)) <= near
        if bool(np.all(model.free(_fine(path)))):  # the rounding added no contact
            assert bool(np.all(model.free(q)))


def test_corners_are_rounded_where_that_is_free_and_it_is_faster(planned):
    """The shelves paths round their corners by the full blend (nothing is that close); a path
    is never timed slower than stopping at every via point, and over the picks' paths rounding
    is quicker."""
    scene = load_scene(SHELVES)
    model = CollisionModel.of_cell(
        kinematic_cell(scene).arm.kinematics, scene, [(t, t.pose) for t in scene.twins]
    )
    v, a = velocity_limits(speed_fraction(1.0)), acceleration_limits(speed_fraction(1.0))
    steps = {"rounded": 0, "stopping": 0}
    for path in planned:
        if not model.path_free(path):
            continue
        assert collision_free_blend(model, path) == BLEND
        points = np.asarray(path)
        rounded = timed_path(points, BLEND, v, a, CONTROL_PERIOD)
        stopping = timed_path(points, 0.0, v, a, CONTROL_PERIOD)
        assert len(rounded) <= len(stopping)  # never slower: the quicker of the two is run
        steps["rounded"] += len(rounded)
        steps["stopping"] += len(stopping)
        for via in path[1:-1]:  # stopping passes through each via point exactly
            assert np.min(np.linalg.norm(stopping - np.asarray(via), axis=1)) < 1e-9
    assert steps["rounded"] < steps["stopping"]  # over the picks' paths, rounding gains


def test_a_move_without_via_points_keeps_its_min_jerk_timing():
    """A straight joint move is today's min-jerk motion, set-point for set-point."""
    cell = kinematic_cell(load_scene(SCENES_DIR / "workbench.json"))
    start = np.asarray(cell.state().joints)
    goal = tuple(start + np.array([0.6, -0.3, 0.4, 0.2, -0.1, 0.5]))
    q = _followed(cell, Command("move_joints", joints=goal, speed=0.6))
    expected = trajectory(start, [np.asarray(goal)], speed_limits(0.6), CONTROL_PERIOD)
    assert q[1:] == pytest.approx(expected, abs=1e-12)


def test_a_rounding_that_would_touch_something_is_made_smaller_and_then_still_free():
    """A peg inside the corner of a base-then-elbow path: the straight path misses it, the
    0.8 and 0.4 rad roundings cut into it, so 0.2 is chosen, and the arm running the move
    with that rounding touches nothing; stopped at the via point it passes through it."""
    data = json.loads((SCENES_DIR / "workbench.json").read_text())
    peg = {"id": "peg", "name": "peg", "shape": "box", "size": [0.06, 0.06, 0.06],
           "position": [0.633, 0.103, 0.628], "static": True, "graspable": False}  # fmt: skip
    scene = scene_from_dict({**data, "twins": [*data["twins"], peg]})
    cell = kinematic_cell(scene)
    model = CollisionModel.of_cell(cell.arm.kinematics, scene, [(t, t.pose) for t in scene.twins])
    via = tuple(HOME_JOINTS)
    start, goal = (via[0] - 1.7, *via[1:]), (*via[:2], via[2] - 1.7, *via[3:])
    path = (start, via, goal)
    assert model.path_free(path)
    chosen = collision_free_blend(model, path, blend=0.8)
    assert chosen == pytest.approx(0.2)
    for blend, free in ((0.8, False), (0.4, False), (chosen, True)):
        corners = [c for p in pieces(np.asarray(path), blend) for c in blend_samples(p)]
        assert bool(np.all(model.free(np.vstack(corners)))) is free
    _at(cell, start)
    q = _followed(cell, Command("move_joints", joints=goal, via=(via,), blend=chosen))
    assert bool(np.all(model.free(_fine(path)))) and bool(np.all(model.free(q)))
    _at(cell, start)
    q = _followed(cell, Command("move_joints", joints=goal, via=(via,), blend=0.0))
    assert np.min(np.linalg.norm(q - np.asarray(via), axis=1)) < 1e-9


def test_the_rounding_goes_over_the_wire_and_bad_values_are_refused():
    """teachin-mqtt/1 carries a planned move's ``blend`` (schema-checked); one outside 0-1 rad
    is refused before it reaches an arm."""
    from studio.remote.protocol import PayloadError, command_body, command_from, decode, encode

    cmd = Command("move_joints", joints=(0.1,) * 6, via=((0.2,) * 6,), blend=0.15)
    back = command_from(decode("command", encode(command_body(cmd, "w1", "studio"), seq=1)))
    assert back.blend == 0.15 and back.via == cmd.via
    bad = command_body(Command("move_joints", joints=(0.1,) * 6, blend=-0.5), "w2", "studio")
    with pytest.raises(PayloadError):
        decode("command", encode(bad, seq=2))
