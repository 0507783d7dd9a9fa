"""The measures of one recorded session, and their summary per participant or condition.

Definitions (docs/study.md says the same, for the people who read the numbers):

- **time to teach**: from the first teaching input (anything but a mode switch or
  a label) to the first moment the dialogue reached Execute (everything taught
  and confirmed); None if it never did;
- **turns**: the person's dialogue turns (utterances and Yes/No answers);
- **inputs per modality**: typed (utterances), spoken (speak lines), pointing (gestures), guiding
  (gizmo drags: guide events less than ``STROKE_GAP_S`` apart are one drag),
  buttons (Yes/No, Run/Stop/Reset, Teach current pose, Import task);
- **Confirm questions**: each new candidate the robot asked about;
- **rejections**: No answers, and utterances starting with "no" while asked;
- **corrections**: a taught parameter changed from one value to another
  (outside an execution, which fills in defaults);
- **errors by kind**: robot replies that say an input failed, and failed executions;
- **success**: the last execution's status is ``success``;
- **execution time**: the simulated seconds of the executions (as the executor reports).
"""

from __future__ import annotations

import re
from collections import Counter
from collections.abc import Iterable
from dataclasses import dataclass, field
from statistics import mean
from typing import Any

from studio.formats.recording import Recording

MODALITIES = ("typed", "spoken", "pointing", "guiding", "buttons")
STROKE_GAP_S = 1.0
#: robot reply -> error kind (the first that matches)
ERROR_REPLIES = (
    ("not_understood", re.compile(r"didn't understand|didn't catch")),
    ("pointing_missed", re.compile(r"couldn't tell what you pointed|pointed at nothing")),
    ("unreachable", re.compile(r"can't reach")),
    ("not_in_scene", re.compile(r"I don't see '")),
    ("not_possible", re.compile(r"isn't something I can|I can't pick up|I can't start yet")),
    ("busy", re.compile(r"while I'm executing|I'm busy executing|I'm executing")),
)
REJECTION_WORDS = re.compile(r"^\s*(no|nope|not|wrong)\b", re.IGNORECASE)
#: inputs that are not part of teaching (they do not start the clock of time-to-teach)
NOT_TEACHING = ("mode", "label", "wait")


@dataclass
class SessionMetrics:
    """One session's measures (one CSV row)."""

    file: str
    participant: str | None
    condition: str | None
    scene: str
    started: str
    complete: bool
    duration_s: float
    teach_time_s: float | None
    turns: int
    typed: int
    spoken: int
    pointing: int
    guiding: int
    buttons: int
    confirm_questions: int
    rejections: int
    corrections: int
    errors: dict[str, int]
    success: bool
    executions: int
    execution_s: float | None
    #: (t, modality) of every teaching input: the session's timeline
    timeline: list[tuple[float, str]] = field(default_factory=list)
    #: (start, end) of every execution on the session clock
    executing: list[tuple[float, float]] = field(default_factory=list)

    @property
    def error_count(self) -> int:
        return sum(self.errors.values())

    def row(self) -> dict[str, Any]:
        """The CSV row: scalars only, errors as ``errors_<kind>`` columns plus their total."""
        skip = ("errors", "timeline", "executing")
        out = {k: v for k, v in self.__dict__.items() if k not in skip}
        out["errors"] = self.error_count
        for kind, n in sorted(self.errors.items()):
            out[f"errors_{kind}"] = n
        return out


def modality_of(kind: str) -> str | None:
    return {
        "say": "typed",
        "speak": "spoken",
        "point": "pointing",
        "guide": "guiding",
        "confirm": "buttons",
        "press": "buttons",
        "teach_pose": "buttons",
        "import": "buttons",
    }.get(kind)


