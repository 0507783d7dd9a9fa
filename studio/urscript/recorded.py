"""A task's program segments, recorded from the studio's own execution of it.

The export does not plan a second time in its own way: it runs the studio's
:class:`~studio.execution.skill.Execution` (grasp fitting, side grasps, the
collision-free planner and everything the studio does in Preview and Run) on a
fresh ideal cell, and writes down every command it submitted and where the arm was
when each finished. Those become the segments: a straight move is a ``movel`` to its
pose, a joint move a ``movej`` to the joints the arm reached, a planned path one
``movej`` per via point (stopped at: ``r`` = 0, so the arm runs exactly the polyline
the planner checked free; the studio's own timing rounds those corners), and the
gripper's commands the gripper's calls with the payload.

One difference a real program needs, as before: a *place* ends with the studio's
guarded move until contact, which the program cannot make without force sensing, so
it lowers to the planned resting pose (the object 2 mm above its support) instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from studio.execution.placement import PickPlace
from studio.execution.skill import Execution, run_blocking
from studio.pose import Pose
from studio.robot import Cell, Command, CommandResult, Joints
from studio.scene import PERSON, Scene
from studio.task.model import Param
from studio.urscript.segments import (
    Grip,
    JointMove,
    LinearMove,
    Payload,
    PlannedMove,
    Program,
    ProgramError,
    Segment,
    WaitForPerson,
    check_joint_limits,
)

#: How far below the resting pose the studio's guarded place aims (skill.Execution).
CONTACT_OVERSHOOT = 0.01


@dataclass(frozen=True)
class Step:
    """One command the execution submitted: the phase it came in, and where the arm ended."""

    phase: Param | None
    command: Command
    result: CommandResult
    joints: Joints
    tcp: Pose


@dataclass
class Log:
    """What a :class:`RecordingCell` noted: the steps, the phase now, commands not yet done."""

    steps: list[Step] = field(default_factory=list)
    phase: Param | None = None
    pending: dict[str, tuple[Param | None, Command]] = field(default_factory=dict)

    def reached(self, p: Param) -> None:
        self.phase = p


@dataclass(frozen=True)
class RecordingCell(Cell):
    """A cell that notes every command with its result and the arm's joints then."""

    log: Log = field(default_factory=Log)

    def submit(self, command: Command) -> str:
        cid = super().submit(command)
        self.log.pending[cid] = (self.log.phase, command)
        return cid

    def result(self, command_id: str) -> CommandResult | None:
        res = super().result(command_id)
        if res is not None and command_id in self.log.pending:
            phase, command = self.log.pending.pop(command_id)
            arm = self.arm.state()
            self.log.steps.append(Step(phase, command, res, arm.joints, arm.tcp))
        return res


def record_program(cell: Cell, scene: Scene, task: PickPlace, log: Log | None = None) -> Program:
    """The segments of ``task`` as the studio executes it on ``cell`` (an ideal one);
    :class:`ProgramError` when the studio itself would not succeed there. ``log``, when
    given, keeps the commands as the execution submitted them (for comparing back ends)."""
    rec = RecordingCell(cell.arm, cell.gripper, cell.world, log or Log())
    start = tuple(float(v) for v in cell.arm.state().joints)
    execution = Execution(rec, scene, task, on_step=rec.log.reached)
    outcome = run_blocking(rec, execution)
    if outcome.status != "success":
        raise ProgramError(f"the studio's own execution ends '{outcome.status}': {outcome.message}")
    fitted = execution.task  # with the grasp the studio fitted (a side grasp, say)
    segments = _segments(rec.log.steps, scene, fitted)
    for seg in segments:
        if isinstance(seg, JointMove | LinearMove):
            check_joint_limits(seg.joints, seg.label)
    first = next(i for i, seg in enumerate(segments) if not isinstance(seg, Grip | Payload))
    home = JointMove("start: the studio's home pose", start)
    return Program(fitted, (*segments[:first], home, *segments[first:]), start)


def _segments(steps: list[Step], scene: Scene, task: PickPlace) -> tuple[Segment, ...]:
    out: list[Segment] = [Payload("nothing held", 0.0)]
    released: Pose | None = None  # the program's release pose, where the studio's differs
    moves_to_d = _arm_steps(steps, Param.POST)
    retreats = _arm_steps(steps, Param.R)
    opened_after_release = False
    for s in steps:
        cmd = s.command
        if cmd.kind == "stop":
            continue
        if cmd.kind == "close":
            out += [
                Grip(f"F: close (taught {task.force:g} N)", close=True, force=task.force),
                Payload(f"holding the {task.object}", scene.twin(task.object).mass),
            ]
        elif cmd.kind == "open":
            if s.phase == Param.R:
                continue  # the studio's waits for the object to settle
            if s.phase == Param.D and not opened_after_release:
                opened_after_release = True
                out += _release(task)
            elif s.phase is None:
                out.append(Grip("open the jaws", close=False))
        else:
            seg = _motion(s, _label(s, moves_to_d, retreats))
            if s.phase == Param.R and released is not None and isinstance(seg, LinearMove):
                seg = replace(seg, pose=_from_release(seg.pose, released, steps))
            if s.command.until_contact and isinstance(seg, LinearMove):
                released = seg.pose
            out.append(seg)
    return tuple(out)


def _from_release(pose: Pose, released: Pose, steps: list[Step]) -> Pose:
    """A move after the release, as the program makes it: from its own release pose (the
    studio's guarded move stopped a little lower, at contact), in that pose's orientation."""
    stopped = next(s.tcp for s in steps if s.command.until_contact)
    dz = released.position[2] - stopped.position[2]
    x, y, z = pose.position
    return Pose((x, y, z + dz), released.wxyz)


def _release(task: PickPlace) -> list[Segment]:
    to_person = task.destination.twin == PERSON
    how = "hand over" if to_person else task.release
    waits: list[Segment] = [WaitForPerson("hand-over: wait for the person")] if to_person else []
    return [*waits, Grip(f"R: {how}: open", close=False), Payload("nothing held", 0.0)]


def _arm_steps(steps: list[Step], phase: Param) -> list[Step]:
    return [s for s in steps if s.phase == phase and s.command.kind in ("move", "move_joints")]


def _label(s: Step, moves_to_d: list[Step], retreats: list[Step]) -> str:
    if s.phase is None:
        return "Pre: above the object"
    if s.phase == Param.PRE:
        return "G: straight down to the grasp"
    if s.phase == Param.F:
        return "Post: lift"
    if s.phase == Param.POST:
        return "D: above the destination" if s is moves_to_d[-1] else "carry at a safe height"
    if s.phase == Param.D:
        return "R: lower to the resting pose"
    return "retreat straight up" if s is retreats[-1] else "slide the jaws back off it"


def _motion(s: Step, label: str) -> Segment:
    """One arm command as the segment a real arm performs the same way."""
    cmd = s.command
    if cmd.kind == "move_joints" and cmd.via:
        assert cmd.joints is not None
        return PlannedMove(f"{label} (planned round the obstacles)", cmd.via, cmd.joints, cmd.speed)
    if cmd.kind == "move_joints":
        assert cmd.joints is not None
        return JointMove(label, cmd.joints, cmd.speed)
    assert cmd.pose is not None
    if not cmd.linear:
        return JointMove(label, s.joints, cmd.speed)
    pose = cmd.pose.translated(dz=CONTACT_OVERSHOOT) if cmd.until_contact else cmd.pose
    return LinearMove(label, pose, s.joints, cmd.speed)
