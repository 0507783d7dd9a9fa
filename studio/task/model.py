"""The pick-and-place task model of the paper (section 3.1), as pure immutable Python.

A state is the triple S = (S_a, S_g, S_m): the arm's position (:class:`Arm`:
P_1, P_c, P_o, P_pre, P_g, P_post, P_d, P_r), the gripper (:class:`Gripper`:
Open/Closed) and the memory of processed parameters I = {O, Pre, G, F, Post,
D, R} with their values. Every transition of the paper is one function here
that returns the next state and the robot-level :data:`Effect` s it implies:

==========================================  =====================================
paper                                       here
==========================================  =====================================
f(i^k \\ p) -> S_m ∪ i^k                     :func:`f_extend`
f(O ∪ i^k), f(D ∪ i^k): approach C_o / C_d   :func:`f_propose` then :func:`f_confirm`
f(F ∪ i^k) -> S_g = Closed                   :func:`f_force`
f(p ∈ {Pre, G, Post, R} ∪ i^k) -> S_a = P_p  :func:`f_pose`
f(p ∈ {O, D}) guided -> S_a = P_p            :func:`f_guided`
"Drop" (a dark, bad state of Figure 2)       :func:`f_drop`, :func:`f_recover`
==========================================  =====================================

:func:`give` is the dispatcher a dialogue calls with whatever parameters came
in one input: it takes the immediately required one (:func:`required`, order
O -> Pre -> G -> F -> Post -> D -> R) and keeps the rest in memory.

Two phases, because a person teaches before the robot executes:

- **teach**: Pre, G, F, Post and R have defaults (derived from the object's
  descriptor by the injected ``defaults_for``; R defaults to ``"place"``), so
  only O and D are *required*; each is approached (S_a = P_c) and confirmed.
  Without defaults the teach phase walks the paper's cycle literally.
- **execute** (:func:`execute`, then :func:`step` until :func:`finished`):
  walks Pre, G, F, Post, D (already confirmed: S_a = P_d without asking), R,
  using taught values and defaults alike.

The model knows nothing of text, clicks, pybullet or scenes: values are opaque
(a twin id, a :class:`~studio.pose.Pose`, newtons, ...) and must be hashable so
that rejected candidates can be excluded.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import replace
from functools import wraps
from typing import Any

from studio.task.state import (
    ARM_OF,
    CONFIRMED,
    DEFAULT_RELEASE,
    DEFAULTABLE,
    DROP,
    ORDER,
    RELEASE_MODES,
    Approach,
    Arm,
    Candidate,
    Candidates,
    Close,
    Defaults,
    Effect,
    Gripper,
    MoveTo,
    Open,
    Param,
    Phase,
    Ready,
    Refused,
    Release,
    Request,
    Step,
    TaskState,
    TransitionError,
    _frozen,
)

__all__ = [
    "ARM_OF",
    "Approach",
    "Arm",
    "CONFIRMED",
    "Candidate",
    "Candidates",
    "Close",
    "DEFAULTABLE",
    "DEFAULT_RELEASE",
    "DROP",
    "Defaults",
    "Effect",
    "Gripper",
    "MoveTo",
    "ORDER",
    "Open",
    "Param",
    "Phase",
    "RELEASE_MODES",
    "Ready",
    "Refused",
    "Release",
    "Request",
    "Step",
    "TaskState",
    "TransitionError",
]


def reset(defaults_for: Defaults | None = None) -> TaskState:
    """The initial state S_1 = (P_1, Open, ∅)."""
    return TaskState(defaults_for=defaults_for)


def _recorded(fn: Callable[..., Step]) -> Callable[..., Step]:
    """Remember the input state so that :func:`undo` returns to it (nested calls collapse into one)."""

    @wraps(fn)
    def wrapper(state: TaskState, *args: Any, **kwargs: Any) -> Step:
        new, effects = fn(state, *args, **kwargs)
        return replace(new, previous=state), effects

    return wrapper


def undo(state: TaskState) -> TaskState:
    """The state before the last transition (the arm is not moved: the executor decides how)."""
    return state.previous if state.previous is not None else state


# --- queries ----------------------------------------------------------------------------------


def required(state: TaskState) -> Param | None:
    """The immediately required parameter p, or None (teach: ready to execute; execute: finished)."""
    if state.bad:
        return Param.O
    if state.phase is Phase.DONE:
        return None
    for p in ORDER:
        if p in state.done:
            continue
        if state.phase is Phase.TEACH and (p in state.confirmed or _deferred(state, p)):
            continue
        return p
    return None


def _deferred(state: TaskState, p: Param) -> bool:
    """While teaching, a parameter with a value already (taught or default) waits for execution."""
    return p not in CONFIRMED and (p in state.memory or p in state.defaults)


def missing(state: TaskState) -> tuple[Param, ...]:
    """What must still be taught before the task can execute, in the paper's order."""
    return tuple(
        p
        for p in ORDER
        if (p in CONFIRMED and p not in state.confirmed)
        or (p not in CONFIRMED and p not in state.memory and p not in state.defaults)
    )


