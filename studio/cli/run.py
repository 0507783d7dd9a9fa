"""``studio run SCRIPT.jsonl``: a scripted teaching session, no browser.

One JSON object a line: ``{"say": TEXT}``, ``{"speak": "FILE.wav"}`` (audio beside the
script, recognised before the session starts; its ``t`` is when the speech ended), ``{"point": ID | {"origin", "direction"} |
{"at"}}``, ``{"confirm": bool}``, ``{"guide": {"position", "wxyz"}}``,
``{"wait": SECONDS}``, ``{"press": "run" | "stop" | "reset"}``, ``{"teach_pose": LABEL}``
(the format is :mod:`studio.formats.script`; a ``teachin-recording/1`` file is such
a script, and replays in its own scene and back end unless flags say otherwise);
any line may carry ``"t"`` (session seconds) and is
then played at that time even if the arm is still moving; a line without
``t`` is played 1 s after the effects of the previous line have settled.
The whole script is validated before anything runs: a malformed line exits 2
naming its line number and the problem. So are ``--result`` and ``--export``: a
file that could not be written is an error before the session starts, not a
traceback after it (both are written atomically, under a unique temporary name).

Exit codes, for regression suites (docs/script.md): 0 the task ended Done with a
successful execution; 1 the last execution ended without success (unreachable,
dropped, offline, stopped...); 3 the session ended unfinished (still teaching or
confirming, never executed, or still executing);
2 bad input.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING, Any

from studio.cli import fail, warn
from studio.cli.cells import BACKENDS, CellError, add_robot_arguments, build_cell
from studio.formats.recording import RecordingError, scene_reference, script_header
from studio.formats.script import (  # noqa: F401 - the script format's names, used from here too
    EVENT_KEYS,
    Event,
    ScriptError,
    check_ids,
    parse_line,
    parse_script,
)

if TYPE_CHECKING:
    from studio.engine.session import Session

SETTLE_GAP = 1.0
STEP = 1 / 30
MAX_SETTLE = 180.0
EXIT_DONE, EXIT_FAILED, EXIT_UNFINISHED = 0, 1, 3


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "script", metavar="SCRIPT.jsonl", help="events, one JSON object a line (or a recording)"
    )
    p.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="scene file, or a shipped scene's name such as kitchen "
        "(default: a recording's own scene, else workbench)",
    )
    p.add_argument(
        "--result",
        default=None,
        metavar="OUT.json",
        help="write the result document here (default: stdout)",
    )
    p.add_argument("--export", default=None, metavar="TASK.json", help="write the taught task here")
    add_robot_arguments(p)
    # None: the recording's own back end, else the simulation
    p.set_defaults(robot=None)


def play(session: Session, events: list[Event]) -> None:
    """Play events on the session's clock (see the module docstring for timing).

    A robot that goes offline ends the script there: waiting out the rest on a robot
    that is gone would only delay the (offline) result.
    """
    for n, ev in enumerate(events):
        if session.robot_offline:
            warn("run", f"the robot went offline; {len(events) - n} script line(s) not played")
            return
        if ev.t is not None:
            _advance_to(session, ev.t)
        else:
            _settle(session)
            session.advance(SETTLE_GAP)
        apply(session, ev)
    _settle(session)
    session.advance(session.fusion.window.after + STEP)  # let held words and lone gestures resolve
    _settle(session)


def apply(session: Session, ev: Event) -> None:
    if ev.kind == "wait":  # in steps, so a robot that goes offline meanwhile is seen at once
        _advance_to(session, session.clock + float(ev.value))
    else:
        session.apply(ev)


def _advance_to(session: Session, t: float) -> None:
    while session.clock + 1e-9 < t and not session.robot_offline:
        session.advance(min(STEP, t - session.clock))


def _settle(session: Session) -> None:
    waited = 0.0
    while session.busy and waited < MAX_SETTLE and not session.robot_offline:
        session.advance(STEP)
        waited += STEP


def run(args: argparse.Namespace) -> int:
    from studio.cli.pick import load_scene_or_exit

    try:
        text = Path(args.script).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        return fail("run", f"cannot read {args.script}: {exc}")
    try:
        events = parse_script(text)
    except ScriptError as exc:
        return fail("run", f"{args.script}: {exc}")
    recorded = script_header(text)
    try:
        reference = args.scene or scene_reference(recorded)
    except RecordingError as exc:
        return fail("run", f"{args.script}: {exc}")
    scene = load_scene_or_exit(reference, "run")
    if recorded is not None:
        _check_recorded_scene(recorded, scene.content_hash)
        if args.robot is None and recorded.get("robot") in BACKENDS:
            args.robot = recorded["robot"]
    args.robot = args.robot or "sim"
    try:
        check_ids(events, scene.ids)
        if any(ev.kind == "speak" for ev in events):
            from studio.cli.spoken import AudioError, hear_events

            try:
                events = hear_events(events, Path(args.script).parent, scene)
            except AudioError as exc:
                return fail("run", f"{args.script}: {exc}")
    except ScriptError as exc:
        return fail("run", f"{args.script}: {exc}")
    if not args.broker:
        from studio.motion.kernels import prepare

        prepare()
    try:
        cell = build_cell(args, scene)
    except CellError as exc:
        return fail("run", str(exc))
    from studio.engine.session import Session
    from studio.kinematic import kinematic_cell

    try:
        outputs = {k: Output(v) for k, v in (("result", args.result), ("export", args.export)) if v}
    except OSError as exc:
        cell.close()
        return fail("run", str(exc))
    session = Session(scene, cell, ghost_cell=kinematic_cell)
    try:
        if recorded is not None and recorded.get("resumed") is not None:
            _resume(session, recorded["resumed"])
        play(session, events)
        result = session.docs.result_json()
    finally:
        cell.close()
    doc = json.dumps(result, indent=2)
    if "result" in outputs:
        outputs["result"].write(doc)
    else:
        print(doc)
    if "export" in outputs:
        if result["task"] is None:
            warn("run", "nothing to export: the task has no object and destination yet")
            outputs["export"].discard()
        else:
            outputs["export"].write(json.dumps(result["task"], indent=2))
    return exit_code(result)


def exit_code(result: dict[str, Any]) -> int:
    """0 Done with success, 1 an execution failed, 3 unfinished (see the module docstring)."""
    execution = result.get("execution")
    if result["state"] == "Done" and execution is not None and execution["status"] == "success":
        return EXIT_DONE
    if execution is not None and execution["status"] != "success":
        return EXIT_FAILED  # the last execution ended without success (a running one has none)
    return EXIT_UNFINISHED


class Output:
    """A file ``studio run`` writes at the end, reserved before the session starts.

    The unique temporary file beside it is created at once, so a folder that does not
    exist or cannot be written fails before anything runs; at the end it is filled
    and renamed over the target in one step.
    """

    def __init__(self, path: str) -> None:
        self.path = Path(path)
        if self.path.is_dir():
            raise OSError(f"{path} is a folder, not a file")
        try:
            fd, tmp = tempfile.mkstemp(
                prefix=f".{self.path.name}.", suffix=".tmp", dir=self.path.parent
            )
        except OSError as exc:
            raise OSError(f"cannot write {path}: {exc.strerror or exc}") from None
        os.close(fd)
        self._tmp = Path(tmp)

    def write(self, text: str) -> None:
        self._tmp.write_text(text, encoding="utf-8")
        os.replace(self._tmp, self.path)

    def discard(self) -> None:
        self._tmp.unlink(missing_ok=True)


def _check_recorded_scene(recorded: dict[str, Any], content_hash: str) -> None:
    expected = (recorded.get("scene") or {}).get("content_hash")
    if expected and expected != content_hash:
        warn("run", "the scene differs from the one recorded (its content hash); replay may differ")


def _resume(session: Session, doc: Any) -> None:
    """A recording of a resumed session starts from the teaching its header kept."""
    from studio.cli import CliError
    from studio.formats.autosave import AutosaveError, autosave_from_json

    try:
        session.resume(autosave_from_json(doc, session.scene, "the recording's 'resumed'"))
    except AutosaveError as exc:
        raise CliError(str(exc)) from None
