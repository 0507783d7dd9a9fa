"""The pure task model: each of the paper's transitions as assertions on S_a, S_g and S_m."""

from __future__ import annotations

import pytest

from studio.task.model import (
    ORDER,
    Approach,
    Arm,
    Candidates,
    Close,
    Gripper,
    MoveTo,
    Open,
    Param,
    Phase,
    Ready,
    Refused,
    Release,
    Request,
    TransitionError,
    answer,
    execute,
    f_confirm,
    f_drop,
    f_extend,
    f_force,
    f_guided,
    f_pose,
    f_propose,
    f_recover,
    finished,
    from_memory,
    give,
    missing,
    ready,
    remaining,
    required,
    reset,
    step,
    undo,
)

O, PRE, G, F, POST, D, R = ORDER  # noqa: E741 - the paper's names


def descriptor(obj: str) -> dict[Param, object]:
    """Stand-in for the descriptor defaults: values that show which object they came from."""
    return {PRE: f"pre({obj})", G: f"g({obj})", F: 20.0, POST: f"post({obj})"}


def taught(obj: str = "red_cube", dest: str = "box") -> object:
    """A state in which O and D were confirmed (ready to execute)."""
    s, _ = give(reset(descriptor), {O: obj, D: dest})
    s, _ = answer(s, True)
    s, _ = answer(s, True)
    return s


def test_initial_state_is_p1_open_empty_memory() -> None:
    s = reset()
    assert (s.S_a, s.S_g, s.S_m) == (Arm.P_1, Gripper.OPEN, frozenset())
    assert required(s) is O
    assert missing(s) == (O, PRE, G, F, POST, D)  # without descriptor defaults only R has one


def test_f_extend_only_grows_memory() -> None:
    s0 = reset(descriptor)
    s, effects = f_extend(s0, {D: "box", R: "drop"})
    assert s.S_a == s0.S_a and s.S_g == s0.S_g
    assert s.S_m == s0.S_m | {D, R}
    assert effects == ()
    assert required(s) is O  # p = O was not given: nothing moved on


def test_f_propose_approaches_candidate_without_touching_memory() -> None:
    s, effects = f_propose(reset(), O, ["red_cube"], {R: "drop"})
    assert s.S_a == Arm.P_c and s.S_g == Gripper.OPEN
    assert s.S_m == frozenset()  # O and i^k join only with the answer
    assert effects == (Approach(O, "red_cube"),)


def test_f_confirm_accept_reaches_p_o_and_joins_o_and_extras() -> None:
    s, _ = f_propose(reset(descriptor), O, ["red_cube"], {R: "drop"})
    s, effects = f_confirm(s, True, {F: 15.0})
    assert s.S_a == Arm.P_o
    assert s.S_m == {O, R, F}  # S_m ∪ O ∪ i^k
    assert s.memory[O] == "red_cube" and s.memory[F] == 15.0
    assert s.defaults[G] == "g(red_cube)"  # descriptor defaults follow the confirmed object
    assert effects == ()


def test_f_confirm_reject_stays_at_p_c_excludes_candidate_and_keeps_extras() -> None:
    s, _ = f_propose(reset(), O, ["red_cube"], {R: "drop"})
    s, effects = f_confirm(s, False)
    assert s.S_a == Arm.P_c
    assert s.S_m == {R}  # S_m \ C_o ∪ i^k
    assert "red_cube" in s.excluded[O]
    assert effects == (Request(O),)  # no candidate left: O is requested again
    s, effects = f_propose(s, O, ["red_cube"])  # an excluded candidate is never offered again
    assert effects == (Request(O),)


def test_rejection_then_acceptance_of_next_candidate() -> None:
    s, effects = give(reset(descriptor), {O: Candidates(("red_cube", "blue_cube"))})
    assert effects == (Approach(O, "red_cube"),)
    s, effects = answer(s, False)
    assert effects == (Approach(O, "blue_cube"),) and s.S_a == Arm.P_c
    s, _ = answer(s, True)
    assert s.S_a == Arm.P_o and s.memory[O] == "blue_cube"
    assert s.excluded[O] == {"red_cube"}
    assert required(s) is D


def test_rejection_with_a_correction_offers_the_corrected_value() -> None:
    s, _ = give(reset(), {O: "red_cube"})
    s, effects = answer(s, False, {O: "blue_cube"})
    assert effects == (Approach(O, "blue_cube"),)


