"""The documents a session gives its front ends: what was taught, the model's state, the
result of a run, the files to export, the poses to draw.

Read-only views over the session's parts (the teaching, the program, the executor,
the transcript, the world), kept apart from the engine that takes inputs, so each
front end reads the same documents: the browser's panels, ``studio run``'s result,
the recorder, the autosave.
"""

from __future__ import annotations

from typing import Any

from studio.dialogue.params import ParameterBuilder
from studio.dialogue.program_teaching import ProgramTeaching
from studio.dialogue.teaching import Teaching
from studio.dialogue.transcript import Transcript
from studio.execution.executor import Executor
from studio.formats.autosave import Autosaved, KeptMove
from studio.formats.taskfile import TaughtTask, encode_value
from studio.pose import DOWN_WXYZ, Pose
from studio.scene import Scene
from studio.task import model
from studio.task.model import Param
from studio.world.queries import WorldQueries, twin_of

PARAM_NAMES = tuple(p.value for p in model.ORDER)


class SessionDocuments:
    """What a session shows, computed from its parts when asked."""

    def __init__(
        self,
        scene: Scene,
        teaching: Teaching,
        program: ProgramTeaching,
        executor: Executor,
        log: Transcript,
        where: WorldQueries,
        builder: ParameterBuilder,
    ) -> None:
        self.scene, self.teaching, self.program = scene, teaching, program
        self.executor, self.log, self.where = executor, log, where
        self.builder = builder

    def dialogue_state(self) -> str:
        s = self.teaching.state
        if self.executor.execution is not None:
            return "Execute"  # until the outcome is judged, even once the model has reached R
        if s.phase is model.Phase.DONE:
            return "Done"
        if s.candidate is not None:
            return "Confirm"
        if model.ready(s) and not s.bad:
            return "Execute"
        return "Request"

    def params_json(self) -> dict[str, Any]:
        """What was taught (defaults not yet applied are null)."""
        out: dict[str, Any] = dict.fromkeys(PARAM_NAMES)
        for p, v in self.teaching.state.memory.items():
            out[p.value] = _json_value(p, v)
        return out

    def values_json(self) -> dict[str, Any]:
        """What the task would use now: taught values, else the defaults once the object is known."""
        out: dict[str, Any] = dict.fromkeys(PARAM_NAMES)
        for p in model.ORDER:
            v = model.value(self.teaching.state, p)
            if v is not None:
                out[p.value] = _json_value(p, v)
        return out

    def provenance_json(self) -> dict[str, Any]:
        return {p.value: prov.to_json() for p, prov in self.teaching.provenance.items()}

    def model_state_json(self) -> dict[str, Any]:
        s = self.teaching.state
        need = model.required(s)
        awaiting = [p for p in model.CONFIRMED & s.memory.keys() if p not in s.confirmed]
        awaiting.sort(key=model.ORDER.index)
        return {
            "arm": s.arm.value,
            "gripper": s.gripper.value,
            # S_m as the panel shows it: an O or D counts once confirmed (or guided)
            "memory": [p.value for p in model.ORDER if p in s.memory and p not in awaiting],
            "awaiting": [p.value for p in awaiting],
            "phase": s.phase.value,
            "bad": s.bad,
            "required": None if need is None else need.value,
        }

    def taught_task(self) -> TaughtTask | None:
        return self.teaching.taught_task()

    def export_task_json(self) -> dict[str, Any] | None:
        task = self.taught_task()
        return None if task is None else task.to_json()

    def export_statechart_json(self) -> dict[str, Any] | None:
        from studio.formats.statechart import task_chart

        task = self.taught_task()
        return None if task is None else task_chart(task)

    def taught_poses(self) -> dict[str, Pose]:
        """World poses of the taught (or default) Pregrasp, Grasp, Postgrasp and the destination."""
        obj = self.teaching.state.memory.get(Param.O)
        out: dict[str, Pose] = {}
        if isinstance(obj, str) and self.scene.has(obj):
            frame = self.where.pose(obj).upright()
            for p in (Param.PRE, Param.G, Param.POST):
                v = model.value(self.teaching.state, p)
                if isinstance(v, Pose):
                    out[p.value] = frame.compose(v)
        dest = self.teaching.state.memory.get(Param.D)
        if dest is not None:
            out["destination"] = Pose(self.where.destination_point(dest), DOWN_WXYZ)
        return out

    def result_json(self) -> dict[str, Any]:
        """The ``studio run`` result document."""
        out = {
            "transcript": [t.to_json() for t in self.log.turns],
            "state": self.dialogue_state(),
            "params": self.params_json(),
            "confirmations": self.teaching.confirmations,
            "task": self.export_task_json(),
            "execution": self.executor.outcome,
        }
        program = self.export_program_json()  # only when several moves were taught
        return out if program is None else {**out, "program": program}

    def program_lines(self) -> list[str]:
        """The program taught so far, one line per step ("the red cube into the box")."""
        return self.program.lines()

    def export_program_json(self) -> dict[str, Any] | None:
        """The whole program (``teachin-program/1``) when several moves were taught, else None."""
        program = self.program.program
        return None if program is None else program.to_json()

    def autosaved(self) -> Autosaved:
        """What an autosave keeps of this session: the task being taught and the ones done;
        while a program runs, the whole program (see :meth:`_autosaved_run`)."""
        if self.program.running is not None and self.program.run:
            return self._autosaved_run()
        steps = [t.to_json() for t in self.program.steps]
        moves, unconfirmed = self.program.waiting()
        return Autosaved(
            dict(self.teaching.state.memory),
            dict(self.teaching.provenance),
            list(self.teaching.completed_tasks),
            steps,
            [KeptMove.of(self.builder.move_values(u), u.listed) for u in moves],
            unconfirmed,
        )

    def _autosaved_run(self) -> Autosaved:
        """A running program as a program still to run from the step on the robot: the steps
        done among the finished tasks, the running one and those to come as the program's
        steps, the last of them the task in memory. The studio may be killed at any moment
        of a run and lose none of it (issue 22)."""
        run, at = self.program.run, self.program.running or 0
        *rest, last = run[at:]
        state = last.to_state(self.teaching.scene)
        return Autosaved(
            dict(state.memory),
            {p: last.provenance[p] for p in last.provenance if last.taught(p)},
            [*self.teaching.completed_tasks, *(t.to_json() for t in run[:at])],
            [t.to_json() for t in rest],
            [],
            False,
            {"step": at + 1, "steps": len(run)},
        )


def _json_value(p: Param, v: Any) -> Any:
    if isinstance(v, model.Candidates):
        return twin_of(v)
    return encode_value(p, v)
