"""A :class:`~studio.urscript.segments.Program` written as a standalone URScript program.

What a UR programmer expects to read: a header comment (task, scene and its content
hash, studio version, date, gripper model), one ``def … end`` function called at the
end, ``set_tcp`` for the studio's TCP, ``set_payload`` per phase, one ``movej`` or
``movel`` per motion segment (each with a comment naming the task step), no blending
(``r`` is 0 everywhere, so the arm stops exactly at grasp and release), and the gripper
calls of the chosen model.

Frames: ``movel`` poses are the TCP in the controller's base frame (the URDF's
``base_link`` turned 180 deg about z), metres and axis-angle radians; ``movej``
vectors are the six arm joints in radians, exactly the studio's IK solutions.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from studio.ur10.kinematics import UR10Kinematics
from studio.ur10.limits import (
    FIRST_RUN_SPEED,
    MOVEJ_ACCELERATION,
    MOVEJ_SPEED,
    MOVEL_ACCELERATION,
    MOVEL_SPEED,
)
from studio.ur10.model import TCP_OFFSET
from studio.urscript.safe_text import comment
from studio.urscript.segments import (
    Grip,
    JointMove,
    LinearMove,
    Payload,
    PlannedMove,
    Program,
    Segment,
    WaitForPerson,
)

GripperKind = Literal["tool-do", "controller-do", "robotiq"]
GRIPPERS: tuple[GripperKind, ...] = ("robotiq", "tool-do", "controller-do")
GRIPPER_MODELS: dict[GripperKind, str] = {
    "robotiq": "Robotiq 2F-85 through its URCap (rq_* functions)",
    "tool-do": "a gripper on a tool digital output (high = closed)",
    "controller-do": "a gripper on a controller digital output (high = closed)",
}
DEFAULT_SPEED = FIRST_RUN_SPEED
#: Robotiq 2F-85: force setting 0..255 spans 20..235 N of grip.
ROBOTIQ_FORCE_RANGE = (20.0, 235.0)
#: Seconds a digital-output gripper is given to close or open before the arm moves on.
DO_GRIP_WAIT = 0.5
INPUT_POLL = 0.1
MAIN = "studio_task"


@dataclass(frozen=True)
class ExportOptions:
    """How the program drives the cell: gripper, speed fraction, I/O numbers, hand-over timeout."""

    gripper: GripperKind = "robotiq"
    speed: float = DEFAULT_SPEED
    gripper_output: int = 0
    handover_input: int = 0
    handover_timeout: float = 30.0
    #: the gripper's own mass (kg), part of every payload; a Robotiq 2F-85 weighs 0.925 kg
    gripper_mass: float = 0.925


@dataclass(frozen=True)
class Header:
    """What the header comment names, so a program can be traced to what was taught."""

    task_id: str
    scene_name: str
    scene_hash: str
    studio_version: str
    date: str


def robotiq_force(newtons: float) -> int:
    """The 2F-85's force setting (0..255) for a closing force (clamped to what it can)."""
    lo, hi = ROBOTIQ_FORCE_RANGE
    return max(0, min(255, round((newtons - lo) / (hi - lo) * 255)))


def robotiq_newtons(setting: float) -> float:
    """The inverse of :func:`robotiq_force`: the grip a force setting gives."""
    lo, hi = ROBOTIQ_FORCE_RANGE
    return lo + (hi - lo) * max(0.0, min(255.0, setting)) / 255


def emit(program: Program, kin: UR10Kinematics, header: Header, options: ExportOptions) -> str:
    """The whole program text (ends with a newline)."""
    lines = _header_lines(program, header, options)
    lines.append(f"def {MAIN}():")
    body = [
        f"set_tcp(p[0, 0, {TCP_OFFSET:g}, 0, 0, 0])  # the studio's TCP: {TCP_OFFSET * 100:g} cm from the flange",
        *_gripper_setup(options),
    ]
    for seg in program.segments:
        body += _segment_lines(seg, kin, options)
    lines += ["  " + b for b in body]
    lines += ["end", "", f"{MAIN}()", ""]
    return "\n".join(lines)