def test_destination_confirmation_reaches_p_d() -> None:
    s, _ = give(reset(descriptor), {O: "red_cube"})
    s, _ = answer(s, True)
    s, effects = give(s, {D: "box"})
    assert effects == (Approach(D, "box"),) and s.S_a == Arm.P_c
    s, effects = answer(s, True)
    assert s.S_a == Arm.P_d and s.S_m == {O, D}
    assert effects == (Ready(),) and ready(s)


def test_f_force_closes_gripper_and_joins_memory() -> None:
    s, effects = f_force(reset(), 25.0, {POST: "up"})
    assert s.S_g == Gripper.CLOSED and s.S_a == Arm.P_1
    assert s.S_m == {F, POST}
    assert effects == (Close(25.0),)
    with pytest.raises(TransitionError):
        f_force(s, 10.0)


@pytest.mark.parametrize(("p", "arm"), [(PRE, Arm.P_pre), (G, Arm.P_g), (POST, Arm.P_post)])
def test_f_pose_moves_arm_to_p_p(p: Param, arm: Arm) -> None:
    s, effects = f_pose(reset(), p, "pose", {F: 30.0})
    assert s.S_a == arm and s.S_g == Gripper.OPEN
    assert s.S_m == {p, F}
    assert effects == (MoveTo(arm, p, "pose"),)


def test_f_pose_release_reaches_p_r_and_reopens_gripper() -> None:
    s, _ = f_force(reset(), 25.0)
    s, effects = f_pose(s, R, "drop")
    assert s.S_a == Arm.P_r and s.S_g == Gripper.OPEN
    assert effects == (Release("drop"),) and finished(s)


def test_f_pose_refuses_o_and_f() -> None:
    with pytest.raises(TransitionError):
        f_pose(reset(), O, "x")


def test_f_guided_bypasses_confirmation() -> None:
    s, effects = f_guided(reset(descriptor), O, "red_cube")
    assert s.S_a == Arm.P_o and s.S_m == {O} and s.candidate is None
    assert effects == ()
    s, effects = give(s, {D: "tray"}, guided=True)
    assert s.S_a == Arm.P_d and s.S_m == {O, D}
    assert effects == (Ready(),)
    with pytest.raises(TransitionError):
        f_guided(s, G, "pose")


def test_several_parameters_in_one_input_at_different_points() -> None:
    s = reset(descriptor)
    # at P_1: O is required; D and R ride along and wait for O's answer
    s, effects = give(s, {O: "red_cube", D: "box", R: "drop"})
    assert effects == (Approach(O, "red_cube"),) and s.S_m == frozenset()
    # while confirming O: a force is only remembered
    s, effects = give(s, {F: 12.0})
    assert effects == () and s.S_m == {F} and s.S_a == Arm.P_c
    # accepting O lets the remembered D be used at once: the arm approaches it
    s, effects = answer(s, True)
    assert s.S_m == {O, D, R, F}
    assert effects == (Approach(D, "box"),)
    s, effects = answer(s, True)
    assert effects == (Ready(),)
    # ready: a later lift is remembered, nothing moves
    s, effects = give(s, {POST: "lift-30"})
    assert effects == () and s.S_a == Arm.P_d and s.memory[POST] == "lift-30"


def test_parameters_in_any_order_destination_first() -> None:
    s, effects = give(reset(descriptor), {D: "box"})
    assert effects == () and s.S_m == {D} and required(s) is O  # f(i^k \ p)
    s, effects = give(s, {O: "red_cube"})
    assert effects == (Approach(O, "red_cube"),)
    s, effects = answer(s, True)
    assert effects == (Approach(D, "box"),)  # D from memory is now required and confirmed


def test_without_defaults_teaching_walks_the_papers_cycle() -> None:
    s, _ = give(reset(), {O: "red_cube"})
    s, _ = answer(s, True)
    for p, val, arm in [(PRE, "pre", Arm.P_pre), (G, "g", Arm.P_g)]:
        assert required(s) is p
        s, _ = give(s, {p: val})
        assert s.S_a == arm
    s, effects = give(s, {F: 20.0})
    assert s.S_g == Gripper.CLOSED and effects == (Close(20.0),)
    s, _ = give(s, {POST: "post"})
    assert s.S_a == Arm.P_post and required(s) is D