def session_metrics(rec: Recording) -> SessionMetrics:
    """All the measures of one recording, from its lines alone."""
    info = rec.info
    labels = {"participant": info.get("participant"), "condition": info.get("condition")}
    timeline: list[tuple[float, str]] = []
    counts: Counter[str] = Counter()
    errors: Counter[str] = Counter()
    turns = rejections = corrections = questions = executions = 0
    first_input = execute_at = None
    last_guide = -1e9
    state, candidate, executing = "Request", None, False
    params: dict[str, Any] = {}
    execution_s = 0.0
    spans: list[tuple[float, float]] = []
    exec_start = 0.0
    outcome_status = None
    end = 0.0
    for kind, value, t in rec.lines:
        t = float(t or 0.0)
        end = max(end, t)
        if kind == "label":
            labels.update(value)
            continue
        modality = modality_of(kind)
        if modality is not None:
            if first_input is None:
                first_input = t
            timeline.append((t, modality))
            if kind != "guide" or t - last_guide > STROKE_GAP_S:
                counts[modality] += 1
            if kind == "guide":
                last_guide = t
            if kind in ("say", "speak", "confirm"):
                turns += 1
            if (kind == "confirm" and value is False) or (
                kind == "say" and state == "Confirm" and REJECTION_WORDS.match(value)
            ):
                rejections += 1
        elif kind == "robot":
            err = next((k for k, pattern in ERROR_REPLIES if pattern.search(value)), None)
            if err is not None:
                errors[err] += 1
        elif kind == "observed":
            if value["state"] == "Confirm" and value["candidate"] is not None:
                if state != "Confirm" or value["candidate"] != candidate:
                    questions += 1
            if value["state"] == "Execute" and execute_at is None and first_input is not None:
                execute_at = t
            if not executing and not value["executing"] and state != "Done":
                corrections += _changed(params, value["params"])
            if value["executing"] and not executing:
                exec_start = t
            elif executing and not value["executing"]:
                spans.append((exec_start, t))
            state, candidate = value["state"], value["candidate"]
            executing, params = value["executing"], value["params"]
        elif kind == "executed":
            executions += 1
            outcome_status = value.get("status")
            execution_s += float(value.get("sim_seconds") or 0.0)
            if outcome_status != "success":
                stopped = "stopped by the person" in str(value.get("message"))
                errors["execution_stopped" if stopped else f"execution_{outcome_status}"] += 1
    return SessionMetrics(
        file=rec.path.name,
        participant=labels["participant"],
        condition=labels["condition"],
        scene=info["scene"]["name"],
        started=info["started"],
        complete=rec.complete,
        duration_s=round(end, 3),
        teach_time_s=None
        if execute_at is None or first_input is None
        else round(execute_at - first_input, 3),
        turns=turns,
        typed=counts["typed"],
        spoken=counts["spoken"],
        pointing=counts["pointing"],
        guiding=counts["guiding"],
        buttons=counts["buttons"],
        confirm_questions=questions,
        rejections=rejections,
        corrections=corrections,
        errors=dict(errors),
        success=outcome_status == "success",
        executions=executions,
        execution_s=round(execution_s, 3) if executions else None,
        timeline=timeline,
        executing=spans,
    )


def _changed(before: dict[str, Any], after: dict[str, Any]) -> int:
    """How many taught parameters went from one value to a different one."""
    return sum(
        1
        for name, old in before.items()
        if old is not None and after.get(name) is not None and after[name] != old
    )


#: the numeric measures summarised per group
SUMMARISED = (
    "teach_time_s", "turns", "typed", "spoken", "pointing", "guiding", "buttons",
    "confirm_questions", "rejections", "corrections", "error_count", "execution_s",
)  # fmt: skip


@dataclass(frozen=True)
class GroupSummary:
    """The mean of each measure over the sessions of one participant or condition."""

    by: str
    name: str
    sessions: int
    success_rate: float
    means: dict[str, float | None]


def summarise(sessions: Iterable[SessionMetrics], by: str) -> list[GroupSummary]:
    """One summary per distinct ``by`` label (``participant`` or ``condition``), sorted by name."""
    groups: dict[str, list[SessionMetrics]] = {}
    for s in sessions:
        groups.setdefault(getattr(s, by) or "(none)", []).append(s)
    out = []
    for name in sorted(groups):
        members = groups[name]
        means: dict[str, float | None] = {}
        for key in SUMMARISED:
            values = [v for v in (getattr(m, key) for m in members) if v is not None]
            means[key] = round(mean(values), 3) if values else None
        rate = sum(m.success for m in members) / len(members)
        out.append(GroupSummary(by, name, len(members), round(rate, 3), means))
    return out
