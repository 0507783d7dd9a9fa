"""Joint-action mode: behavioral-dynamics pick-and-place shared by a robot and a co-actor.

Pure numpy.  ``task.JointTask`` is the simulation a UI steps in real time;
``experiment.run_study`` reproduces the paper's HRI study headless.
"""

from .agent import ActorParams, PersonPopulation, RobotDefaults, browser_person
from .dynamics import SWITCH_ALPHA, SteeringParams, fixed_points
from .task import JointState, JointTask, Phase, TaskConfig

__all__ = [
    "SWITCH_ALPHA",
    "ActorParams",
    "JointState",
    "JointTask",
    "PersonPopulation",
    "Phase",
    "RobotDefaults",
    "SteeringParams",
    "TaskConfig",
    "browser_person",
    "fixed_points",
]
