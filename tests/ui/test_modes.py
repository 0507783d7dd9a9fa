"""One studio, two modes: switching keeps each mode's state."""

from __future__ import annotations

import viser
from cells import new_session

from studio.joint.view import JointActionMode
from studio.task.model import Param
from studio.ui.app import StudioApp
from studio.ui.modes import JOINT_ACTION, TEACH_IN, ModeSwitch


def test_switching_modes_keeps_each_state(scene, tmp_path):
    from studio.ur10.model import load_yourdfpy

    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    session = new_session(scene)
    app = StudioApp(session, server, autosave=tmp_path / "a.json", urdf=load_yourdfpy())
    joint = JointActionMode(server, scene)
    switch = ModeSwitch(server, app, joint)
    try:
        session.say("pick the red cube")
        session.confirm(True)
        assert session.state.memory[Param.O] == "red_cube"
        switch.switch(JOINT_ACTION)
        assert app.paused and joint.active and not app.gizmo.handle.visible
        assert switch.buttons[JOINT_ACTION].color is None  # the active one in the brand colour
        assert switch.buttons[TEACH_IN].color == "gray"
        for _ in range(30):
            joint.advance(1 / 30)
        t_joint = joint.state().time
        assert t_joint > 0.5
        clock = session.clock
        app._tick_clock()  # noqa: SLF001 - the studio clock thread's tick: paused, it must not run
        assert session.clock == clock
        switch.switch(TEACH_IN)
        assert not app.paused and not joint.active and app.gizmo.handle.visible
        assert session.state.memory[Param.O] == "red_cube"  # nothing taught was touched
        switch.switch(JOINT_ACTION)
        assert joint.state().time == t_joint  # the model was paused, not reset
    finally:
        joint.close()
        app.close()
        server.stop()
        session.cell.close()
