"""The layers hold, and the contract that says so is real.

The engine, the UI and the non-physics back ends load no pybullet; every module of
``studio`` is in the layer contract; each contract fails when a forbidden import is made
(in a scratch copy of the package, so the tree under test is never touched); the task
state has one writer.
"""

from __future__ import annotations

import ast
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CONTRACTS = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]


#: Module groups that must load no pybullet, imported in this order in one process.
NO_PYBULLET = (
    "studio.engine.session, studio.ui.app, studio.ui.modes",
    "studio.joint.view, studio.joint.view_cell, studio.joint.view_scene",
    "studio.kinematic, studio.tracked_world, studio.remote.client, studio.remote.server",
    "studio.cli.cells, studio.cli.parse",
)


def test_no_pybullet_behind_these_imports() -> None:
    """One interpreter imports each group in turn and names the first that loaded pybullet."""
    code = "import importlib, sys\n" + "".join(
        f"[importlib.import_module(m.strip()) for m in {group!r}.split(',')]\n"
        f"assert 'pybullet' not in sys.modules, 'pybullet loaded by ' + {group!r}\n"
        for group in NO_PYBULLET
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]


def test_a_session_on_the_kinematic_arm_never_loads_pybullet() -> None:
    code = (
        "import sys\n"
        "from studio.scene import load_scene\n"
        "from studio.kinematic import kinematic_cell\n"
        "from studio.engine.session import Session\n"
        "scene = load_scene()\n"
        "s = Session(scene, kinematic_cell(scene), ghost_cell=kinematic_cell)\n"
        "def settle():\n"
        "    for _ in range(90): s.advance(1 / 30)\n"
        "s.say('pick the red cube and put it in the box'); settle()\n"
        "s.confirm(True); settle(); s.confirm(True); settle(); s.say('go')\n"
        "for _ in range(2000):\n"
        "    s.advance(1 / 30)\n"
        "    if s.dialogue_state == 'Done': break\n"
        "assert s.execution_outcome['status'] == 'success', s.execution_outcome\n"
        "assert 'pybullet' not in sys.modules\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr


def _layered() -> set[str]:
    layers = next(c for c in CONTRACTS["contracts"] if c["type"] == "layers")["layers"]
    return {m.strip() for layer in layers for m in layer.replace(":", "|").split("|")}


def test_every_module_of_studio_is_in_the_layer_contract() -> None:
    top = {
        f"studio.{p.stem if p.is_file() else p.name}"
        for p in (REPO / "studio").iterdir()
        if (p.suffix == ".py" and p.stem != "__init__") or (p / "__init__.py").is_file()
    }
    assert top - _layered() == set(), "modules in no layer"
    assert _layered() - top == set(), "layers naming modules that do not exist"


#: A forbidden import per contract, and the words lint-imports says when it is broken.
VIOLATIONS = [
    ("engine/session.py", "import studio.kinematic", "Only the command line builds a back end"),
    ("study/metrics.py", "import studio.ui.app", "Layers:"),
    ("dialogue/grounding.py", "import studio.motion.planner", "The dialogue moves no arm"),
    ("task/model.py", "import numpy", "The task model is pure"),
    ("pose.py", "import viser", "The core and the seam use no UI library"),
    ("execution/skill.py", "import pybullet", "pybullet only in the simulator"),
    ("world/queries.py", "import studio.formats.taskfile", "Layers:"),
]


@pytest.fixture(scope="module")
def broken_copy(tmp_path_factory: pytest.TempPathFactory) -> str:
    """lint-imports' report on a scratch copy of studio/ with every violation above made."""
    tool = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which(
        "lint-imports"
    )
    if tool is None:
        pytest.fail("lint-imports is in the [test] extras (pip install -e '.[test]')")
    root = tmp_path_factory.mktemp("contract")
    shutil.copytree(REPO / "studio", root / "studio", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copy2(REPO / "pyproject.toml", root / "pyproject.toml")
    for module, line, _ in VIOLATIONS:
        path = root / "studio" / module
        path.write_text(path.read_text() + f"\n{line}  # a forbidden import\n")
    proc = subprocess.run(
        [tool, "--no-cache"],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=300,
        env={"PYTHONPATH": str(root), "PATH": str(Path(sys.executable).parent) + ":/usr/bin:/bin"},
    )
    assert proc.returncode != 0, proc.stdout[-3000:]
    return proc.stdout


@pytest.mark.parametrize(("module", "line", "contract"), VIOLATIONS)
def test_each_contract_fails_on_a_forbidden_import(
    broken_copy: str, module: str, line: str, contract: str
) -> None:
    broken = broken_copy.split("Broken contracts", 1)[-1]
    importer = "studio." + module.removesuffix(".py").replace("/", ".")
    imported = line.split()[-1]
    assert contract in broken, broken_copy[-3000:]
    assert f"{importer} -> {imported}" in broken, broken[-3000:]


#: The modules that send the task machine events; none may assign the task state itself.
SENDERS = ("dialogue", "execution", "engine", "ui", "cli")


def test_only_the_task_machine_writes_the_task_state() -> None:
    """No ``x.state = ...`` or ``x.after_drop = ...`` on a teaching or the machine outside
    :mod:`studio.task.machine` (the executor once did it in seven places)."""
    offenders = []
    for package in SENDERS:
        for path in (REPO / "studio" / package).rglob("*.py"):
            for node in ast.walk(ast.parse(path.read_text())):
                targets = node.targets if isinstance(node, ast.Assign) else []
                if isinstance(node, (ast.AugAssign, ast.AnnAssign)):
                    targets = [node.target]
                for target in targets:
                    for sub in ast.walk(target):
                        if isinstance(sub, ast.Attribute) and sub.attr in ("state", "after_drop"):
                            if "teaching" in ast.unparse(sub.value) or "machine" in ast.unparse(
                                sub.value
                            ):
                                offenders.append(f"{path.relative_to(REPO)}:{node.lineno}")
    assert offenders == []


def test_the_executor_knows_no_dialogue() -> None:
    tree = ast.parse((REPO / "studio/execution/executor.py").read_text())
    imported = {
        n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module is not None
    }
    assert not {m for m in imported if m.startswith("studio.dialogue")}