def _header_lines(program: Program, header: Header, options: ExportOptions) -> list[str]:
    """The header comment; every text from outside the exporter goes through
    :func:`~studio.urscript.safe_text.comment` (a line break there would be code)."""
    t = program.task
    return [
        comment("Teach-in Studio: a taught pick-and-place as a URScript program for a UR-10 (CB3)"),
        comment(f"task: {header.task_id}"),
        comment(f"scene: {header.scene_name} ({header.scene_hash})"),
        comment(f"studio: {header.studio_version}, exported {header.date}"),
        comment(f"gripper: {GRIPPER_MODELS[options.gripper]}"),
        comment(
            f"object: {t.object} -> {t.destination.twin}, release: {t.release}, "
            f"force F = {t.force:g} N"
        ),
        comment(
            f"speed: {options.speed:g} of the studio's full speed (movej {MOVEJ_SPEED} rad/s, "
            f"movel {MOVEL_SPEED} m/s); no blending (r = 0)"
        ),
        comment("frames: movel poses are the TCP in the robot base frame (m, axis-angle rad);"),
        comment(
            "        movej targets are the six arm joints (rad), the studio's own IK solutions"
        ),
        "",
    ]


def _gripper_setup(options: ExportOptions) -> list[str]:
    if options.gripper == "robotiq":
        return ["rq_activate_and_wait()  # Robotiq URCap: activate the gripper"]
    return []


def _segment_lines(seg: Segment, kin: UR10Kinematics, options: ExportOptions) -> list[str]:
    match seg:
        case JointMove():
            v, a = MOVEJ_SPEED * options.speed * seg.speed, MOVEJ_ACCELERATION * options.speed
            return [f"movej({_list(seg.joints)}, a={a:.4g}, v={v:.4g})  {comment(seg.label)}"]
        case PlannedMove():
            v, a = MOVEJ_SPEED * options.speed * seg.speed, MOVEJ_ACCELERATION * options.speed
            n = len(seg.via)
            lines = [
                f"movej({_list(q)}, a={a:.4g}, v={v:.4g})  {comment(f'{seg.label}: via {i} of {n}')}"
                for i, q in enumerate(seg.via, 1)
            ]
            return [
                *lines,
                f"movej({_list(seg.joints)}, a={a:.4g}, v={v:.4g})  {comment(seg.label)}",
            ]
        case LinearMove():
            v, a = MOVEL_SPEED * options.speed * seg.speed, MOVEL_ACCELERATION * options.speed
            target = _list(kin.to_base_values(seg.pose))
            return [f"movel(p{target}, a={a:.4g}, v={v:.4g})  {comment(seg.label)}"]
        case Grip():
            return _grip_lines(seg, options)
        case Payload():
            mass = options.gripper_mass + seg.mass
            return [
                f"set_payload({mass:.4g}, [0, 0, {TCP_OFFSET / 2:g}])  {comment('gripper + ' + seg.label)}"
            ]
        case WaitForPerson():
            return _wait_lines(seg, options)


def _grip_lines(seg: Grip, options: ExportOptions) -> list[str]:
    note = "  " + comment(seg.label)
    if options.gripper == "robotiq":
        if not seg.close:
            return [f"rq_move_and_wait(0){note}"]
        force = robotiq_force(seg.force or 0.0)
        return [
            f"rq_set_force({force})  # {_force_comment(seg.force or 0.0, force)}",
            f"rq_move_and_wait(255){note}",
        ]
    setter = "set_tool_digital_out" if options.gripper == "tool-do" else "set_digital_out"
    return [
        f"{setter}({options.gripper_output}, {seg.close}){note}",
        f"sleep({DO_GRIP_WAIT:g})  # let the jaws settle",
    ]


def _force_comment(taught: float, setting: int) -> str:
    """What the force setting sends, in newtons, and the taught force when the 2F-85 cannot give it."""
    lo, hi = ROBOTIQ_FORCE_RANGE
    sent = robotiq_newtons(setting)
    scale = f"setting {setting} of 0..255 = {lo:g}..{hi:g} N"
    if taught < lo or taught > hi:
        edge = "least" if taught < lo else "most"
        return f"sends {sent:.0f} N, the 2F-85's {edge} ({scale}); taught {taught:g} N"
    return f"sends {sent:.0f} N ({scale}); taught {taught:g} N"


def _wait_lines(seg: WaitForPerson, options: ExportOptions) -> list[str]:
    n, limit = options.handover_input, options.handover_timeout
    return [
        comment(f"{seg.label}: digital input {n} high, or {limit:g} s, then let go"),
        "waited = 0",
        f"while not get_standard_digital_in({n}) and waited < {limit:g}:",
        f"  sleep({INPUT_POLL:g})",
        f"  waited = waited + {INPUT_POLL:g}",
        "end",
    ]


def _list(values: tuple[float, ...]) -> str:
    return "[" + ", ".join(_num(v) for v in values) + "]"


def _num(v: float) -> str:
    """Nine decimals: joints to 1e-9 rad and positions to 1 nm, so the dry run reproduces the
    studio's joint targets far inside 1e-6 rad."""
    text = f"{v:.9f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text
