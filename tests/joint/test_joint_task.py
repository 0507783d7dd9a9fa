"""The joint table task: cycles, both decisions, the external hand, experiment and CLI."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pytest

from studio.cli import joint as cli
from studio.joint.agent import PersonPopulation, RobotDefaults
from studio.joint.experiment import PAPER, StudyConfig, run_study
from studio.joint.task import COACTOR, ROBOT, JointTask, Phase, TaskConfig

FPS = 30.0


def _drag(task: JointTask, to: tuple[float, float], speed: float = 0.6, hold: float = 0.0) -> None:
    """Move the browser marker in a straight line at ``speed`` m/s, then hold still."""
    start = np.array(task.state().coactor)
    goal = np.asarray(to, float)
    frames = max(1, int(np.ceil(np.linalg.norm(goal - start) / speed * FPS)))
    for i in range(1, frames + 1):
        task.set_coactor_hand(*(start + (goal - start) * i / frames))
        task.step(1.0 / FPS)
    for _ in range(int(hold * FPS)):
        task.step(1.0 / FPS)


def _until(task: JointTask, done, seconds: float = 30.0) -> None:
    for _ in range(int(seconds * FPS)):
        if done(task.state()):
            return
        task.step(1.0 / FPS)
    raise AssertionError(f"condition not reached in {seconds} s: {task.state()}")


def test_step_runs_fixed_euler_steps_whatever_the_frame_rate() -> None:
    task = JointTask.interactive(seed=0)
    assert task.step(0.25) == 2
    assert task.step(0.05) == 1
    assert task.step(0.01) == 0
    assert task.state().time == pytest.approx(0.3)
    task.reset()
    s = task.state()
    assert s.time == 0.0 and s.phase == "pick" and s.cycles == 0


def test_browser_hand_picks_up_and_places_alone() -> None:
    task = JointTask.interactive(seed=3)
    s = task.state()
    assert s.phase == "pick" and s.coactor_x1 != s.coactor_x1  # NaN: no model for a person
    _drag(task, s.object, hold=0.4)
    assert task.state().holder == "coactor"
    _drag(task, s.target, hold=0.4)
    s = task.state()
    assert (s.cycles, s.pickups, s.passes) == (
        1,
        {"robot": 0, "coactor": 1},
        {"robot": 0, "coactor": 0},
    )
    assert s.phase == "wait" and s.object is None


def test_browser_hand_passes_and_robot_places() -> None:
    task = JointTask.interactive(seed=3)
    s = task.state()
    _drag(task, s.object, hold=0.4)
    _drag(task, s.pass_location, hold=0.4)
    assert task.state().phase == "handover"
    _drag(task, TaskConfig().rest_positions()[COACTOR])  # step back, let the robot fetch it
    _until(task, lambda st: st.holder == "robot")
    task.euler_step()  # robot_goal is the goal steered to on the last step
    assert task.state().robot_goal == pytest.approx(s.target)
    _until(task, lambda st: st.cycles == 1)
    s = task.state()
    assert s.passes == {"robot": 0, "coactor": 1}
    assert s.pickups == {"robot": 0, "coactor": 1}  # receiving a pass is not a pick-up


def test_robot_reach_is_bell_shaped_and_does_not_overshoot() -> None:
    task = JointTask.interactive(seed=1)  # marker parked at the far end: robot goes
    speeds, dists = [], []
    while task.state().holder is None:
        task.euler_step()
        s = task.state()
        speeds.append(float(task.v[0, ROBOT]))
        dists.append(float(np.hypot(*np.subtract(s.robot, s.object))))
        assert s.time < 20
    speeds, dists = np.array(speeds), np.array(dists)
    moving = np.flatnonzero(speeds > 0.01)
    reach = speeds[moving[0] : moving[-1] + 1]
    peak = np.argmax(reach) / (len(reach) - 1)
    assert 0.25 < peak < 0.75
    assert np.all(np.diff(reach[: np.argmax(reach) + 1]) >= -1e-9)  # single rise ...
    assert np.all(np.diff(dists) <= 1e-9)  # ... and the hand only ever closes in
    assert dists[-1] < TaskConfig().contact_radius


def _simulated(n: int, partner: str, seed: int) -> JointTask:
    rng = np.random.default_rng(seed)
    pop = PersonPopulation()
    pairs = [
        (
            RobotDefaults().actor() if partner == "robot" else pop.draw(rng, "person"),
            pop.draw(rng, partner),
        )
        for _ in range(n)
    ]
    return JointTask(pairs, seed=seed)


@pytest.mark.parametrize("partner", ["robot", "person"])
def test_complete_cycles_exercise_both_decisions_for_both_actors(partner: str) -> None:
    task = _simulated(4, partner, seed=11)
    task.run(180.0)
    picks, passes = task.pickups.sum(axis=0), task.passes.sum(axis=0)
    assert task.cycles.min() >= 15
    assert np.all(picks > 0) and np.all(passes > 0)  # each actor picked up and passed ...
    assert np.all(picks - passes > 0)  # ... and also placed alone
    in_progress = task.pickups.sum(axis=1) - task.cycles
    assert set(in_progress.tolist()) <= {0, 1}  # one pick-up per completed cycle
    assert np.all(np.isin(task.phase, [p.value for p in Phase]))


def test_same_seed_same_statistics_other_seed_other_statistics() -> None:
    def stats(seed: int) -> dict:
        out = run_study(StudyConfig(participants=3, blocks=2, minutes=1.0, seed=seed)).to_json()
        out.pop("wall_seconds")
        return out

    first = stats(7)
    assert first == stats(7)
    assert first != stats(8)
    assert set(first) == set(PAPER)


def test_unbatched_baseline_counts_the_same_sessions() -> None:
    cfg = StudyConfig(participants=2, blocks=1, minutes=0.5, seed=2)
    fast, slow = run_study(cfg), run_study(cfg, batched=False)
    assert fast.hri_cycles.shape == slow.hri_cycles.shape == (2, 1)
    assert fast.hhi_passes.shape == slow.hhi_passes.shape == (2, 1, 2)
    assert slow.hri_cycles.min() > 0


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="studio joint")
    cli.add_arguments(parser)
    return parser


@pytest.mark.parametrize(
    "argv, word",
    [
        (["--participants", "0"], "--participants"),
        (["--blocks", "two"], "--blocks"),
        (["--minutes", "-1"], "--minutes"),
        (["--seed", "x"], "--seed"),
        (["--frobnicate"], "unrecognized"),
    ],
)
def test_bad_arguments_exit_2_with_a_clear_message(argv, word, capsys) -> None:
    with pytest.raises(SystemExit) as exc:
        _parser().parse_args(argv)
    assert exc.value.code == 2
    assert word in capsys.readouterr().err


def test_cli_prints_table_and_writes_exact_json(tmp_path, capsys) -> None:
    out = tmp_path / "joint.json"
    args = _parser().parse_args(
        ["--participants", "2", "--blocks", "2", "--minutes", "1", "--json", str(out)]
    )
    assert cli.run(args) == 0
    table = capsys.readouterr().out
    assert "cycles per 10-minute block" in table and "81.0 (SD  10.0)" in table
    data = json.loads(out.read_text())
    assert set(data) == set(PAPER) | {"wall_seconds"}
    for key in PAPER:
        assert set(data[key]) == {"mean", "sd"}
        if key != "cycles_per_block":
            assert 0.0 <= data[key]["mean"] <= 100.0 or key == "pickup_share_difference"


def test_cli_unwritable_json_is_exit_2(tmp_path, capsys) -> None:
    args = _parser().parse_args(
        ["--participants", "1", "--minutes", "0.2", "--json", str(tmp_path)]
    )
    assert cli.run(args) == 2
    assert "cannot write" in capsys.readouterr().err


def test_heading_does_not_spin_once_on_the_goal() -> None:
    """On the goal atan2 of a zero vector is noise: the heading must settle, not chase it."""
    task = JointTask.interactive(seed=4)
    _drag(task, task.state().object, hold=0.4)  # the person takes it: the robot heads home
    _until(task, lambda s: s.robot == pytest.approx(task.state().robot_goal, abs=1e-6), 20.0)
    goal, headings = task.state().robot_goal, []
    for _ in range(int(3 * FPS)):
        task.step(1.0 / FPS)
        s = task.state()
        if s.robot_goal != goal:  # the next cycle began: it may turn again
            break
        headings.append(s.robot_heading)
    assert len(headings) > 5
    assert np.ptp(np.unwrap(headings)) < 0.2


def test_absurd_study_sizes_and_unwritable_json_fail_before_running(
    tmp_path, capsys, monkeypatch
) -> None:
    def no_study(*_a, **_k):
        raise AssertionError("the study ran before the bad --json was refused")

    monkeypatch.setattr(cli, "run_study", no_study)
    parser = argparse.ArgumentParser()
    cli.add_arguments(parser)
    with pytest.raises(SystemExit) as info:
        parser.parse_args(["--minutes", "1e9"])
    assert info.value.code == 2
    assert cli.run(parser.parse_args(["--json", str(tmp_path / "no" / "such" / "x.json")])) == 2
    assert "no such folder" in capsys.readouterr().err
