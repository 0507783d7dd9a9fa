"""03 · The Session API: teach and run the paper's task from Python.

The engine every front end drives (browser, `studio run`, tests) is
``studio.engine.session.Session``: give it a scene and a cell (here the ideal
kinematic arm, no physics), feed it the person's inputs, let time pass, read what
the robot said and what it did. Run: ``python examples/03_python_session.py``.
"""

from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.scene import load_scene


def settle(session: Session) -> None:
    """Let the arm finish what it is doing (hovering to ask, or running the task)."""
    session.advance(1.0)
    while session.busy:
        session.advance(0.1)


scene = load_scene("workbench")
session = Session(scene, kinematic_cell(scene), ghost_cell=kinematic_cell)
session.say("robot, could you pick this and place it inside the box")
session.point("red_cube")  # pointing at a twin, within the fusion window
settle(session)  # the arm approaches what it thinks was meant, and asks
session.confirm(True)  # "Do you mean the red cube?" yes
settle(session)
session.confirm(True)  # "Should it go into the box?" yes
session.say("go")
settle(session)
for turn in session.transcript:
    print(f"{turn.who:>5}: {turn.text}")
print(session.execution_outcome["status"])
