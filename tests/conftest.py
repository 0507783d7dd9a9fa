"""Shared fixtures: scenes and a simulated robot (the real pybullet world, not a mock)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from studio.scene import Scene, load_scene

ROOT = Path(__file__).resolve().parent.parent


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
