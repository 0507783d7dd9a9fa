"""Robot time follows the time asked for, whatever the front end's tick.

A UI ticking at 100 Hz on the 240 Hz simulator asks for 2.4 physics steps a tick; rounding
each tick to 2 ran robot time 17 % slow against the person's clock (and 60 Hz on a 125 Hz
controller the other way). The remainder is carried over instead.
"""

from __future__ import annotations

import pytest
from cells import new_cell

from studio.paths import SCENES_DIR
from studio.robot import StepClock
from studio.scene import load_scene


@pytest.mark.parametrize("tick", [1 / 100, 1 / 60, 1 / 37, 0.001])
def test_step_clock_carries_the_remainder(tick: float) -> None:
    clock = StepClock(1 / 240)
    ticks = round(3.0 / tick)
    steps = sum(clock.steps(tick) for _ in range(ticks))
    assert abs(steps / 240 - ticks * tick) <= 1 / 240


@pytest.mark.parametrize("backend", ["sim", "kinematic"])
def test_robot_time_does_not_drift_with_uneven_ticks(backend: str) -> None:
    cell = new_cell(load_scene(SCENES_DIR / "workbench.json"), backend)
    for _ in range(200):  # two seconds at 100 Hz
        cell.advance(1 / 100)
    assert cell.arm.state().time == pytest.approx(2.0, abs=0.01)
