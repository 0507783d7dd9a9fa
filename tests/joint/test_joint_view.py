"""The joint-action mode on a real viser server (port 0), without a browser.

The hand gizmo is moved the way the browser moves it (its position changes on the
server), frames are advanced by hand, and the model, the arm's IK and the drawn nodes
are checked against each other.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import viser

from studio.joint import PersonPopulation
from studio.joint.view import JointActionMode
from studio.joint.view_cell import (
    HOVER_HEIGHT,
    PlotHistory,
    TableFrame,
    TcpFollower,
    urdf_configuration,
)
from studio.joint.view_scene import HAND_HEIGHT


@pytest.fixture(scope="module")
def server():
    srv = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    yield srv
    srv.stop()


@pytest.fixture()
def mode(server, scene):
    m = JointActionMode(server, scene, seed=3, root=f"/joint_{time.monotonic_ns()}")
    yield m
    m.close()


def tcp_error(m: JointActionMode) -> float:
    return float(np.linalg.norm(m.tcp_position() - m.tcp_goal()))


def test_table_frame_puts_the_robot_end_near_the_base_and_the_person_end_near_the_person(
    scene,
):
    from studio.joint import TaskConfig

    cfg = TaskConfig()
    frame = TableFrame.for_scene(scene, cfg)
    robot_rest, person_rest = (
        frame.to_world(cfg.rest_positions()[0]),
        frame.to_world(cfg.rest_positions()[1]),
    )
    assert robot_rest[0] < person_rest[0]  # the person stands on +x
    assert abs(robot_rest[1]) < 1e-9 and abs(person_rest[1]) < 1e-9  # centred on the base
    assert person_rest[0] == pytest.approx(scene.person_position[0] - 0.26, abs=0.01)
    for xy in [(0.3, 0.2), (1.1, 0.75), (0.0, 0.8)]:
        assert frame.to_model(frame.to_world(xy, 0.3)) == pytest.approx(xy, abs=1e-12)
    # a proper rotation, not a mirror: model +x then +y turn counter-clockwise in the world too
    ex = frame.to_world((1, 0)) - frame.to_world((0, 0))
    ey = frame.to_world((0, 1)) - frame.to_world((0, 0))
    assert ex[0] * ey[1] - ex[1] * ey[0] == pytest.approx(1.0)


def test_the_whole_spawn_area_is_reachable_gripper_down(scene):
    from studio.joint import TaskConfig

    cfg = TaskConfig()
    frame = TableFrame.for_scene(scene, cfg)
    follower = TcpFollower(scene.robot_base)
    m = cfg.spawn_margin
    for x in np.linspace(m, cfg.table_length - m, 14):
        for y in np.linspace(m, cfg.table_width - m, 9):
            goal = frame.to_world((x, y), HOVER_HEIGHT)
            assert follower.follow(goal).ok, (x, y, follower.last.reason)
            assert np.linalg.norm(follower.tcp_position() - goal) < 1e-6


def test_dragging_the_hand_moves_the_coactor_and_the_tcp_follows_the_robot(mode):
    assert mode.state().coactor == pytest.approx((0.12, 0.4))
    obj = np.array(mode.state().object)
    away = tuple(np.where(obj < (0.6, 0.4), (1.2, 0.8), (0.0, 0.0)))  # the far corner
    mode.hand_handle.position = (*away, HAND_HEIGHT)  # what a browser drag does
    mode.advance(0.1)
    assert mode.state().coactor == pytest.approx(away)
    start, worst, travelled = np.array(mode.state().robot), 0.0, 0.0
    for _ in range(240):  # 8 s at 30 frames/s: left alone, the robot fetches the object
        if mode.advance(1 / 30):
            worst = max(worst, tcp_error(mode))
            travelled = max(travelled, float(np.linalg.norm(mode.state().robot - start)))
    assert mode.state().time == pytest.approx(8.1, abs=1e-6)
    assert travelled > 0.1  # the arm really moved ...
    assert worst < 1e-3  # ... with its TCP on the model's robot position at every tick


def test_the_hand_can_grab_the_object_and_place_it_on_the_target(mode):
    st = mode.state()
    for _ in range(200):  # walk the hand to the object and wait for the grasp
        mode.hand_handle.position = (*st.object, HAND_HEIGHT)
        mode.advance(0.1)
        st = mode.state()
        if st.holder == "coactor" or st.phase == "wait":
            break
    if st.holder == "coactor":  # the robot may have been faster; then it is its pick-up
        assert mode.counters()["coactor_pickups"] == 1
        for _ in range(50):
            mode.hand_handle.position = (*st.target, HAND_HEIGHT)
            mode.advance(0.1)
            if mode.state().cycles:
                break
        assert mode.counters()["cycles"] == 1
    else:
        assert mode.counters()["robot_pickups"] == 1


def test_gizmo_and_model_clip_the_hand_to_the_table(mode):
    mode.hand_handle.position = (-0.4, 1.5, HAND_HEIGHT)
    mode.advance(0.1)
    assert mode.state().coactor == pytest.approx((0.0, 0.8))
    mode.scene_nodes.keep_hand_on_table()  # what letting go of the gizmo does
    assert tuple(mode.hand_handle.position) == pytest.approx((0.0, 0.8, HAND_HEIGHT))


def test_a_simulated_person_moves_the_hand_gizmo_and_cycles_complete(server, scene):
    person = PersonPopulation().draw(np.random.default_rng(5), "robot")
    m = JointActionMode(server, scene, seed=5, coactor=person, root="/joint_sim")
    try:
        worst = 0.0
        for _ in range(600):  # 60 s of the task
            m.advance(0.1)
            worst = max(worst, tcp_error(m))
        st, counts = m.state(), m.counters()
        assert tuple(m.hand_handle.position[:2]) == pytest.approx(st.coactor, abs=1e-5)
        assert counts["cycles"] >= 3
        assert counts["robot_pickups"] + counts["coactor_pickups"] >= counts["cycles"]
        assert worst < 1e-3
    finally:
        m.close()


def test_deactivate_pauses_with_state_kept_and_activate_resumes(mode):
    mode.hand_handle.position = (0.5, 0.6, HAND_HEIGHT)
    mode.activate()
    deadline = time.monotonic() + 5.0
    while mode.state().time < 0.5 and time.monotonic() < deadline:
        time.sleep(0.05)
    mode.deactivate()
    paused = mode.state()
    assert paused.time >= 0.5
    assert not mode.hand_handle.visible
    time.sleep(0.4)
    assert mode.state() == paused  # nothing ran while hidden
    mode.activate()
    assert mode.hand_handle.visible
    while mode.state().time <= paused.time and time.monotonic() < deadline + 5.0:
        time.sleep(0.05)
    resumed = mode.state()
    # resumes from where it was: no jump by the 0.4 s it spent hidden
    assert paused.time < resumed.time < paused.time + 0.35
    assert resumed.coactor == pytest.approx((0.5, 0.6))
    assert resumed.cycles >= paused.cycles


def test_real_time_thread_runs_at_wall_clock_speed(mode):
    mode.activate()
    time.sleep(1.5)
    mode.deactivate()
    # paced by the wall clock: never ahead of it (a loaded machine may leave it behind)
    assert 0.0 < mode.state().time <= 1.7


def test_reset_starts_over_and_clears_the_plots(mode):
    for _ in range(30):
        mode.advance(0.1)
    mode.reset()
    assert mode.state().time == 0.0
    assert mode.counters() == dict.fromkeys(mode.counters(), 0)


def test_plot_history_keeps_the_last_window(mode):
    history = PlotHistory(window=2.0, yaw=mode.frame.yaw)
    for _ in range(50):
        mode.advance(0.1)
        history.append(mode.state())
    t, x1, x2, phi, theta = history.columns()
    assert t[-1] == pytest.approx(5.0) and t[0] >= 3.0 - 1e-9
    assert len(t) == len(x1) == len(x2) == len(phi) == len(theta) in (20, 21)
    assert np.all(np.abs(phi) <= 1.5 * math.pi) and np.all(np.abs(theta - phi) <= math.pi + 1e-9)


def test_plotted_heading_is_continuous_and_holds_while_the_hand_stands_still(scene):
    """The robot returns home along the +-pi cut, then idles there: no flicker, no spin."""
    from studio.joint import JointTask

    task = JointTask.interactive(seed=0)
    history = PlotHistory(window=30.0, yaw=TableFrame.for_scene(scene, task.config).yaw)
    for _ in range(150):  # with seed 0 the robot passes, walks home and waits (15 s)
        task.step(0.1)
        history.append(task.state())
    t, _, _, phi, _ = history.columns()
    homing = (t > 4.4) & (t < 6.3)  # from the pass location straight home: heading ~ +-pi
    assert np.all(np.abs(np.diff(phi[homing])) < 0.2)
    assert abs(abs(np.mean(phi[homing])) - math.pi) < 0.1
    idle = t > 8.0  # home since about 6.3 s
    assert np.ptp(phi[idle]) < 1e-9


def test_urdf_configuration_closes_the_fingers_only_while_holding():
    arm = (0.1, -1.0, 1.0, -1.5, -1.5, 0.0)
    open_, closed = urdf_configuration(arm, False), urdf_configuration(arm, True)
    assert len(open_) == 7 and tuple(open_[:6]) == arm
    assert closed[6] < open_[6]