def ready(state: TaskState) -> bool:
    """Teaching is complete enough to execute: nothing missing, nothing under confirmation, no drop."""
    return (
        state.phase is Phase.TEACH
        and not state.bad
        and state.candidate is None
        and not missing(state)
    )


def finished(state: TaskState) -> bool:
    return state.phase is Phase.DONE


def value(state: TaskState, p: Param) -> Any:
    """The value execution uses for ``p``: the taught one, else the default (None if neither)."""
    return state.memory[p] if p in state.memory else state.defaults.get(p)


def remaining(state: TaskState) -> tuple[Param, ...]:
    """The execution transitions still to take, in order."""
    if state.phase is Phase.DONE:
        return ()
    start = () if state.phase is Phase.EXECUTE else _EXECUTION_START
    return tuple(p for p in ORDER if p not in state.done and p not in start)


_EXECUTION_START: tuple[Param, ...] = (Param.O,)


# --- transitions ------------------------------------------------------------------------------


def _params(params: Mapping[Any, Any] | None) -> dict[Param, Any]:
    return {Param(k): v for k, v in (params or {}).items()}


def _remember(state: TaskState, params: Mapping[Param, Any]) -> TaskState:
    """S_m ∪ i^k. A new value for O or D takes back its confirmation (it must be confirmed again)."""
    if not params:
        return state
    changed = {p for p in params if p in CONFIRMED and state.memory.get(p, _NOTHING) != params[p]}
    return replace(
        state,
        memory=_frozen({**state.memory, **params}),
        confirmed=state.confirmed - changed,
        done=tuple(p for p in state.done if p not in changed),
    )


_NOTHING = object()


@_recorded
def f_extend(state: TaskState, params: Mapping[Param, Any]) -> Step:
    """f(i^k \\ p) -> S_m+1 = S_m ∪ i_1 ∪ ... ∪ i_k: no movement, the memory only grows."""
    return _remember(state, _params(params)), ()


@_recorded
def f_propose(
    state: TaskState, p: Param, candidates: Iterable[Any], extra: Mapping[Param, Any] | None = None
) -> Step:
    """f(O ∪ i^k) / f(D ∪ i^k), first half: approach the first candidate not excluded (S_a = P_c).

    With no candidate left the extras still join the memory and ``p`` is requested again.
    """
    p = Param(p)
    if p not in CONFIRMED:
        raise TransitionError(f"only {Param.O.name} and {Param.D.name} are confirmed, not {p.name}")
    excluded = state.excluded.get(p, frozenset())
    offered = tuple(c for c in candidates if c not in excluded)
    extra = _params(extra)
    if not offered:
        return replace(_remember(state, extra), candidate=None), (Request(p),)
    first, *rest = offered
    candidate = Candidate(p, first, tuple(rest), _frozen(extra))
    return replace(state, arm=Arm.P_c, candidate=candidate, bad=None), (Approach(p, first),)


@_recorded
def f_confirm(state: TaskState, accepted: bool, extra: Mapping[Param, Any] | None = None) -> Step:
    """f(O ∪ i^k) / f(D ∪ i^k), second half: the person's answer about the approached candidate.

    Accepted (C = O): S_a = P_o / P_d, S_m ∪ p ∪ i^k. Rejected: S_a = P_c, S_m \\ C ∪ i^k, the
    candidate is excluded and the next one offered (a new value for p in ``extra`` first),
    else p is requested again.
    """
    c = state.candidate
    if c is None:
        raise TransitionError("there is no candidate to confirm")
    extra = {**c.extra, **_params(extra)}
    if accepted:
        extra.pop(c.param, None)
        return _arrive(_remember(state, extra), c.param, c.value), ()
    return _reject(state, c, extra)


def _reject(state: TaskState, c: Candidate, extra: dict[Param, Any]) -> Step:
    excluded = {**state.excluded, c.param: state.excluded.get(c.param, frozenset()) | {c.value}}
    memory = {p: v for p, v in state.memory.items() if not (p == c.param and v == c.value)}
    corrected = (extra.pop(c.param),) if c.param in extra else ()
    state = replace(
        state, arm=Arm.P_c, candidate=None, excluded=_frozen(excluded), memory=_frozen(memory)
    )
    state = _remember(state, extra)
    return f_propose(state, c.param, corrected + c.queue)


