"""The browser studio without a browser, for tests: a real viser server on port 0 and a session.

Shared by tests/ui and tests/urscript (its fixtures are imported by name into a test module).
"""

from __future__ import annotations

import numpy as np
import pytest
import viser
from cells import new_session

from studio.ui.app import StudioApp
from studio.ui.view import camera_start

SENTENCE = "robot, could you pick this and place it inside the box"


@pytest.fixture(scope="module")
def urdf():
    from studio.ur10.model import load_yourdfpy

    return load_yourdfpy()


@pytest.fixture()
def studio(scene, urdf, tmp_path):

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = new_session(scene)
    app = StudioApp(session, server, autosave=tmp_path / "autosave.json", urdf=urdf)
    yield app
    app.close()
    server.stop()
    session.cell.close()


def advance(app: StudioApp, seconds: float) -> None:
    for _ in range(int(seconds * 60)):
        app.session.advance(1 / 60)
    app.publish()


def point_at(app: StudioApp, twin_id: str) -> np.ndarray | None:
    """Click as the person would: a ray from the starting camera through the twin's centre."""
    eye, _ = camera_start(app.session.scene)
    target = np.asarray(app.session.scene.twin(twin_id).position)
    return app.point_ray(eye, target - np.asarray(eye))


def teach_by_pointing(app: StudioApp) -> None:
    """The paper's sentence, a click on the red cube, Yes to every Confirm."""
    app.panels.command.value = SENTENCE
    app.panels.send.value = True
    point_at(app, "red_cube")
    app.settle()
    for _ in range(4):
        if app.session.dialogue_state != "Confirm":
            break
        advance(app, 1.0)
        app.panels.yes.value = True
        app.settle()