def test_execution_walks_pre_g_f_post_d_r_with_defaults() -> None:
    s = taught()
    s, _ = give(s, {R: "drop"})
    s, _ = execute(s)
    assert remaining(s) == (PRE, G, F, POST, D, R)
    seen = []
    while not finished(s):
        s, effects = step(s)
        seen.append((s.S_a, s.S_g, effects))
    assert seen == [
        (Arm.P_pre, Gripper.OPEN, (MoveTo(Arm.P_pre, PRE, "pre(red_cube)"),)),
        (Arm.P_g, Gripper.OPEN, (MoveTo(Arm.P_g, G, "g(red_cube)"),)),
        (Arm.P_g, Gripper.CLOSED, (Close(20.0),)),
        (Arm.P_post, Gripper.CLOSED, (MoveTo(Arm.P_post, POST, "post(red_cube)"),)),
        (Arm.P_d, Gripper.CLOSED, (MoveTo(Arm.P_d, D, "box"),)),
        (Arm.P_r, Gripper.OPEN, (Release("drop"),)),
    ]
    assert s.S_m == set(ORDER)  # m_n = I


def test_execute_refuses_an_incomplete_task() -> None:
    with pytest.raises(TransitionError, match="O"):
        execute(reset(descriptor))


def test_object_cannot_change_during_execution() -> None:
    s, _ = execute(taught())
    s, effects = give(s, {O: "blue_cube", F: 9.0})
    assert effects == (Refused(O, "executing"),)
    assert s.memory[O] == "red_cube" and s.memory[F] == 9.0  # the force is still used


def test_drop_goes_to_bad_state_and_recovers_by_asking_for_the_object() -> None:
    s, _ = execute(taught())
    for _ in range(4):  # Pre, G, F, Post: carrying the object
        s, _ = step(s)
    assert s.S_a == Arm.P_post and s.S_g == Gripper.CLOSED
    s, effects = f_drop(s)
    assert s.bad == "Drop" and s.S_g == Gripper.OPEN and s.S_a == Arm.P_post
    assert O not in s.S_m and D in s.S_m  # O moved: it must be confirmed again
    assert effects == (Open(),)
    assert required(s) is O and missing(s) == (O,) and not ready(s)
    with pytest.raises(TransitionError):
        step(s)  # never silently continue
    s, effects = f_recover(s)
    assert s.bad is None and effects == (Request(O),)
    s, effects = give(s, {O: "red_cube"})
    assert effects == (Approach(O, "red_cube"),)
    s, effects = answer(s, True)
    assert effects == (Ready(),) and s.S_a == Arm.P_o
    s, _ = execute(s)
    while not finished(s):
        s, _ = step(s)
    assert s.S_a == Arm.P_r and s.S_g == Gripper.OPEN


def test_drop_needs_a_held_object() -> None:
    with pytest.raises(TransitionError):
        f_drop(reset())


def test_giving_the_object_in_drop_recovers_directly() -> None:
    s, _ = execute(taught())
    for _ in range(3):
        s, _ = step(s)
    s, _ = f_drop(s)
    s, effects = give(s, {R: "drop"})  # not the object: still in Drop, asked again
    assert s.bad == "Drop" and effects == (Request(O),) and s.memory[R] == "drop"
    s, effects = give(s, {O: "red_cube"})
    assert s.bad is None and effects == (Approach(O, "red_cube"),)


def test_reteaching_a_confirmed_object_needs_confirmation_again() -> None:
    s = taught()
    s, effects = give(s, {O: "blue_cube"})
    assert effects == (Approach(O, "blue_cube"),) and O not in s.confirmed


def test_undo_returns_to_the_previous_state() -> None:
    s0, _ = give(reset(), {O: "red_cube"})
    s1, _ = answer(s0, True)
    assert undo(s1) == s0 and undo(undo(s1)) == reset()
    assert undo(reset()) == reset()


def test_from_memory_is_ready_to_execute() -> None:
    s = from_memory({"object": "red_cube", "destination": "box", "force": 5.0}, descriptor)
    assert ready(s) and s.phase is Phase.TEACH
    s, _ = execute(s)
    s, _ = step(s)
    assert s.S_a == Arm.P_pre and s.memory[PRE] == "pre(red_cube)"
