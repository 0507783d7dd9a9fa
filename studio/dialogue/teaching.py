"""Teaching one task: the paper's dialogue (Request, Confirm) over the pure task model.

:class:`Teaching` sends the task machine (:class:`studio.task.machine.TaskMachine`, the one
writer of S = (S_a, S_g, S_m)) the parameters an input carried and the answers to Confirm,
keeps who taught each value (provenance), and turns the model's effects into replies and
hover motions. It knows no modality beyond the
tag on each parameter and no robot beyond the ``hover`` callback it is given.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from studio.dialogue import replies
from studio.dialogue.fusion import Gesture
from studio.dialogue.language import Understanding
from studio.dialogue.transcript import Transcript
from studio.dialogue.vocabulary import plurals
from studio.formats.taskfile import Modality, Provenance, TaughtTask, descriptor_defaults
from studio.pose import Pose
from studio.scene import Scene
from studio.task import model
from studio.task.machine import TaskMachine
from studio.task.model import Approach, Param, Ready, Refused, Request
from studio.world.queries import WorldQueries

#: moves the arm over a candidate under confirmation (S_a = P_c)
Hover = Callable[[Param, Any], None]


class Teaching:
    """The task being taught, its provenance, and the tasks finished before it."""

    def __init__(
        self,
        scene: Scene,
        log: Transcript,
        where: WorldQueries,
        hover: Hover,
        clock: Callable[[], float],
        machine: TaskMachine | None = None,
    ) -> None:
        self.scene, self.log, self.where, self._hover, self._clock = scene, log, where, hover, clock
        self.defaults = descriptor_defaults(scene)
        #: the one writer of the task state; teaching sends it events and reads it
        self.machine = machine if machine is not None else TaskMachine(self.defaults)
        self.provenance: dict[Param, Provenance] = {}
        #: the modality each parameter came by, kept until its value lands in S_m
        self._prov_hint: dict[Param, Modality] = {}
        self.confirmations = 0
        self.completed_tasks: list[dict[str, Any]] = []

    @property
    def state(self) -> model.TaskState:
        """The task state, as the task machine has it (read-only here)."""
        return self.machine.state

    # ----- the model's transitions ------------------------------------------------------------
    def give(
        self,
        params: dict[Param, Any],
        modalities: Mapping[Param, Modality],
        modality: Modality,
        guided: bool = False,
    ) -> None:
        before = self.state
        effects = self.machine.taught(params, guided=guided)
        self._note_provenance(before, params, modality, modalities)
        if not effects and not guided:
            self.log.say(self.acknowledge(params))
        self.react(effects)

    def answer(
        self,
        yes: bool,
        modality: Modality,
        extra: dict[Param, Any] | None = None,
        extra_modalities: Mapping[Param, Modality] | None = None,
    ) -> None:
        c = self.state.candidate
        if c is None:
            self.log.say(
                "There's nothing to confirm right now." if yes else "Okay. " + self.next_question()
            )
            return
        self.confirmations += 1
        before = self.state
        effects = self.machine.answered(yes, extra)
        modalities = dict(extra_modalities or {})
        if yes:  # the value was taught by whatever proposed it; Yes only accepted it
            modalities.setdefault(c.param, self._prov_hint.get(c.param, Modality.CONFIRMATION))
        self._note_provenance(before, {c.param: c.value, **(extra or {})}, modality, modalities)
        self.react(effects, prefix=("Okay. " if yes else "Not that one. "))

    def accept_known(self, known: set[str]) -> None:
        """While the candidate under Confirm is something the person already confirmed (a program's
        box for its second move, the cubes of "all the cubes"), accept it without asking again."""
        while self.state.candidate is not None and _twin(self.state.candidate.value) in known:
            c = self.state.candidate
            effects = self.machine.answered(True)
            hint = {c.param: self._prov_hint.get(c.param, Modality.CONFIRMATION)}
            self._note_provenance(self.state, {c.param: c.value}, Modality.CONFIRMATION, hint)
            self.react(effects, prefix=f"I know {replies.describe(self.scene, c.value)} already. ")

    def react(self, effects: tuple[Any, ...], prefix: str = "") -> None:
        """Turn model effects into hover motions and utterances."""
        said = False
        for e in effects:
            if isinstance(e, Approach):
                # asked first, then the (possibly planned) hover: the question is never late
                self.log.say(prefix + replies.confirm_question(self.scene, e.param.value, e.value))
                self._hover(e.param, e.value)
            elif isinstance(e, Request):
                self.log.say(prefix + replies.request(e.param.value, self.machine.after_drop))
            elif isinstance(e, Ready):
                self.log.say(prefix + replies.ready(self.scene, self.memory_names()))
            elif isinstance(e, Refused):
                self.log.say(
                    f"I can't change the {e.param.value} while I'm executing; say stop first."
                )
            else:
                continue
            said = True
        if prefix and not said:
            self.log.say(prefix + self.next_question())

    def _note_provenance(
        self,
        before: model.TaskState,
        params: Mapping[Param, Any],
        modality: Modality,
        modalities: Mapping[Param, Modality],
    ) -> None:
        """Record who taught each value that entered or changed in S_m.

        A parameter may join memory later than the input that carried it (an i^k
        riding along with O joins on O's confirmation), so the modality of every
        input is remembered per parameter until its value lands.
        """
        self._prov_hint.update(modalities)
        for p, v in self.state.memory.items():
            changed = p not in before.memory or before.memory[p] != v
            is_default = p not in self._prov_hint and self.state.defaults.get(p) == v
            confirmed_now = p in self.state.confirmed and p not in before.confirmed
            if (changed or confirmed_now or p not in self.provenance) and not is_default:
                # an O or D remembered before it was confirmed is stamped again when it is:
                # its time is its own confirmation's, not that of the input it rode in on
                self.provenance[p] = Provenance.now(self._prov_hint.get(p, modality), self._clock())

    def undo(self) -> None:
        """Go back one teaching step; never out of the teach phase.

        After a finished (or failed, or stopped) execution the model's previous state
        is one inside that execution: returning to it left the session in a phantom
        Execute phase that refused every new task. Undo stays within teaching.
        """
        before = self.state
        if before.phase is model.Phase.DONE:
            self.log.say("That task is done; tell me the next one, or say 'start over'.")
            return
        if not self.machine.undone():
            self.log.say("There's nothing to undo.")
            return
        for p in list(self.provenance):
            if p not in self.state.memory:
                del self.provenance[p]
        self.log.say("Undone. " + self.next_question())

    def new_task(self) -> None:
        """After a task is done, new words about an object or destination begin the next task.

        The finished one is kept in ``completed_tasks`` (and in the autosave).
        """
        done = self.taught_task()
        if done is not None:
            self.completed_tasks.append(done.to_json())
        self.start_over()

    def start_over(self) -> None:
        self.machine.reset()
        self.provenance.clear()
        self._prov_hint.clear()

    def resume(self, state: model.TaskState, provenance: Mapping[Param, Provenance]) -> None:
        """Take over a task from a file or an autosave."""
        self.machine.resume(state)
        self.provenance = dict(provenance)
        self._prov_hint.clear()

    # ----- modality-free inputs -----------------------------------------------------------------
    def lone_gesture(self, g: Gesture) -> None:
        """Pointing without words answers what is being asked (the paper's modality independence)."""
        if self.state.phase is not model.Phase.TEACH or self.state.candidate is not None:
            return
        need = model.required(self.state)
        ids = [i for i, _ in g.result.candidates if self.scene.has(i)]
        value: Any = None
        if need is Param.O:
            objs = [i for i in ids if self.scene.twin(i).graspable]
            value = (model.Candidates(tuple(objs)) if len(objs) > 1 else objs[0]) if objs else None
        elif need is Param.D:
            dests = [i for i in ids if self.scene.twin(i).is_destination]
            value = dests[0] if dests else None
        if need is not None and value is not None:
            self.give({need: value}, {need: Modality.POINTING}, Modality.POINTING)
            self.log.changed()

    def guided_onto(self, tcp: Pose) -> None:
        """Guiding the arm onto an object or destination teaches it, without Confirm.

        Also while a candidate waits for Confirm: guiding onto it accepts it, guiding
        onto another one replaces it (the paper's dashed, confirmation-free edges).
        """
        if self.state.phase is not model.Phase.TEACH:
            return
        c = self.state.candidate
        finders = (
            (Param.O, self.where.object_under),
            (Param.D, lambda pose: self.where.destination_under(pose, containers_only=True)),
        )
        for param, found in finders:
            if param in self.state.confirmed or (c is not None and c.param is not param):
                continue
            target = found(tcp)
            if target is None:
                continue
            self.log.say(f"Got it: {replies.describe(self.scene, target)} (guided).")
            if c is not None:
                self.machine.candidate_guided()
            self.give({param: target}, {param: Modality.GUIDING}, Modality.GUIDING, guided=True)
            return

    # ----- what is said ---------------------------------------------------------------------------
    def taught_task(self) -> TaughtTask | None:
        """The task as taught so far (defaults filled), or None before Object and Destination."""
        try:
            return TaughtTask.from_state(self.state, self.scene, self.provenance)
        except ValueError:
            return None

    def memory_names(self) -> dict[str, Any]:
        return {p.value: model.value(self.state, p) for p in model.ORDER}

    def status_text(self) -> str:
        known = [
            f"{p.value}: {describe_value(self.scene, p, v)}" for p, v in self.state.memory.items()
        ]
        head = "I know " + "; ".join(known) + "." if known else "I don't know anything yet."
        return f"{head} {self.next_question()}"

    def next_question(self) -> str:
        c = self.state.candidate
        if c is not None:
            return replies.confirm_question(self.scene, c.param.value, c.value)
        if model.ready(self.state):
            return "Say go when you're ready."
        missing = model.missing(self.state)
        return replies.request(missing[0].value if missing else "object")

    def acknowledge(self, params: Mapping[Param, Any]) -> str:
        names = [
            f"{p.value} {describe_value(self.scene, p, self.state.memory.get(p, v))}"
            for p, v in params.items()
        ]
        return "Noted: " + ", ".join(names) + ". " + self.next_question()

    def ungroundable_text(self, u: Understanding) -> str:
        """Why words that named something taught nothing."""
        return ungroundable(self.scene, u, self.next_question())


def ungroundable(scene: Scene, u: Understanding, next_question: str) -> str:
    """Why words that named something taught nothing (``studio parse`` says it too)."""
    ref = u.object or u.destination
    if ref is not None and ref.deictic:
        return "Which one do you mean? Please point at it."
    dest = u.destination
    if dest is not None and dest.candidates and dest.candidates[0] != "person":
        named = replies.describe(scene, dest.candidates[0])
        options = ", ".join(replies.describe(scene, t.id) for t in scene.destinations)
        return (
            f"{named.capitalize()} isn't something I can put things in or on; I can use {options}."
        )
    if u.object is not None:
        words = u.object.text.lower()
        fixed = [t for t in scene.twins if not t.graspable and any(n in words for n in t.nouns)]
        if fixed:
            return f"I can't pick up {replies.describe(scene, fixed[0].id)}. " + next_question
    if u.object is not None and not u.object.candidates:
        return f"I don't see {u.object.text} here; I see {_what_is_here(scene)}. Which one should I pick?"
    return f"I don't see '{ref.text if ref else u.text}' here. " + next_question


def _what_is_here(scene: Scene) -> str:
    kinds = _counted(scene)
    head = kinds[:8] if len(kinds) <= 8 else kinds[:7]
    listed = ", ".join(head[:-1]) + " and " + head[-1] if len(head) > 1 else "".join(head)
    return listed + (" and more" if len(kinds) > 8 else "")


def _twin(value: Any) -> str:
    return str(getattr(value, "twin", value))


def _counted(scene: Scene) -> list[str]:
    """The graspable things by kind: 'three cups', 'the duck'."""
    kinds: dict[str, int] = {}
    for t in scene.graspable:
        kinds[t.name] = kinds.get(t.name, 0) + 1
    return [
        f"{_NUMBERS.get(n, str(n))} {plurals(name)[0]}" if n > 1 else f"the {name}"
        for name, n in kinds.items()
    ]


_NUMBERS = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}


def describe_value(scene: Scene, p: Param, v: Any) -> str:
    if p in (Param.O, Param.D):
        return replies.describe(scene, v)
    if p is Param.F:
        return f"{float(v):.0f} N"
    if isinstance(v, Pose):
        return "a taught pose"
    return str(v)
