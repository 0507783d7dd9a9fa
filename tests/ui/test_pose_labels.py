"""The taught poses' labels stand apart where their ghosts stand together (after Done)."""

from __future__ import annotations

import itertools

from studio.pose import Pose
from studio.ui.pose_labels import GAP, OVER, label_positions

DOWN = (0.0, 1.0, 0.0, 0.0)


def test_ghosts_over_one_spot_get_a_column_of_labels():
    box = (0.35, 0.62)
    poses = {
        "grasp": Pose((*box, 0.06), DOWN),
        "destination": Pose((*box, 0.08), DOWN),
        "pregrasp": Pose((*box, 0.185), DOWN),
        "postgrasp": Pose((*box, 0.26), DOWN),
    }
    placed = label_positions(poses)
    for a, b in itertools.combinations(placed.values(), 2):
        assert abs(a[2] - b[2]) >= GAP - 1e-9
    assert placed["grasp"][2] == 0.06 + OVER  # the lowest stays over its ghost
    zs = [placed[n][2] for n in ("grasp", "destination", "pregrasp", "postgrasp")]
    assert zs == sorted(zs)  # the column reads from the lowest pose up


def test_labels_far_apart_stay_over_their_ghosts():
    poses = {
        "grasp": Pose((-0.55, 0.18, 0.025), DOWN),
        "destination": Pose((0.35, 0.62, 0.08), DOWN),
    }
    placed = label_positions(poses)
    for name, pose in poses.items():
        assert placed[name] == (pose.position[0], pose.position[1], pose.position[2] + OVER)
