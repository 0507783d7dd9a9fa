"""``studio statechart``: a taught task, or the whole task model, as an XState state chart.

    studio statechart TASK.json [--scene FILE] [-o OUT.json]     (a task, or a program's steps)
    studio statechart --model [-o OUT.json]

A task file that cannot be loaded exits with status 2 and its problems, one a
line, on stderr; nothing is written.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path
from typing import Any

from studio import jsonio
from studio.cli import fail, warn
from studio.formats.program_file import is_program, load_program, program_chart
from studio.formats.statechart import model_chart, task_chart
from studio.formats.taskfile import TaskFileError, load_task
from studio.scene import Scene, SceneError, load_scene


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("task", nargs="?", type=Path, help="a taught task file (teachin-task/1)")
    parser.add_argument(
        "--model", action="store_true", help="write the whole task model (the paper's Figure 2)"
    )
    parser.add_argument(
        "--scene",
        type=Path,
        help="scene file, or a shipped scene's name (default: the scene the task names)",
    )
    parser.add_argument("-o", "--output", type=Path, help="write here instead of to stdout")


def run(args: argparse.Namespace) -> int:
    if args.model == (args.task is not None):
        return fail("statechart", "give either a TASK.json or --model")
    try:
        chart = model_chart() if args.model else _task_chart(args.task, args.scene)
    except (TaskFileError, SceneError) as exc:
        return fail("statechart", str(exc))
    return _write(chart, args.output)


def _task_chart(task_path: Path, scene_path: Path | None) -> dict[str, Any]:
    scene = load_scene(scene_path) if scene_path else None
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        chart = _chart_of(task_path, scene)
    for w in caught:
        warn("statechart", str(w.message))
    return chart


def _chart_of(path: Path, scene: Scene | None) -> dict[str, Any]:
    """A task file's chart, or for a program (``teachin-program/1``) one chart of all its steps."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        data = None  # load_task says what is wrong with the file
    if is_program(data):
        return program_chart(load_program(path, scene))
    return task_chart(load_task(path, scene))


def _write(chart: dict[str, Any], output: Path | None) -> int:
    text = json.dumps(chart, indent=2, ensure_ascii=False) + "\n"
    if output is None:
        sys.stdout.write(text)
        return 0
    try:
        jsonio.write_atomic(output, text)
    except OSError as exc:
        return fail("statechart", f"{output}: cannot write the state chart ({exc.strerror})")
    print(f"wrote {output}", file=sys.stderr)
    return 0
