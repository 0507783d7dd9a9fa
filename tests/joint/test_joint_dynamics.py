"""Action-selection cubic and steering dynamics of the joint pick-and-place model."""

from __future__ import annotations

import numpy as np
import pytest

from studio.joint import dynamics as dyn
from studio.joint.dynamics import SWITCH_ALPHA, SteeringParams, fixed_points


def test_switch_alpha_is_the_fold_of_the_cubic() -> None:
    assert SWITCH_ALPHA == pytest.approx(2 / (3 * np.sqrt(3)))
    # at the fold the rate and its slope vanish together at x = 1/sqrt(3)
    x = 1 / np.sqrt(3)
    assert dyn.selection_rate(x, SWITCH_ALPHA) == pytest.approx(0.0, abs=1e-12)
    assert 1 - 3 * x * x == pytest.approx(0.0, abs=1e-12)


def test_fixed_points_at_zero_alpha_are_two_attractors_around_a_repeller() -> None:
    points = fixed_points(0.0)
    assert [round(x, 9) for x, _ in points] == [-1.0, 0.0, 1.0]
    assert [stable for _, stable in points] == [True, False, True]
    for x, _ in points:
        assert dyn.selection_rate(x, 0.0) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_number_of_fixed_points_changes_at_the_switch_points(sign: float) -> None:
    assert len(fixed_points(sign * (SWITCH_ALPHA - 1e-3))) == 3
    beyond = fixed_points(sign * (SWITCH_ALPHA + 1e-3))
    assert len(beyond) == 1
    ((x, stable),) = beyond
    assert stable
    # a positive alpha ("I am relatively farther") leaves only "let the other do it"
    assert np.sign(x) == -sign


def _sweep(alphas: np.ndarray, x0: float, dt: float = 0.05, settle: int = 200) -> np.ndarray:
    """Quasi-static sweep: let x settle at each alpha, return x after each."""
    x, out = x0, []
    for alpha in alphas:
        for _ in range(settle):
            x = float(dyn.step_selection(x, alpha, dt))
        out.append(x)
    return np.array(out)


def _first_flip(alphas: np.ndarray, xs: np.ndarray) -> float:
    flips = np.flatnonzero(np.diff(np.sign(xs)) != 0)
    assert flips.size == 1, "exactly one switch expected in a sweep"
    return float(alphas[flips[0] + 1])


def test_sweeping_alpha_up_and_down_traces_a_hysteresis_loop() -> None:
    up = np.linspace(-0.8, 0.8, 321)
    down = up[::-1]
    x_up = _sweep(up, x0=1.3)
    x_down = _sweep(down, x0=x_up[-1])
    switch_up, switch_down = _first_flip(up, x_up), _first_flip(down, x_down)
    # the jump comes at the fold, never before, a little after (slow passage near it)
    assert SWITCH_ALPHA - 0.006 <= switch_up <= SWITCH_ALPHA + 0.03
    assert -SWITCH_ALPHA - 0.03 <= switch_down <= -SWITCH_ALPHA + 0.006
    # inside the bistable band the state depends on the sweep's history
    middle = np.abs(up) < 0.3
    assert np.all(x_up[middle] > 0) and np.all(x_down[::-1][middle] < 0)


def test_alpha_sign_convention_robot_farther_means_coactor_acts() -> None:
    alpha = dyn.affordance_alpha(0.6, 0.8, 0.2, 0.8, sigma=3.0, delta=0.0)
    assert alpha == pytest.approx(1.5)
    x = _sweep(np.full(1, alpha), x0=0.9)[-1]
    assert x < -1.0
    # reach normalises: the same distance is "nearer" for a longer arm
    assert dyn.affordance_alpha(0.4, 1.0, 0.4, 0.5, 1.0, 0.0) < 0


def test_noise_scales_with_sqrt_dt() -> None:
    # pure diffusion part at alpha chosen so the drift vanishes at x = 0
    a = dyn.step_selection(0.0, 0.0, 0.04, noise=0.5, xi=1.0)
    b = dyn.step_selection(0.0, 0.0, 0.01, noise=0.5, xi=1.0)
    assert a == pytest.approx(2 * b)


def test_wrap_angle_takes_the_short_way() -> None:
    assert dyn.wrap_angle(3 * np.pi / 2) == pytest.approx(-np.pi / 2)
    assert dyn.wrap_angle(-3 * np.pi / 2) == pytest.approx(np.pi / 2)
    assert dyn.wrap_angle(np.pi) == pytest.approx(np.pi)


def test_heading_settles_on_a_fixed_goal_without_wild_overshoot() -> None:
    p = SteeringParams()
    dt, theta, phi, dphi = 0.1, 0.3, 0.3 + np.pi / 2, 0.0
    errors = []
    for _ in range(40):
        acc = dyn.heading_accel(phi, dphi, theta, 0.3, p.damping, p.stiffness, p.decay, p.c2)
        dphi += dt * float(acc)
        phi += dt * dphi
        errors.append(float(dyn.wrap_angle(phi - theta)))
    errors = np.array(errors)
    assert abs(errors[-1]) < 0.01  # settled
    overshoot = -errors.min()  # started at +pi/2
    assert overshoot < 0.25 * np.pi / 2


def test_near_goals_turn_harder_than_far_ones() -> None:
    near, far = dyn.distance_gain(0.0, 4.0, 0.4), dyn.distance_gain(2.0, 4.0, 0.4)
    assert near == pytest.approx(1.4) and far == pytest.approx(0.4 + np.exp(-8.0))


def test_desired_speed_waits_until_facing_the_goal() -> None:
    assert dyn.desired_speed(0.5, np.pi * 0.75, 0.6, 0.12) == 0.0
    assert dyn.desired_speed(0.0, 0.0, 0.6, 0.12) == 0.0
    assert dyn.desired_speed(0.5, 0.0, 0.6, 0.12) == pytest.approx(0.6, rel=0.02)