def _arrive(state: TaskState, p: Param, val: Any) -> TaskState:
    """S_a = P_p, S_m ∪ p; O also brings its descriptor defaults and ends a drop."""
    state = _remember(state, {p: val})
    state = replace(
        state,
        arm=ARM_OF[p],
        candidate=None,
        confirmed=state.confirmed | ({p} & CONFIRMED),
        done=(*state.done, p),
    )
    if p is Param.O:
        state = replace(state, bad=None, defaults=_defaults(state, val))
    return state


def _defaults(state: TaskState, obj: Any) -> Mapping[Param, Any]:
    derived = dict(state.defaults_for(obj)) if state.defaults_for else {}
    return _frozen({Param.R: DEFAULT_RELEASE, **_params(derived)})


@_recorded
def f_force(state: TaskState, force: Any, extra: Mapping[Param, Any] | None = None) -> Step:
    """f(F ∪ i^k) -> S_g+1 = Closed ∧ S_m+1 = S_m ∪ F ∪ i^k (it re-opens only after Release)."""
    if state.gripper is Gripper.CLOSED:
        raise TransitionError("the gripper is already closed")
    state = _remember(state, {**_params(extra), Param.F: force})
    return replace(state, gripper=Gripper.CLOSED, done=(*state.done, Param.F)), (Close(force),)


@_recorded
def f_pose(state: TaskState, p: Param, val: Any, extra: Mapping[Param, Any] | None = None) -> Step:
    """f(p ∈ {Pre, G, Post, R} ∪ i^k) -> S_a+1 = P_p ∧ S_m+1 = S_m ∪ p ∪ i^k.

    The paper writes S_m ∪ i^k; p joins too, or S_m would never reach I. Release re-opens
    the gripper and ends the task.
    """
    p = Param(p)
    if p not in (Param.PRE, Param.G, Param.POST, Param.R):
        raise TransitionError(f"f_pose takes Pre, G, Post or R, not {p.name}")
    state = _remember(state, {**_params(extra), p: val})
    state = replace(state, arm=ARM_OF[p], done=(*state.done, p))
    if p is Param.R:
        return replace(state, gripper=Gripper.OPEN, phase=Phase.DONE), (Release(val),)
    return state, (MoveTo(ARM_OF[p], p, val),)


@_recorded
def f_guided(state: TaskState, p: Param, val: Any) -> Step:
    """f(p ∈ {O, D}) guided -> S_a+1 = P_p ∧ S_m+1 = S_m ∪ p: no confirmation, no extras.

    The person moved the arm there, so there is nothing for the robot to do.
    """
    p = Param(p)
    if p not in CONFIRMED:
        raise TransitionError(f"guiding bypasses confirmation for O and D only, not {p.name}")
    return _arrive(state, p, val), ()


@_recorded
def f_drop(state: TaskState) -> Step:
    """The object fell unintentionally: into the bad state "Drop".

    O leaves S_m (it moved, so it must be found and confirmed again); everything else taught
    stays (poses are object-relative, D did not move). S_a stays, S_g = Open so that the
    gripper can grasp again. The task goes back to teaching; nothing continues silently.
    """
    if state.gripper is not Gripper.CLOSED:
        raise TransitionError("nothing can drop: the gripper is open")
    memory = {p: v for p, v in state.memory.items() if p is not Param.O}
    dropped = replace(
        state,
        gripper=Gripper.OPEN,
        memory=_frozen(memory),
        confirmed=state.confirmed - {Param.O},
        done=(),
        candidate=None,
        phase=Phase.TEACH,
        bad=DROP,
    )
    return dropped, (Open(),)


@_recorded
def f_recover(state: TaskState) -> Step:
    """Leave "Drop" by asking for the object again (then whatever else :func:`missing` says)."""
    if state.bad != DROP:
        raise TransitionError("there is no drop to recover from")
    return replace(state, bad=None), (Request(Param.O),)


@_recorded
def execute(state: TaskState) -> Step:
    """Start executing a taught task: from now on :func:`step` walks Pre, G, F, Post, D, R."""
    if not ready(state):
        todo = ", ".join(p.name for p in missing(state)) or "a pending confirmation or drop"
        raise TransitionError(f"the task is not ready to execute: {todo}")
    return replace(state, phase=Phase.EXECUTE, done=_EXECUTION_START, candidate=None), ()


