"""State charts: XState shape, reachable targets, the paper's Figure 2, and the CLI."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import jsonschema
import pytest

from studio.cli import main
from studio.formats.statechart import model_chart, task_chart
from studio.formats.taskfile import Modality, Provenance, TaughtTask, descriptor_defaults, save_task
from studio.scene import Scene, load_scene
from studio.task.model import Param, from_memory

#: The part of XState's machine config the charts use: what a visualiser needs to open them.
XSTATE_SHAPE: dict[str, Any] = {
    "$schema": "https://json-schema.org/draft/2020-12/schema",
    "type": "object",
    "required": ["id", "initial", "states"],
    "properties": {
        "id": {"type": "string", "pattern": "^[^.#]+$"},
        "initial": {"type": "string"},
        "states": {
            "type": "object",
            "minProperties": 1,
            "propertyNames": {"pattern": "^[^.#]+$"},
            "additionalProperties": {"$ref": "#/$defs/state"},
        },
    },
    "$defs": {
        "state": {
            "type": "object",
            "additionalProperties": False,
            "properties": {
                "type": {"enum": ["final", "atomic"]},
                "meta": {"type": "object", "required": ["S_a", "S_g", "S_m"]},
                "on": {"type": "object", "additionalProperties": {"$ref": "#/$defs/transition"}},
            },
        },
        "transition": {
            "type": "object",
            "required": ["target"],
            "additionalProperties": False,
            "properties": {
                "target": {"type": "string"},
                "description": {"type": "string"},
                "meta": {"type": "object"},
            },
        },
    },
}


@pytest.fixture(scope="module")
def scene() -> Scene:
    return load_scene()


@pytest.fixture(scope="module")
def task(scene: Scene) -> TaughtTask:
    state = from_memory(
        {Param.O: "red_cube", Param.D: "box", Param.R: "drop"}, descriptor_defaults(scene)
    )
    provenance = {
        Param.O: Provenance.now(Modality.POINTING, 1.5),
        Param.R: Provenance.now(Modality.SPEECH, 3.0),
    }
    return TaughtTask.from_state(state, scene, provenance)


def check_chart(chart: dict[str, Any]) -> None:
    """XState shape, every target exists, the initial state exists, there is a final state."""
    jsonschema.validate(chart, XSTATE_SHAPE)
    states = chart["states"]
    assert chart["initial"] in states
    targets = {t["target"] for s in states.values() for t in s.get("on", {}).values()}
    assert targets <= set(states), targets - set(states)
    assert [k for k, s in states.items() if s.get("type") == "final"] == ["P_r"]
    reachable = _reachable(chart)
    assert reachable == set(states), set(states) - reachable


def _reachable(chart: dict[str, Any]) -> set[str]:
    seen, todo = set(), [chart["initial"]]
    while todo:
        key = todo.pop()
        if key not in seen:
            seen.add(key)
            todo += [t["target"] for t in chart["states"][key].get("on", {}).values()]
    return seen


def edges(chart: dict[str, Any]) -> dict[tuple[str, str], dict[str, Any]]:
    return {(k, ev): t for k, s in chart["states"].items() for ev, t in s.get("on", {}).items()}


def test_model_chart_is_figure_2() -> None:
    chart = model_chart()
    check_chart(chart)
    e = edges(chart)
    # the cycle O -> Confirm -> P_o -> Pre -> G -> F -> Post -> D -> Confirm -> P_d -> R
    path = [("P_1", "O"), ("Confirm_O", "ACCEPT"), ("P_o", "Pre"), ("P_pre", "G"), ("P_g", "F")]
    path += [("Closed", "Post"), ("P_post", "D"), ("Confirm_D", "ACCEPT"), ("P_d", "R")]
    key = chart["initial"]
    for state, event in path:
        assert key == state
        key = e[(state, event)]["target"]
    assert key == "P_r"
    assert e[("Confirm_O", "REJECT")]["target"] == "Confirm_O"
    assert chart["states"]["P_r"]["meta"]["S_m"] == ["O", "Pre", "G", "F", "Post", "D", "R"]


def test_model_chart_guided_edges_bypass_confirmation() -> None:
    e = edges(model_chart())
    guided = {k: t["target"] for k, t in e.items() if t.get("meta", {}).get("guided")}
    assert guided[("P_1", "GUIDED_O")] == "P_o"
    assert guided[("P_post", "GUIDED_D")] == "P_d"
    assert all(
        not t.get("meta", {}).get("guided") for k, t in e.items() if k[1] in ("O", "D", "ACCEPT")
    )


def test_model_chart_drops_only_while_holding_and_recover_through_o() -> None:
    chart = model_chart()
    states = chart["states"]
    bad = {k for k, s in states.items() if s["meta"].get("bad") == "Drop"}
    assert bad == {"Drop_at_Closed", "Drop_at_P_post", "Drop_at_Confirm_D", "Drop_at_P_d"}
    for key in bad:
        assert states[key]["meta"]["dark"] and "O" not in states[key]["meta"]["S_m"]
        assert states[key]["on"]["O"]["target"] == "Confirm_O"
    holding = {k for k, s in states.items() if s["meta"]["S_g"] == "Closed"}
    assert {k for k, ev in edges(chart) if ev == "DROP"} == holding
    assert states["P_1"]["meta"]["dark"]


def test_task_chart_carries_values_and_provenance(task: TaughtTask) -> None:
    chart = task_chart(task)
    check_chart(chart)
    states = chart["states"]
    assert states["P_1"]["meta"]["S_m"] == ["O", "D", "R"]  # what was taught
    assert states["P_g"]["meta"]["value"] == task.values[Param.G].to_json()
    assert states["P_g"]["meta"]["provenance"]["modality"] == "default"
    assert states["P_r"]["meta"]["value"] == "drop"
    assert states["P_r"]["meta"]["provenance"]["modality"] == "speech"
    assert states["P_d"]["meta"]["value"] == "box"
    assert chart["meta"]["parameters"]["object"]["value"] == "red_cube"


def test_task_chart_drop_recovers_by_confirming_the_object(task: TaughtTask) -> None:
    chart = task_chart(task)
    e = edges(chart)
    assert {k for k, ev in e if ev == "DROP"} == {"Closed", "P_post", "P_d"}
    assert e[("Drop", "O")]["target"] == "Confirm_O"
    assert e[("Confirm_O", "ACCEPT")]["target"] == "P_o"
    assert e[("P_o", "Pre")]["target"] == "P_pre"
    assert chart["states"]["Drop"]["meta"]["S_m"] == ["D", "R"]


def test_cli_writes_task_chart(task: TaughtTask, tmp_path: Path) -> None:
    task_path, out = tmp_path / "task.json", tmp_path / "chart.json"
    save_task(task, task_path)
    assert main(["statechart", str(task_path), "-o", str(out)]) == 0
    assert json.loads(out.read_text()) == task_chart(task)


def test_cli_writes_model_chart(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["statechart", "--model"]) == 0
    assert json.loads(capsys.readouterr().out) == model_chart()


def test_cli_bad_task_file_exits_2_with_problems(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bad = tmp_path / "bad.json"
    bad.write_text(
        json.dumps({"format": "teachin-task/1", "scene": {"name": "workbench"}, "parameters": {}})
    )
    out = tmp_path / "chart.json"
    assert main(["statechart", str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "field 'scene': missing required field 'hash'" in err
    assert "field 'parameters': missing required field 'object'" in err
    assert "Traceback" not in err and not out.exists()


def test_cli_needs_task_or_model(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["statechart"]) == 2
    assert "either a TASK.json or --model" in capsys.readouterr().err
