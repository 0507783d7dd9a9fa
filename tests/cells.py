"""Building sessions and robot cells for the tests, one place for every test file."""

from __future__ import annotations

from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.robot import Cell
from studio.scene import Scene


def new_cell(scene: Scene, backend: str = "sim") -> Cell:
    """A robot cell of the named back end: ``sim`` (pybullet) or ``kinematic`` (the ideal arm)."""
    if backend == "kinematic":
        from studio.kinematic import kinematic_cell

        return kinematic_cell(scene)
    from studio.sim.robot import sim_cell

    return sim_cell(scene)


def new_session(scene: Scene, backend: str = "kinematic") -> Session:
    return Session(scene, new_cell(scene, backend), ghost_cell=kinematic_cell)


def settle(s: Session, limit: float = 120.0) -> None:
    """Let the session's time pass until the arm and any execution are still (or ``limit`` s)."""
    t = 0.0
    while s.busy and t < limit:
        s.advance(1 / 30)
        t += 1 / 30


def robot_lines(s: Session) -> list[str]:
    """Everything the robot said, in order."""
    return [t.text for t in s.transcript if t.who == "robot"]
