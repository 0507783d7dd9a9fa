"""Actors of the joint task: the robot, a simulated person, and a person in the browser.

All three are described by the same ``ActorParams``, because the paper drives the robot
with the very model that was fitted to people: what differs between a Kinova arm and a
person is only speed, reach, noise and bias.  ``external`` marks an actor whose hand
position comes from outside (the browser marker, the paper's Polhemus sensor) instead
of being integrated.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from .dynamics import SteeringParams

Partner = Literal["robot", "person"]


@dataclass(frozen=True)
class ActorParams:
    """Everything one actor brings to the task (units: m, s, rad)."""

    steering: SteeringParams = field(default_factory=SteeringParams)
    #: maximum reach R, the normaliser of distances in alpha_k
    reach: float = 0.8
    #: sigma_k scales the normalised distance difference into the cubic's range
    sigma1: float = 3.0
    sigma2: float = 1.5
    #: delta_k shifts alpha_k; negative: "I'd rather do it myself"
    delta1: float = 0.0
    delta2: float = 0.0
    #: diffusion amplitude of the selection states (1/sqrt(s))
    selection_noise: float = 0.15
    #: diffusion amplitude of the heading acceleration (rad/s^1.5)
    heading_noise: float = 0.0
    #: dwell on the object needed to grasp it (gripper / hand closing time)
    grasp_time: float = 0.3
    #: dwell at the target or pass location needed to let go (placing carefully)
    release_time: float = 0.3
    #: True: the hand position is set from outside every step
    external: bool = False


@dataclass(frozen=True)
class RobotDefaults:
    """The Kinova Mico of the paper: slow, gripper-paced, unbiased (delta = 0).

    The Mico's nominal reach is 0.7 m; ``reach`` is the normaliser R_r of alpha and is
    calibrated to 0.8 (equal to the people's), because any asymmetry in R shifts both
    who picks up and how often the robot passes away from the paper's ~50%.
    """

    v_max: float = 0.32
    speed_omega: float = 4.0
    reach: float = 0.8
    grasp_time: float = 0.6
    release_time: float = 0.6
    selection_noise: float = 0.15
    sigma1: float = 3.0
    sigma2: float = 1.5

    def actor(self) -> ActorParams:
        steering = SteeringParams(v_max=self.v_max, speed_omega=self.speed_omega)
        return ActorParams(
            steering=steering,
            reach=self.reach,
            grasp_time=self.grasp_time,
            release_time=self.release_time,
            selection_noise=self.selection_noise,
            sigma1=self.sigma1,
            sigma2=self.sigma2,
        )


@dataclass(frozen=True)
class PersonPopulation:
    """Between-participant distributions of simulated people (mean, sd pairs).

    The means of ``delta2`` depend on the partner: the paper found people passed more
    to the robot (39%) than to another person (24%) without saying why, so the model
    carries that as a partner-dependent self-reliance bias (calibrated, not derived).
    ``delta1_drift`` is added per block after the first: people picked up a little
    more in block 2 (53% vs 50%).
    """

    v_max: tuple[float, float] = (0.55, 0.05)
    reach: tuple[float, float] = (0.8, 0.02)
    delta1: tuple[float, float] = (0.3, 0.0)
    delta1_drift: float = -0.06
    delta2_with_robot: tuple[float, float] = (-0.3, 0.25)
    delta2_with_person: tuple[float, float] = (-0.65, 0.25)
    speed_omega: float = 6.0
    heading_noise: float = 0.4
    selection_noise: float = 0.2
    grasp_time: float = 0.3
    release_time: tuple[float, float] = (1.2, 1.0)
    sigma1: float = 3.0
    sigma2: float = 1.5

    def draw(self, rng: np.random.Generator, partner: Partner) -> ActorParams:
        """One participant; the order of draws is fixed so studies are reproducible."""
        d2 = self.delta2_with_robot if partner == "robot" else self.delta2_with_person
        v_max = max(0.15, rng.normal(*self.v_max))
        steering = SteeringParams(v_max=v_max, speed_omega=self.speed_omega)
        return ActorParams(
            steering=steering,
            reach=max(0.5, rng.normal(*self.reach)),
            delta1=rng.normal(*self.delta1),
            delta2=rng.normal(*d2),
            selection_noise=self.selection_noise,
            heading_noise=self.heading_noise,
            grasp_time=self.grasp_time,
            release_time=max(0.1, rng.normal(*self.release_time)),
            sigma1=self.sigma1,
            sigma2=self.sigma2,
        )


def for_block(person: ActorParams, block: int, population: PersonPopulation) -> ActorParams:
    """The participant as they act in block ``block`` (0-based): practice shifts delta1."""
    return replace(person, delta1=person.delta1 + block * population.delta1_drift)


def browser_person(reach: float = 0.8) -> ActorParams:
    """A person whose hand is the browser marker; only reach (for alpha) matters."""
    return ActorParams(reach=reach, grasp_time=0.2, release_time=0.2, external=True)