@_recorded
def step(state: TaskState) -> Step:
    """Take the next execution transition with its taught or default value."""
    if state.phase is not Phase.EXECUTE:
        raise TransitionError(f"step() needs the execute phase, not {state.phase}")
    p = required(state)
    if p is None:
        raise TransitionError("nothing is left to execute")
    val = value(state, p)
    if val is None:
        raise TransitionError(f"no value for {p.name}")
    if p is Param.F:
        return f_force(state, val)
    if p is Param.D:  # confirmed while teaching: straight there (C_d = D)
        return _arrive(state, p, val), (MoveTo(Arm.P_d, p, val),)
    return f_pose(state, p, val)


# --- the dispatcher ---------------------------------------------------------------------------


@_recorded
def give(state: TaskState, params: Mapping[Any, Any], *, guided: bool = False) -> Step:
    """One input from the person: any number of parameters, at any point, in any order.

    Picks the transition the paper prescribes: the immediately required parameter p (if
    present) drives it, the rest (i^k) ride along into memory. ``guided=True`` says O/D
    were reached by guiding the arm (:func:`f_guided`). Never raises for what a person
    says; a parameter that cannot be used now gives a :class:`Refused` effect.
    """
    params = _params(params)
    was_ready = ready(state)
    effects: list[Effect] = []
    if state.bad and (Param.O in params):
        state, _ = f_recover(state)
    if guided:
        state, fx = _give_guided(state, params)
    elif state.bad or state.phase is not Phase.TEACH:
        state, fx = _give_outside_teaching(state, params)
    elif state.candidate is not None:
        state, fx = _give_during_confirmation(state, params)
    else:
        state, fx = _give_required(state, params)
    effects += fx
    state, fx = _advance(state, was_ready)
    return state, (*effects, *fx)


def _give_guided(state: TaskState, params: dict[Param, Any]) -> Step:
    for p in ORDER:
        if p in CONFIRMED and p in params:
            state, _ = f_guided(state, p, params.pop(p))
    return _remember(state, params), ()


def _give_outside_teaching(state: TaskState, params: dict[Param, Any]) -> Step:
    """In Drop only O helps (requested again); while executing O and D cannot change."""
    if state.bad:
        return _remember(state, params), (Request(Param.O),)
    refused = tuple(Refused(p, "executing") for p in ORDER if p in CONFIRMED and p in params)
    kept = {p: v for p, v in params.items() if p not in CONFIRMED and p not in state.done}
    return _remember(state, kept), refused


def _give_during_confirmation(state: TaskState, params: dict[Param, Any]) -> Step:
    """A new value for the candidate's parameter replaces it; anything else is remembered."""
    c = state.candidate
    assert c is not None
    if c.param in params:
        extra = {**c.extra, **params}
        return f_propose(state, c.param, (extra.pop(c.param),), extra)
    return _remember(state, params), ()


def _give_required(state: TaskState, params: dict[Param, Any]) -> Step:
    p = required(state)
    if p is None or p not in params:
        return _remember(state, params), ()
    val = params.pop(p)
    if p in CONFIRMED:
        candidates = val.values if isinstance(val, Candidates) else (val,)
        return f_propose(state, p, candidates, params)
    if p is Param.F:
        return f_force(state, val, params)
    return f_pose(state, p, val, params)


def _advance(state: TaskState, was_ready: bool) -> Step:
    """Use what memory already holds: an unconfirmed O/D that is now required gets approached."""
    if state.phase is not Phase.TEACH or state.bad or state.candidate is not None:
        return state, ()
    p = required(state)
    if p in CONFIRMED and p in state.memory:
        return f_propose(state, p, (state.memory[p],))
    if p is None and not was_ready:
        return state, (Ready(),)
    return state, ()


@_recorded
def answer(state: TaskState, accepted: bool, extra: Mapping[Any, Any] | None = None) -> Step:
    """The person's yes/no about the approached candidate: :func:`f_confirm`, then whatever
    memory already allows (a remembered D is approached next, or :class:`Ready`)."""
    state, effects = f_confirm(state, accepted, extra)
    state, fx = _advance(state, was_ready=False)
    return state, (*effects, *fx)


def from_memory(memory: Mapping[Any, Any], defaults_for: Defaults | None = None) -> TaskState:
    """The state of a task taught earlier (a file): its O and D count as confirmed, arm at P_1."""
    memory = _params(memory)
    state = TaskState(memory=_frozen(memory), defaults_for=defaults_for)
    confirmed = frozenset(memory) & CONFIRMED
    state = replace(state, confirmed=confirmed, done=tuple(p for p in ORDER if p in confirmed))
    if Param.O in memory:
        state = replace(state, defaults=_defaults(state, memory[Param.O]))
    return state
