"""The task model's vocabulary: the parameters I = {O, Pre, G, F, Post, D, R}, the state
S = (S_a, S_g, S_m), the candidates under confirmation and the effects a transition implies.

Pure data, frozen: :mod:`studio.task.model` holds the paper's transitions over it and
re-exports every name here, so ``model.Param`` and ``model.TaskState`` read as the paper.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from enum import StrEnum
from types import MappingProxyType
from typing import Any


class Param(StrEnum):
    """The paper's input parameters I = {O, Pre, G, F, Post, D, R}."""

    O = "object"  # noqa: E741 - the paper's name
    PRE = "pregrasp"
    G = "grasp"
    F = "force"
    POST = "postgrasp"
    D = "destination"
    R = "release"


#: The order in which parameters are immediately required.
ORDER: tuple[Param, ...] = (Param.O, Param.PRE, Param.G, Param.F, Param.POST, Param.D, Param.R)
#: Parameters whose candidate the arm approaches and a person confirms.
CONFIRMED: frozenset[Param] = frozenset({Param.O, Param.D})
#: Parameters that have a default when nobody teaches them.
DEFAULTABLE: frozenset[Param] = frozenset({Param.PRE, Param.G, Param.F, Param.POST, Param.R})
RELEASE_MODES: tuple[str, ...] = ("drop", "place")
DEFAULT_RELEASE = "place"
#: The bad state of Figure 2: the object was dropped unintentionally.
DROP = "Drop"


class Arm(StrEnum):
    """S_a: where the arm is, named as in the paper."""

    P_1 = "P_1"  # initial, arbitrary configuration
    P_c = "P_c"  # at a candidate under confirmation
    P_o = "P_o"
    P_pre = "P_pre"
    P_g = "P_g"
    P_post = "P_post"
    P_d = "P_d"
    P_r = "P_r"  # final: where the object is released


#: The arm position each parameter's transition reaches (F moves the gripper, not the arm).
ARM_OF: Mapping[Param, Arm] = MappingProxyType(
    {
        Param.O: Arm.P_o,
        Param.PRE: Arm.P_pre,
        Param.G: Arm.P_g,
        Param.POST: Arm.P_post,
        Param.D: Arm.P_d,
        Param.R: Arm.P_r,
    }
)


class Gripper(StrEnum):
    """S_g: the end-effector."""

    OPEN = "Open"
    CLOSED = "Closed"


class Phase(StrEnum):
    TEACH = "teach"
    EXECUTE = "execute"
    DONE = "done"


class TransitionError(ValueError):
    """A transition called where the model does not allow it (a programming error, not user input)."""


# --- effects: what the executor / dialogue must do after a transition -----------------------


@dataclass(frozen=True)
class Approach:
    """Move the arm to candidate ``value`` for ``param`` (S_a = P_c) and ask for confirmation."""

    param: Param
    value: Any


@dataclass(frozen=True)
class MoveTo:
    """Move the arm to ``arm`` for ``param``: an object-relative TCP pose (Pre, G, Post) or D's value."""

    arm: Arm
    param: Param
    value: Any


@dataclass(frozen=True)
class Close:
    """Close the gripper with ``force`` newtons (S_g = Closed)."""

    force: Any


@dataclass(frozen=True)
class Release:
    """Go to P_r as ``mode`` says ("drop": let go above D; "place": set down) and open (S_g = Open)."""

    mode: Any


@dataclass(frozen=True)
class Open:
    """Open the gripper (after a drop, so that the object can be grasped again)."""


@dataclass(frozen=True)
class Request:
    """Ask the person for ``param`` (no candidate is left, or the object must be found again)."""

    param: Param


@dataclass(frozen=True)
class Ready:
    """O and D are confirmed: the task is complete enough to execute."""


@dataclass(frozen=True)
class Refused:
    """``param`` was not taken; ``reason`` is a code ("executing": O/D cannot change mid-task)."""

    param: Param
    reason: str


Effect = Approach | MoveTo | Close | Release | Open | Request | Ready | Refused
Defaults = Callable[[Any], Mapping[Param, Any]]
"""Given the object's value, the defaults for Pre, G, F, Post (and optionally R)."""


def _frozen(d: Mapping[Any, Any] | None = None) -> Mapping[Any, Any]:
    return MappingProxyType(dict(d or {}))


@dataclass(frozen=True)
class Candidate:
    """A candidate C_o / C_d under confirmation, the others still to offer, and the pending i^k."""

    param: Param
    value: Any
    queue: tuple[Any, ...] = ()
    extra: Mapping[Param, Any] = field(default_factory=_frozen)


@dataclass(frozen=True)
class Candidates:
    """Several candidates for O or D in one input ("the cube" when there are two), best first."""

    values: tuple[Any, ...]


@dataclass(frozen=True)
class TaskState:
    """S = (S_a, S_g, S_m) plus what the model needs to choose the next transition.

    ``memory`` holds the values of S_m; ``confirmed`` which of O/D were confirmed
    or guided (a D given as an extra is remembered but not yet confirmed);
    ``done`` the transitions taken in this phase; ``previous`` the state before
    the last recorded transition, for :func:`undo`.
    """

    arm: Arm = Arm.P_1
    gripper: Gripper = Gripper.OPEN
    memory: Mapping[Param, Any] = field(default_factory=_frozen)
    confirmed: frozenset[Param] = frozenset()
    done: tuple[Param, ...] = ()
    candidate: Candidate | None = None
    excluded: Mapping[Param, frozenset[Any]] = field(default_factory=_frozen)
    defaults: Mapping[Param, Any] = field(
        default_factory=lambda: _frozen({Param.R: DEFAULT_RELEASE})
    )
    phase: Phase = Phase.TEACH
    bad: str | None = None
    defaults_for: Defaults | None = field(default=None, compare=False, repr=False)
    previous: TaskState | None = field(default=None, compare=False, repr=False)

    @property
    def S_a(self) -> Arm:  # noqa: N802 - the paper's name
        return self.arm

    @property
    def S_g(self) -> Gripper:  # noqa: N802
        return self.gripper

    @property
    def S_m(self) -> frozenset[Param]:  # noqa: N802
        """The set of processed parameters (their values are in ``memory``)."""
        return frozenset(self.memory)


Step = tuple[TaskState, tuple[Effect, ...]]
