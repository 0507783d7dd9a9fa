"""The task machine: the one writer of S, moved only by events and only by the model's rules."""

from __future__ import annotations

import pytest

from studio.task.machine import ExecutionMismatch, TaskMachine
from studio.task.model import ORDER, Arm, Gripper, Param, Phase, Request, ready

O, PRE, G, F, POST, D, R = ORDER  # noqa: E741 - the paper's names


def descriptor(obj: str) -> dict[Param, object]:
    return {PRE: f"pre({obj})", G: f"g({obj})", F: 20.0, POST: f"post({obj})"}


def taught_machine() -> TaskMachine:
    m = TaskMachine(descriptor)
    m.taught({O: "red_cube", D: "box"})
    m.answered(True)
    m.answered(True)
    assert ready(m.state)
    return m


def run_to(m: TaskMachine, last: Param) -> None:
    m.started()
    for p in (PRE, G, F, POST, D, R):
        m.stepped(p)
        if p is last:
            return


def test_a_run_walks_the_papers_order_to_done() -> None:
    m = taught_machine()
    run_to(m, R)
    m.succeeded()
    assert m.state.phase is Phase.DONE
    assert m.state.memory[O] == "red_cube" and m.state.memory[D] == "box"


def test_a_step_the_model_did_not_expect_is_refused_and_changes_nothing() -> None:
    m = taught_machine()
    m.started()
    before = m.state
    with pytest.raises(ExecutionMismatch, match="carried out G"):
        m.stepped(G)  # Pre comes first
    assert m.state is before


def test_success_before_the_last_step_is_a_mismatch() -> None:
    m = taught_machine()
    run_to(m, POST)
    with pytest.raises(ExecutionMismatch, match="still to do"):
        m.succeeded()
    assert m.state.phase is Phase.EXECUTE


def test_a_drop_while_held_is_the_bad_state_then_a_request_for_the_object() -> None:
    m = taught_machine()
    run_to(m, POST)  # gripper closed on the cube, lifted
    assert m.state.gripper is Gripper.CLOSED
    effects = m.dropped()
    assert effects is not None and any(isinstance(e, Request) and e.param is O for e in effects)
    assert m.after_drop and O not in m.state.memory and m.state.phase is Phase.TEACH
    m.reset()
    assert not m.after_drop


def test_a_drop_with_nothing_held_is_an_ordinary_failure_that_keeps_the_task() -> None:
    m = taught_machine()
    run_to(m, PRE)
    assert m.dropped() is None
    assert not m.after_drop
    assert m.state.phase is Phase.TEACH and m.state.arm is Arm.P_1
    assert m.state.memory[O] == "red_cube" and ready(m.state)


def test_an_abandoned_run_keeps_everything_taught() -> None:
    m = taught_machine()
    run_to(m, F)
    m.abandoned()
    assert m.state.phase is Phase.TEACH and m.state.gripper is Gripper.OPEN
    assert m.state.candidate is None and ready(m.state)


def test_undo_stays_in_the_teach_phase() -> None:
    m = TaskMachine(descriptor)
    assert not m.undone()  # nothing taught yet
    m.taught({O: "red_cube"})
    assert m.state.candidate is not None
    assert m.undone() and m.state.candidate is None
    m = taught_machine()
    run_to(m, R)
    m.succeeded()
    assert not m.undone() and m.state.phase is Phase.DONE


def test_guiding_takes_over_from_confirm() -> None:
    m = TaskMachine(descriptor)
    m.taught({O: "red_cube"})
    m.candidate_guided()
    assert m.state.candidate is None and m.state.arm is Arm.P_c
