"""The simulator's twin poses are read once per physics step, and never stale after one."""

from __future__ import annotations

from studio.paths import SCENES_DIR
from studio.pose import Pose
from studio.scene import load_scene
from studio.sim.world import World


def test_a_pose_read_between_steps_follows_steps_places_and_restores() -> None:
    world = World(load_scene(SCENES_DIR / "workbench.json"))
    try:
        saved = world.snapshot()
        start = world.twin_pose("red_cube")
        assert world.twin_pose("red_cube") is start  # the same step: not read again
        lifted = Pose((start.position[0], start.position[1], 0.3), start.wxyz)
        world.place_twin("red_cube", lifted)
        assert world.twin_pose("red_cube").position[2] > 0.29
        for _ in range(24):  # a tenth of a second of falling
            world.step()
        assert world.twin_pose("red_cube").position[2] < 0.29
        world.restore(saved)
        assert abs(world.twin_pose("red_cube").position[2] - start.position[2]) < 1e-6
    finally:
        world.close()
