"""The analytic UR-10 IK: every solution exact, the nearest chosen, limits kept, failures typed."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from studio.pose import Pose
from studio.sim.world import native_output_silenced
from studio.ur10.kinematics import LOWER, UPPER, UR10Kinematics
from studio.ur10.model import ARM_JOINTS, resolved_urdf


def random_configs(n: int, seed: int = 7) -> np.ndarray:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-np.pi, np.pi, size=(n, 6))
    return q


def test_ik_round_trip_all_solutions_exact():
    kin = UR10Kinematics(Pose.from_xyz_yaw((0.1, -0.2, 0.0), 0.4))
    worst_p = worst_r = 0.0
    counted = 0
    for q in random_configs(500):
        target = kin.fk(q)
        res = kin.ik(target, tuple(q))
        assert res.ok, res.reason
        assert 1 <= len(res.solutions) <= 8
        for sol in res.solutions:
            dp, dr = kin.fk(sol).distance(target)
            worst_p, worst_r = max(worst_p, dp), max(worst_r, dr)
            assert all(
                lo - 1e-9 <= v <= hi + 1e-9 for v, lo, hi in zip(sol, LOWER, UPPER, strict=True)
            )
            counted += 1
    assert counted >= 500 * 4
    assert worst_p < 1e-6 and worst_r < 1e-6


def test_ik_picks_the_solution_nearest_the_current_joints():
    kin = UR10Kinematics()
    for q in random_configs(100, seed=3):
        res = kin.ik(kin.fk(q), tuple(q))
        assert np.allclose(res.joints, q, atol=1e-6)


def test_unreachable_pose_is_a_typed_result_not_an_exception():
    kin = UR10Kinematics()
    res = kin.ik(Pose((2.5, 0.0, 0.3), (0.0, 1.0, 0.0, 0.0)))
    assert not res.ok and res.joints is None
    assert "reach" in res.reason


@pytest.mark.physics
def test_fk_matches_pybullet():
    with native_output_silenced():
        cid = pb.connect(pb.DIRECT)
        rid = pb.loadURDF(str(resolved_urdf()), useFixedBase=True, physicsClientId=cid)
    try:
        joints = {
            pb.getJointInfo(rid, i, physicsClientId=cid)[1].decode(): i
            for i in range(pb.getNumJoints(rid, physicsClientId=cid))
        }
        tcp = next(
            i
            for i in range(pb.getNumJoints(rid, physicsClientId=cid))
            if pb.getJointInfo(rid, i, physicsClientId=cid)[12] == b"tcp"
        )
        kin = UR10Kinematics()
        for q in random_configs(50, seed=11):
            for name, v in zip(ARM_JOINTS, q, strict=True):
                pb.resetJointState(rid, joints[name], v, physicsClientId=cid)
            pos = pb.getLinkState(rid, tcp, computeForwardKinematics=True, physicsClientId=cid)[0]
            assert np.linalg.norm(np.subtract(pos, kin.fk(q).position)) < 1e-6
    finally:
        pb.disconnect(cid)


@pytest.mark.parametrize("target", [(0.6, 0.0, 0.1), (0.4, -0.5, 0.3), (-0.5, 0.6, 0.05)])
def test_gripper_down_targets_on_the_table_are_reachable(target):
    kin = UR10Kinematics()
    res = kin.ik(Pose(target, (0.0, 1.0, 0.0, 0.0)), (0.0, -1.9, 1.9, -1.57, -1.57, 0.0))
    assert res.ok
    assert kin.fk(res.joints).distance(Pose(target, (0.0, 1.0, 0.0, 0.0)))[0] < 1e-9


def test_library_ik_is_our_closed_form():
    """ur-analytic-ik's frames are ours: same solutions (wrapped, within limits) as our own
    closed form, each exact to 1e-9 m, for random poses, references and the wrist singularity."""
    from studio.ur10.kinematics import fk_tool0, ik_tool0, ik_tool0_closed_form

    rng = np.random.default_rng(3)
    configs = list(random_configs(400, seed=11)) + [np.array([0.3, -1.2, 1.5, -1.0, 0.0, 0.7])]
    for q in configs:
        ref = tuple(rng.uniform(-2 * np.pi, 2 * np.pi, 6))
        t = fk_tool0(q)
        ours = sorted(ik_tool0_closed_form(t, ref))
        lib = sorted(ik_tool0(t, ref))
        assert len(lib) == len(ours)
        if lib:
            assert np.abs(np.array(lib) - np.array(ours)).max() < 1e-6
        for sol in lib:
            assert np.abs(fk_tool0(sol)[:3, 3] - t[:3, 3]).max() < 1e-9


def _fitted(raw: np.ndarray, ref: tuple[float, ...]) -> tuple[float, ...] | None:
    """The fitting rule, written out: each angle's 2*pi-equivalent within pi of the reference,
    moved a turn back inside the limits when it lies beyond; None if it cannot be."""
    out = []
    for a, r, lo, hi in zip(raw, ref, LOWER, UPPER, strict=True):
        a = float(a) + 2 * np.pi * np.round((r - a) / (2 * np.pi))
        a = a - 2 * np.pi if a > hi else a + 2 * np.pi if a < lo else a
        if not lo - 1e-9 <= a <= hi + 1e-9:
            return None
        out.append(a)
    return tuple(out)


def test_compiled_ik_is_the_library_fitted_into_the_limits_in_its_order():
    """The compiled closed form gives ur-analytic-ik's solutions one by one, in its order, each
    fitted near the reference and inside the limits: breaking the fitting (or the order, or
    dropping a solution) fails here. References range over +-2 pi, where the fitting matters."""
    import ur_analytic_ik

    from studio.ur10.kinematics import fk_tool0, ik_tool0

    rng = np.random.default_rng(5)
    fitted_away = 0
    for q in random_configs(400, seed=21):
        ref = tuple(rng.uniform(-2 * np.pi, 2 * np.pi, 6))
        t = fk_tool0(q)
        pairs = [(r, _fitted(r, ref)) for r in ur_analytic_ik.ur10.inverse_kinematics(t)]
        expected = [f for _, f in pairs if f is not None]
        got = ik_tool0(t, ref)
        assert len(got) == len(expected)
        assert np.abs(np.array(got) - np.array(expected)).max() < 1e-9
        fitted_away += sum(int(np.sum(np.abs(np.subtract(f, r)) > 1.0)) for r, f in pairs if f)
    assert fitted_away > 100  # the references did move angles by turns


def test_ik_keeps_a_wound_up_joint_near_where_it_is():
    """A base or wrist turned past pi stays wound: the solution nearest q = (5.9, ..., -5.5) is
    itself, not its unwound twin, and each solution stays within the limits."""
    kin = UR10Kinematics()
    q = (5.9, -1.3, 1.6, -1.9, -1.5, -5.5)
    res = kin.ik(kin.fk(q), q)
    assert res.ok and np.allclose(res.joints, q, atol=1e-9)
    shifted = kin.ik(kin.fk(q), (0.0,) * 6)
    assert shifted.ok and abs(shifted.joints[0] - (5.9 - 2 * np.pi)) < 1e-9


def test_half_a_turn_either_way_takes_the_unwound_angle():
    """From a gripper-down reference, a gripper-down goal turned by exactly pi in wrist 2 is as
    near one way as the other: the unwound angle (nearer zero) is the one given, whichever
    representation the solve produced (3 pi / 2 from pi / 2 could not be left without a
    wrist flip the planner found no way for)."""
    kin = UR10Kinematics()
    q = (0.3, -1.4, 1.7, -1.9, -np.pi / 2, 0.4)
    ref = (0.3, -1.4, 1.7, -1.9, np.pi / 2, 0.4)
    res = kin.ik(kin.fk(q), ref)
    assert res.ok
    for sol in res.solutions:
        assert all(
            abs(a) <= np.pi + 1e-9 or abs(a - r) < np.pi - 1e-9
            for a, r in zip(sol, ref, strict=True)
        )
