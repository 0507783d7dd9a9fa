"""Teaching and running a program: several moves, each taught as one task, run in order.

The task model and :class:`~studio.dialogue.teaching.Teaching` stay one task. This module
keeps what lies around it: the moves said but not yet taught (``pending``), the steps
already taught (``steps``), and, while a program runs, which step is on the robot
(``running``). Each move is taught by the ordinary dialogue, so each new object and
destination gets its one Confirm; when a step is ready the next move begins. The
engine (:class:`studio.Session`) asks this module what to do and drives the executor.
"""

from __future__ import annotations

from typing import Any

from studio.dialogue import replies
from studio.dialogue.language import Reference, Understanding
from studio.dialogue.teaching import Teaching
from studio.dialogue.transcript import Transcript
from studio.dialogue.vocabulary import plurals
from studio.formats.autosave import KeptMove
from studio.formats.program_file import Program
from studio.formats.taskfile import TaskFileError, TaughtTask, task_from_json
from studio.scene import Scene
from studio.task import model
from studio.task.model import Param


class ProgramTeaching:
    """The moves of a program around the one task :class:`Teaching` holds."""

    def __init__(self, scene: Scene, teaching: Teaching, log: Transcript) -> None:
        self.scene, self.teaching, self.log = scene, teaching, log
        self.steps: list[TaughtTask] = []
        self.pending: list[Understanding] = []
        #: while a program runs: its steps and the index of the one on the robot
        self.run: list[TaughtTask] = []
        self.running: int | None = None
        self._announced = 0  # steps in the program last announced
        #: what the person confirmed in this program (twin ids): not asked again
        self.known: set[str] = set()
        #: "all the cubes": the first move, held until the list is confirmed, and the list
        self.held: Understanding | None = None
        self.listed: set[str] | None = None

    # ----- teaching -----------------------------------------------------------------------------
    def queue(self, first: Understanding, moves: tuple[Understanding, ...]) -> bool:
        """Moves said after the first one of an utterance. "All the cubes" is confirmed as a list
        first (True: hold the first move until the answer); other moves are announced."""
        self.pending.extend(moves)
        names = [replies.describe(self.scene, _best(u)) for u in moves]
        if moves and first.listed and all(u.listed for u in moves):
            self.held = first
            self.listed = {str(_best(u)) for u in (first, *moves)}
            self.log.say(f"I'll move {self._things([_best(u) for u in (first, *moves)])}. OK?")
            return True
        if names:
            self.log.say(f"Then I'll also move {self._things([_best(u) for u in moves])}.")
        return False

    def _things(self, ids: list[str | None]) -> str:
        """'the red cube and the blue cube'; alike things said alike are counted: 'the four cups'."""
        names = [replies.describe(self.scene, i) for i in ids]
        if len(set(names)) == len(names):
            return _listed(names)
        kinds = [self.scene.twin(i).name if i and self.scene.has(i) else str(i) for i in ids]
        counted = [
            f"the {_COUNT.get(kinds.count(k), str(kinds.count(k)))} {plurals(k)[0]}"
            if kinds.count(k) > 1
            else names[kinds.index(k)]
            for k in dict.fromkeys(kinds)
        ]
        return _listed(counted)

    def answer_list(self, yes: bool) -> Understanding | None:
        """The answer to "I'll move the red cube and the blue cube. OK?": the first move to teach
        (its objects now count as confirmed), or None after a no (nothing is kept)."""
        held, listed = self.held, self.listed or set()
        self.held, self.listed = None, None
        if yes:
            self.known |= listed
            return held
        self.pending = []
        self.log.say("Okay, none of them. " + replies.request("object"))
        return None

    def accept_known(self) -> None:
        """A move's object or destination confirmed before in this program is not asked again."""
        self.teaching.accept_known(self.known)

    def next_move(self) -> Understanding | None:
        """When the task taught now is complete and more moves wait: keep it as a step and
        begin the next (its object and destination are confirmed in turn)."""
        state = self.teaching.state
        if state.candidate is not None or not model.ready(state):
            return None
        if not self.pending:
            self._announce()
            return None
        task = self.teaching.taught_task()
        if task is None:
            return None
        self.steps.append(task)
        self.known |= {str(task.values[Param.O]), _twin(task.values[Param.D])}
        self.teaching.start_over()
        return self.pending.pop(0)

    def resume(
        self, steps: list[dict[str, Any]], pending: list[KeptMove], list_unconfirmed: bool
    ) -> None:
        """The steps and the moves still to teach kept in an autosave (a step that no longer fits
        the scene is left out, a move without its object too); an "all the cubes" list the person
        had not answered is asked again."""
        self.forget()
        for data in steps:
            try:
                self.steps.append(task_from_json(data, self.scene, where="<autosave>"))
            except TaskFileError:
                continue
        moves = [u for u in (self._move_of(m.usable(self.scene)) for m in pending) if u is not None]
        if list_unconfirmed and len(moves) > 1:
            self.queue(moves[0], tuple(moves[1:]))
        else:
            self.pending = moves

    def waiting(self) -> tuple[list[Understanding], bool]:
        """The moves said but not yet taught, in order, and whether they are a list ("all the
        cubes") still to confirm; what an autosave keeps of the program beyond its steps."""
        if self.held is not None:
            return [self.held, *self.pending], True
        return list(self.pending), False

    def _move_of(self, kept: KeptMove) -> Understanding | None:
        """A kept move as the dialogue reads one: its object a reference (so it is confirmed as
        any new object is), the rest the values it brings."""
        objects = kept.candidates.get(Param.O) or (
            (str(kept.values[Param.O]),) if Param.O in kept.values else ()
        )
        if not objects:
            return None
        preset: dict[Param, Any] = {p: v for p, v in kept.values.items() if p is not Param.O}
        dests = kept.candidates.get(Param.D, ())
        return Understanding(
            "teach",
            object=_kept_reference(objects, "object"),
            destination=_kept_reference(dests, "destination") if dests else None,
            text="(kept in the autosave)",
            listed=kept.listed,
            preset=preset,
        )

    def lines(self) -> list[str]:
        """Each step of the program as said ('the red cube into the box'), the one being taught
        and the moves still to teach; none for a single task."""
        steps = list(self.run) if self.run else list(self.steps)
        current = self.teaching.taught_task() if not self.run else None
        if current is not None and model.ready(self.teaching.state):
            steps.append(current)
        out = [self._move(t) for t in steps]
        if not self.run and (self.steps or self.pending) and len(out) == len(self.steps):
            out.append("(being taught)")
        out += [f"{replies.describe(self.scene, _best(u))} (to teach)" for u in self.pending]
        return out if len(out) > 1 else []

    def _move(self, t: TaughtTask) -> str:
        o, d = t.values[Param.O], t.values[Param.D]
        where = f"{replies.preposition(self.scene, d)} {replies.describe(self.scene, d)}"
        return f"{replies.describe(self.scene, o)} {where}"

    def _announce(self) -> None:
        """Once every move is taught: the whole program, in order."""
        program = self.program
        if program is None or self._announced == len(program.steps):
            return
        self._announced = len(program.steps)
        moves = [self._move(t) for t in program.steps]
        self.log.say(f"The program: {', then '.join(moves)}. Say go when you're ready.")

    def same_as_before(self) -> dict[Param, Any]:
        """'do the same with the blue cube' in a later turn: the task taught just before becomes a
        step (when it was not run yet) and the new move gets its destination, release and force
        (the new object comes from the words)."""
        state = self.teaching.state
        current = self.teaching.taught_task() if model.ready(state) else None
        if current is not None and state.phase is model.Phase.TEACH:
            self.steps.append(current)
            self.teaching.start_over()
        before = current or (self.steps[-1] if self.steps else None)
        if before is None:
            return {}
        return {p: before.values[p] for p in (Param.D, Param.R, Param.F) if before.taught(p)}

    @property
    def program(self) -> Program | None:
        """The whole program (the steps taught and the task taught now), or None for one task."""
        steps = list(self.run) if self.run else list(self.steps)
        if not self.run:
            current = self.teaching.taught_task()
            if current is not None and model.ready(self.teaching.state):
                steps.append(current)
        return Program.of(steps) if len(steps) > 1 else None

    # ----- running ------------------------------------------------------------------------------
    def start(self) -> None:
        """'go' with several steps: load the first step (a stopped step resumes as it is)."""
        if self.running is not None:
            return
        program = self.program
        if program is None or self.pending:
            return
        self.run, self.running, self.steps = list(program.steps), 0, []
        self.log.say(f"Running {len(self.run)} steps, one after the other.")
        self._load(self.run[0])

    def step_done(self) -> bool:
        """A step succeeded: load the next one; whether there is one to execute."""
        if self.running is None:
            return False
        self.running += 1
        if self.running < len(self.run):
            self.log.say(f"Step {self.running + 1} of {len(self.run)}.")
            self._load(self.run[self.running])
            return True
        self.log.say(f"The program is done: {len(self.run)} steps carried out.")
        self.running = None
        return False

    def _load(self, step: TaughtTask) -> None:
        prov = {p: step.provenance[p] for p in step.provenance if step.taught(p)}
        self.teaching.resume(step.to_state(self.scene), prov)

    def forget(self) -> None:
        """Start over: no steps, no pending moves, nothing running."""
        self.steps, self.pending, self.run, self.running = [], [], [], None
        self._announced, self.known, self.held, self.listed = 0, set(), None, None


def _kept_reference(ids: tuple[str, ...], role: str) -> Reference:
    return Reference(" or ".join(ids), False, ids, (1.0,) * len(ids), len(ids) > 1, role)


def _best(u: Understanding) -> str | None:
    return u.object.best if u.object is not None else None


_COUNT = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}


def _twin(value: Any) -> str:
    return str(getattr(value, "twin", value))


def _listed(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]
