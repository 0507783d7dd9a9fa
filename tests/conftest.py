"""Shared fixtures (scenes, a simulated robot: the real pybullet world, not a mock) and the tiers.

The fast tier (``python -m pytest -m fast -n 2``) is every test of the modules in
:data:`FAST_MODULES` that needs no physics, browser, broker, wheel, fuzzing or speech:
the engine, the dialogue, the task model, the formats and the seam on the kinematic arm.
A test is ``physics`` when it uses the ``sim_robot`` fixture, is parametrised with the
``sim`` back end (or ``sim_cell``), or says so with its own mark; ``tests/house/test_static.py`` checks that the
tier stays at least :data:`FAST_TIER_MINIMUM` tests.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import pytest

from studio.scene import Scene, load_scene

ROOT = Path(__file__).resolve().parent.parent
#: fixtures shared across folders: the in-process browser studio (tests/ui, tests/urscript)
pytest_plugins = ("ui_app",)
# The MQTT robot's ledger of executed commands (studio/remote/ledger.py) goes to a folder of
# this test run, never to the user's ~/.local/state, for every test and the processes it starts.
os.environ.setdefault("TEACHIN_STATE", tempfile.mkdtemp(prefix="teachin-state-"))

#: The modules whose tests make the fast tier (less those that need a heavy part).
FAST_MODULES = frozenset(
    {
        "test_alike_dialogue", "test_grounding", "test_imports", "test_joint_dynamics",
        "test_joint_task", "test_kinematic", "test_kinematics", "test_language",
        "test_layers", "test_logical_form", "test_nlu_real_corpus", "test_nlu_sets", "test_phenomena",
        "test_relations", "test_pointing", "test_program", "test_readme",
        "test_robustness_numbers", "test_robustness_paths", "test_robustness_sessions",
        "test_scene", "test_scripted_sessions", "test_session", "test_sizes", "test_statechart",
        "test_step_clock", "test_storage", "test_task_machine", "test_task_model",
        "test_taskfile", "test_timing", "test_collision_check", "test_urscript_attacks",
        "test_parse_reply", "test_reset_scene", "test_pose_labels", "test_export_force",
        "test_speech_fusion",
    }
)  # fmt: skip
#: Marks of the tiers that need a heavy part: none of them is fast.
HEAVY_MARKS = ("physics", "browser", "mqtt", "slow", "fuzz", "speech", "matrix")
FAST_TIER_MINIMUM = 300


def _uses_physics(item: pytest.Item) -> bool:
    params = getattr(getattr(item, "callspec", None), "params", {})
    fixtures = getattr(item, "fixturenames", ())
    sim_param = any(v == "sim" or getattr(v, "__name__", "") == "sim_cell" for v in params.values())
    return "sim_robot" in fixtures or "sim" in fixtures or sim_param


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Mark physics and fast before ``-m`` selects (tryfirst: ahead of pytest's own hook)."""
    for item in items:
        if _uses_physics(item):
            item.add_marker(pytest.mark.physics)
        module = item.path.stem
        if module in FAST_MODULES and not any(item.get_closest_marker(m) for m in HEAVY_MARKS):
            item.add_marker(pytest.mark.fast)


@pytest.fixture(scope="session")
def scene() -> Scene:
    return load_scene()


@pytest.fixture()
def write_scene(tmp_path):
    """Write a scene document to a file and return its path."""

    def _write(doc, name: str = "scene.json") -> Path:
        path = tmp_path / name
        path.write_text(doc if isinstance(doc, str) else json.dumps(doc))
        return path

    return _write


@pytest.fixture()
def sim_robot(scene):
    from studio.sim.robot import SimRobot

    robot = SimRobot(scene)
    yield robot
    robot.close()


@pytest.fixture
def broker():
    """A private Mosquitto on a free loopback port (the real broker, never the system one)."""
    from studio.remote.broker import Broker, BrokerError

    try:
        b = Broker().start()
    except BrokerError as exc:
        pytest.fail(f"these tests need Mosquitto (Debian package 'mosquitto'): {exc}")
    yield b
    b.close()


def _language(scene_file: str):
    from studio.dialogue.language import LanguageModel
    from studio.paths import SCENES_DIR

    return LanguageModel(load_scene(SCENES_DIR / scene_file))


@pytest.fixture(scope="session")
def bench():
    """The language model of the default work bench."""
    return _language("workbench.json")


@pytest.fixture(scope="session")
def kitchen():
    return _language("kitchen.json")


@pytest.fixture(scope="session")
def workshop():
    return _language("workshop.json")


@pytest.fixture(scope="session")
def office():
    return _language("office.json")
