"""``studio run`` scripts and ``studio replay`` as a user runs them (subprocesses)."""

from __future__ import annotations

import json

import pytest
from command import studio

from studio.cli.run import ScriptError, parse_script

SCRIPT = [
    {"say": "robot, could you pick this and place it inside the box"},
    {"point": "red_cube"},
    {"confirm": True},
    {"confirm": True},
    {"say": "go"},
]


def write_lines(path, lines):
    path.write_text(
        "\n".join(line if isinstance(line, str) else json.dumps(line) for line in lines) + "\n"
    )
    return path


@pytest.fixture(scope="module")
def taught(tmp_path_factory):
    d = tmp_path_factory.mktemp("run")
    script = write_lines(d / "s.jsonl", SCRIPT)
    proc = studio(
        "run", str(script), "--result", str(d / "r.json"), "--export", str(d / "task.json")
    )
    assert proc.returncode == 0, proc.stderr
    return d


def test_run_teaches_and_executes(taught):
    doc = json.loads((taught / "r.json").read_text())
    assert set(doc) == {"transcript", "state", "params", "confirmations", "task", "execution"}
    assert doc["state"] == "Done" and doc["execution"]["status"] == "success"
    assert doc["params"]["object"] == "red_cube" and doc["params"]["destination"] == "box"
    task = json.loads((taught / "task.json").read_text())
    assert task["parameters"]["pregrasp"]["provenance"]["modality"] == "default"
    assert task["parameters"]["object"]["provenance"]["modality"] == "pointing"


def test_replay_after_moving_the_object(taught):
    proc = studio(
        "replay",
        str(taught / "task.json"),
        "--move",
        "red_cube=0.62,-0.05,30",
        "--move",
        "red_ball=0.85,-0.25",
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["status"] == "success" and out["placed_in"] == "box"


def test_statechart_of_the_taught_task(taught):
    proc = studio("statechart", str(taught / "task.json"))
    assert proc.returncode == 0, proc.stderr
    chart = json.loads(proc.stdout)
    assert {"id", "initial", "states"} <= set(chart)


@pytest.mark.parametrize(
    "line, problem",
    [
        ("{not json", "not valid JSON"),
        ('["say", "hi"]', "JSON object"),
        ('{"say": 3}', "'say' must be a string"),
        ('{"confirm": "yes"}', "true or false"),
        ('{"point": {"origin": [0, 0], "direction": [1, 0, 0]}}', "'point'"),
        ('{"guide": {"position": [0, 0, "a"]}}', "'guide'"),
        ('{"say": "go", "t": -1}', "'t'"),
        ('{"jump": 1}', "unknown key"),
        ('{"say": "a", "confirm": true}', "exactly one"),
        ('{"say": "go", "t": 1e308}', "beyond"),
    ],
)
def test_malformed_line_names_its_number(tmp_path, line, problem):
    with pytest.raises(ScriptError) as info:
        parse_script('{"say": "hello"}\n' + line)
    assert "line 2" in str(info.value) and problem in str(info.value)


def test_malformed_script_exits_2_before_running(tmp_path):
    script = write_lines(
        tmp_path / "bad.jsonl", ['{"say": "pick the red cube"}', '{"confirm": maybe}']
    )
    proc = studio("run", str(script), "--result", str(tmp_path / "r.json"))
    assert proc.returncode == 2 and "line 2" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "r.json").exists()


def test_timed_lines_play_while_the_arm_moves(tmp_path):
    script = write_lines(
        tmp_path / "t.jsonl", [{"say": "pick the blue cube", "t": 0.5}, {"say": "stop", "t": 1.0}]
    )
    proc = studio("run", str(script))
    assert proc.returncode == 3, proc.stderr  # unfinished: the task never ran
    doc = json.loads(proc.stdout)
    times = [t["t"] for t in doc["transcript"] if t["who"] == "user"]
    assert times == [0.5, 1.0]


def test_replay_after_moving_the_destination_too(taught):
    proc = studio(
        "replay", str(taught / "task.json"), "--move", "box=0.3,0.75", "--move", "red_cube=0.5,0.3"
    )
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["status"] == "success" and out["placed_in"] == "box"
    assert abs(out["final_position"][1] - 0.75) < 0.1


def test_replay_rejects_a_bad_move(taught):
    proc = studio("replay", str(taught / "task.json"), "--move", "banana=1,2")
    assert proc.returncode == 2 and "banana" in proc.stderr and "Traceback" not in proc.stderr


def test_times_going_backwards_and_unknown_ids_are_script_errors(tmp_path):
    with pytest.raises(ScriptError, match="line 2: 't' 1 is earlier than line 1"):
        parse_script('{"say": "a", "t": 5}\n{"say": "b", "t": 1}')
    script = write_lines(tmp_path / "ids.jsonl", ['{"say": "pick this"}', '{"point": "unicorn"}'])
    proc = studio("run", str(script))
    assert (
        proc.returncode == 2
        and "line 2" in proc.stderr
        and "unicorn" in proc.stderr
        and "red_cube" in proc.stderr
    )


def test_replay_will_not_move_a_twin_onto_another(taught):
    proc = studio("replay", str(taught / "task.json"), "--move", "red_cube=0.55,0.18")
    assert proc.returncode == 2 and "blue_cube" in proc.stderr and "Traceback" not in proc.stderr


def test_the_kinematic_arm_teaches_the_same_task_without_pybullet(tmp_path, taught):
    """``--robot kinematic``: the ideal arm is a real back end; same taught task, same outcome."""
    script = write_lines(tmp_path / "s.jsonl", SCRIPT)
    proc = studio("run", str(script), "--robot", "kinematic")
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    sim = json.loads((taught / "r.json").read_text())
    assert doc["execution"]["status"] == "success" and doc["execution"]["placed_in"] == "box"
    assert doc["params"] == sim["params"] and doc["state"] == sim["state"] == "Done"
