"""Programs: several taught pick-and-place tasks run in order (``teachin-program/1``).

The task model stays one task (the paper's S = (S_a, S_g, S_m)); a program is only the
ordered list of tasks a person taught in one teaching ("put the red cube in the box and
the blue cube in the tray"). Each step is a whole ``teachin-task/1`` document, so every
rule of a task file (values, provenance, the scene check) holds for each step. Schema:
``static/program.schema.json``; docs: ``docs/program.md``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from studio import jsonio, schemas
from studio.formats.statechart import task_chart
from studio.formats.taskfile import TaskFileError, TaughtTask, task_from_json
from studio.scene import Scene

FORMAT = "teachin-program/1"
#: A program has at most this many steps (the schema's maxItems): loading one costs a
#: scene check per step, so a 10,000-step file would take over a minute.
MAX_STEPS = 1000
PROGRAM_REASONS = {"maxItems": f"a program has at most {MAX_STEPS} steps, this one has more"}
#: the largest program file read (500 steps of a few kilobytes each)
MAX_PROGRAM_BYTES = 16 * 1024 * 1024


@dataclass(frozen=True)
class Program:
    """An ordered list of taught tasks in one scene."""

    scene_name: str
    scene_hash: str
    steps: tuple[TaughtTask, ...]
    description: str = ""

    @staticmethod
    def of(steps: Sequence[TaughtTask], description: str = "") -> Program:
        if not steps:
            raise ValueError("a program needs at least one step")
        return Program(steps[0].scene_name, steps[0].scene_hash, tuple(steps), description)

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"format": FORMAT}
        if self.description:
            data["description"] = self.description
        data["scene"] = {"name": self.scene_name, "hash": self.scene_hash}
        data["steps"] = [step.to_json() for step in self.steps]
        return data


def program_chart(program: Program) -> dict[str, Any]:
    """One XState chart for the whole program: a compound state per step holding that step's
    task chart (its final P_r ends the step: ``onDone`` goes to the next), then ``done``."""
    states: dict[str, Any] = {}
    keys = [f"step_{n}" for n in range(1, len(program.steps) + 1)]
    for key, nxt, step in zip(keys, (*keys[1:], "done"), program.steps, strict=True):
        chart = task_chart(step)
        states[key] = {
            "description": chart["description"],
            "initial": chart["initial"],
            "states": chart["states"],
            "onDone": {"target": nxt},
            "meta": chart["meta"],
        }
    states["done"] = {"type": "final", "description": "every step carried out"}
    return {
        "id": f"program_{program.scene_name}",
        "description": f"A program of {len(program.steps)} pick-and-place tasks in scene "
        f"'{program.scene_name}', run in order.",
        "initial": keys[0],
        "states": states,
        "meta": {"scene": {"name": program.scene_name, "hash": program.scene_hash}},
    }


def is_program(data: Any) -> bool:
    """Whether a parsed document says it is a program (else it may be a single task)."""
    return isinstance(data, dict) and data.get("format") == FORMAT


def program_from_json(data: Any, scene: Scene | None = None, where: str = "<program>") -> Program:
    """Validate a program document and each of its steps (as a task file, against ``scene``)."""
    found = schemas.problems(schemas.validator("program"), data, PROGRAM_REASONS)
    if found:
        raise TaskFileError([f"{where}: {schemas.dotted(p.path)}: {p.reason}" for p in found])
    steps = tuple(
        task_from_json(step, scene, where=f"{where}: step {n}")
        for n, step in enumerate(data["steps"], 1)
    )
    return Program(data["scene"]["name"], data["scene"]["hash"], steps, data.get("description", ""))


def load_program(path: str | Path, scene: Scene | None = None) -> Program:
    path = Path(path)
    if not path.exists():
        raise TaskFileError([f"{path}: no such program file"])
    try:
        data = jsonio.loads(jsonio.read_bounded(path, MAX_PROGRAM_BYTES))
    except jsonio.InputFileError as exc:
        raise TaskFileError([str(exc)]) from None
    except jsonio.JsonInputError as exc:
        raise TaskFileError([f"{path}: {exc}"]) from None
    return program_from_json(data, scene, where=str(path))
