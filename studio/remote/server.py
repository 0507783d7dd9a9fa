"""The robot side of teachin-mqtt/1: any :class:`studio.robot.Controller` served in real time.

:class:`RobotServer` owns the robot on one thread (pybullet is not thread-safe):
paho's network thread only queues what arrives, and the loop thread drains the
queue, advances the robot paced to the wall clock, publishes each finished
command's single result, events, and the state stream. A command id seen
before is answered with the stored result and never executed twice, which is
what makes QoS 1 (at-least-once) delivery exactly-once for results.
"""

from __future__ import annotations

import itertools
import json
import logging
import queue
import threading
import time
import uuid
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from studio.pose import Pose
from studio.remote.budget import COMMANDS_PER_S, DRAIN_PER_TICK, REFUSALS_PER_S, RateLimit
from studio.remote.ledger import STARTED, CommandLedger
from studio.remote.link import Link
from studio.remote.protocol import (
    PayloadError,
    Topics,
    command_from,
    result_body,
    state_body,
)
from studio.remote.studios import Studios
from studio.remote.twin_poses import TwinPoses
from studio.robot import Cell, Command, CommandResult, RobotState

log = logging.getLogger("studio.remote")

LOOP_HZ = 60.0  # robot.advance and a state message per tick: the stream runs at this rate
OBJECTS_HZ = 10.0  # twin poses and resting places (costly contact queries) this often
MAX_LAG = 0.25  # seconds behind the wall clock after which the loop stops catching up


@dataclass
class _Active:
    command: Command
    client: str


class RobotServer:
    """Serves the cell ``robot`` (arm, gripper, world model) on ``teachin/v1/{cell}/...``; ``twins`` are streamed with the state."""

    def __init__(
        self,
        robot: Cell,
        broker_url: str,
        cell: str,
        twins: Sequence[str] = (),
        *,
        fixed: Sequence[str] = (),
        time_scale: float = 1.0,
        loop_hz: float = LOOP_HZ,
        scene_info: dict[str, str] | None = None,
        ledger: Path | None = None,
    ) -> None:
        """``fixed`` are twins that never move (the table, a bolted-down box): measured once.
        ``time_scale`` > 1 runs a *simulated* robot faster than real time (tests); a
        real arm is 1. ``scene_info`` ({"name", "hash"}) lets studios check they agree.
        ``ledger`` is the file of command ids run (:mod:`studio.remote.ledger`; None: in
        memory only, forgotten on a restart)."""
        self.robot, self.topics = robot, Topics(cell)
        self._poses = TwinPoses(robot, twins, fixed, cell)
        self.twins = self._poses.moving
        self.time_scale, self.period = float(time_scale), 1.0 / loop_hz
        self.session = uuid.uuid4().hex[:12]
        self.scene_info = scene_info
        self._inbox: queue.SimpleQueue[tuple[str, str, dict[str, Any]]] = queue.SimpleQueue()
        #: wire id -> the result as sent, kept across restarts when ``ledger`` is a file
        self.ledger = CommandLedger(ledger)
        #: the studios whose presence this robot has seen: only they may command it
        self._studios = Studios()
        self._refusals = RateLimit(REFUSALS_PER_S)
        self._next_flood_note = 0.0
        self._active: dict[str, _Active] = {}
        self._stop_ids = itertools.count(1)
        self._prev: RobotState | None = None
        self._next_objects = 0.0
        #: why the broker refused this robot (``studio robot`` then exits 2), else None
        self.refused: str | None = None
        self._stopping = threading.Event()
        self._wake = threading.Event()
        self._thread: threading.Thread | None = None
        t = self.topics
        self.link = Link(
            broker_url,
            f"robot-{cell}-{self.session}",
            t.of("connection"),
            self._presence,
            {
                t.of("command"): "command",
                t.of("query"): "query",
                t.studio_connections: "connection",
            },
            self._arrived,
            fresh_only=frozenset({"command", "query"}),
            budgets={"command": RateLimit(COMMANDS_PER_S)},
            over_budget=self._over_budget,
        )

    def _arrived(self, kind: str, topic: str, data: dict[str, Any]) -> None:
        """Network thread: queue for the loop thread and wake it, so queries need not wait a tick."""
        self._inbox.put((kind, topic, data))
        self._wake.set()

    def _over_budget(self, _kind: str, payload: bytes) -> None:
        """Network thread: a command over the rate budget, refused with a reason while the
        refusals' own budget lasts (read just far enough to find its id), else dropped."""
        if len(payload) > 65536 or not self._refusals.take():
            return
        try:
            wire_id = json.loads(payload).get("id")
        except (ValueError, AttributeError):
            return
        if isinstance(wire_id, str) and 0 < len(wire_id) <= 128:
            self._inbox.put(("refuse", "", {"id": wire_id}))
            self._wake.set()

    def _presence(self, state: str) -> dict[str, Any]:
        return {
            "session": self.session, "role": "robot", "state": state,
            "scene": self.scene_info, "time_scale": self.time_scale,
        }  # fmt: skip

    # ----- running ------------------------------------------------------------------
    def start(self) -> RobotServer:
        """Serve on a background thread (tests, notebooks); :meth:`stop` ends it."""
        self._thread = threading.Thread(target=self.serve_forever, name="robot-server", daemon=True)
        self._thread.start()
        return self

    def serve_forever(self) -> None:
        """Run the loop on this thread until :meth:`stop` (the CLI's main thread)."""
        self.link.start()
        deadline = time.monotonic()
        try:
            while not self._stopping.is_set():
                if self.link.refused is not None and not self.link.connected:
                    self.refused = self.link.refused  # bad credentials: retrying cannot help
                    break
                self.tick()
                deadline += self.period
                lag = time.monotonic() - deadline
                if lag > MAX_LAG:  # e.g. the process was paused: do not race to catch up
                    deadline = time.monotonic()
                else:
                    self._idle_until(deadline)
        finally:
            self.link.stop()
            self.ledger.close()

    def _idle_until(self, deadline: float) -> None:
        """Wait for the next tick, answering arrivals at once (commands start, queries reply)."""
        while not self._stopping.is_set() and (left := deadline - time.monotonic()) > 0:
            if self._wake.wait(left):
                self._wake.clear()
                self._drain_inbox()
                if not self._inbox.empty():
                    self._wake.set()  # more than one drain's worth: the next wait returns at once
                self._collect_results()

    def stop(self) -> None:
        self._stopping.set()
        self._wake.set()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=5)

    def tick(self) -> None:
        """One loop step: handle arrivals, advance the robot, publish what changed."""
        self._drain_inbox()
        self._stop_for_gone_studios()
        try:
            self.robot.advance(self.period * self.time_scale)
        except Exception as exc:  # a faulting robot is reported, not fatal to the server
            self._fault(exc)
        self._collect_results()
        state = self.robot.state()
        self._held_events(state)
        now = time.monotonic()
        with_objects = now >= self._next_objects
        if with_objects:
            self._next_objects = now + 1.0 / OBJECTS_HZ
        body = self._state_body(state, with_objects)
        self.link.publish("state", self.topics.of("state"), {"session": self.session, **body})

    def _fault(self, exc: Exception) -> None:
        """A motion that made the robot fault is ended, once: its commands fail, the arm stops.

        Left running, the same motion faulted again on every tick (60 tracebacks a
        second) until someone sent a stop.
        """
        log.error("robot %s: advance failed: %s", self.topics.cell, exc, exc_info=True)
        self._event("faulted", None, None, f"the robot faulted: {exc}"[:2000])
        for wire_id in list(self._active):
            self._finish(wire_id, CommandResult(wire_id, "error", f"the robot faulted: {exc}"))
        try:
            self.robot.submit(Command("stop", id=f"{self.session}:stop-{next(self._stop_ids)}"))
        except Exception:
            log.exception("robot %s: stopping after the fault failed too", self.topics.cell)

    def _drain_inbox(self, limit: int = DRAIN_PER_TICK) -> None:
        """At most ``limit`` arrivals: the tick's state goes out before the rest are read."""
        for _ in range(limit):
            try:
                kind, _topic, data = self._inbox.get_nowait()
            except queue.Empty:
                break
            if kind == "command":
                self._on_command(data)
            elif kind == "refuse":
                self._refuse(data["id"], "refused: too many commands (more than "
                             f"{COMMANDS_PER_S:.0f} a second); send it again later")  # fmt: skip
            elif kind == "query":
                self._on_query(data)
            else:
                self._studios.heard(data)
        self._note_flood()

    def _note_flood(self) -> None:
        now = time.monotonic()
        if now < self._next_flood_note:
            return
        self._next_flood_note = now + 1.0
        dropped = self.link.budget_refused("command")
        if dropped:
            log.warning(
                "robot %s: refused %d commands over the %.0f a second budget",
                self.topics.cell, dropped, COMMANDS_PER_S,
            )  # fmt: skip

    def _on_command(self, data: dict[str, Any]) -> None:
        wire_id = data["id"]
        known = self.ledger.get(wire_id)
        if known is not None and wire_id not in self._active:
            if known == STARTED:  # it was running when this robot stopped: never run twice
                self._finish(wire_id, CommandResult(
                    wire_id, "error", "interrupted: the robot restarted while running it; "
                    "it is not run again"))  # fmt: skip
            else:  # a duplicate: the same answer again, nothing re-run
                self.link.republish("result", self.topics.of("result"), known)
            return
        if wire_id in self._active:
            return  # already running; its one result follows
        if data["client"] not in self._studios:
            self._refuse(wire_id, f"refused: no studio '{data['client']}' is present on cell "
                         f"'{self.topics.cell}' (its connection topic says nothing)")  # fmt: skip
            return
        self.ledger.started(wire_id)
        try:
            command = command_from(data)
        except PayloadError as exc:
            log.warning("robot %s: rejected command %s: %s", self.topics.cell, wire_id, exc)
            self._finish(wire_id, CommandResult(wire_id, "error", f"rejected: {exc}"))
            return
        self._active[wire_id] = _Active(command, data["client"])
        try:
            self.robot.submit(command)
        except Exception as exc:
            log.exception("robot %s: command %s failed", self.topics.cell, wire_id)
            self._finish(wire_id, CommandResult(wire_id, "error", f"the robot failed: {exc}"))

    def _on_query(self, data: dict[str, Any]) -> None:
        answer: dict[str, Any] = {
            "session": self.session,
            "id": data["id"],
            "ok": True,
            "message": "",
        }
        try:
            if data["kind"] == "reachable":
                answer["reachable"] = bool(self.robot.reachable(Pose.from_json(data.get("pose"))))
            else:
                self.robot.world.reset()
                self._collect_results()
        except Exception as exc:  # bad pose or a failing robot: answered, never fatal
            answer.update(ok=False, message=f"{data['kind']} failed: {exc}"[:2000])
        self.link.publish("answer", self.topics.of("answer"), answer)

    def _refuse(self, wire_id: str, reason: str) -> None:
        """A command not run: one result saying why (with the state, without the twins'
        costly poses), not recorded, so the same id may be sent again once welcome."""
        body = result_body(
            CommandResult(wire_id, "error", reason, None), self.session,
            self._state_body(self.robot.state(), with_objects=False),
        )  # fmt: skip
        self.link.publish("result", self.topics.of("result"), body)

    def _stop_for_gone_studios(self) -> None:
        """The dead-man's switch: stop the motions of a studio that stayed away."""
        for studio in self._studios.given_up(self.link.connected):
            self._stop_commands_of(studio)

    def _stop_commands_of(self, studio: str) -> None:
        if any(a.client == studio and a.command.kind != "stop" for a in self._active.values()):
            log.warning(
                "robot %s: studio %s is gone; stopping its motion", self.topics.cell, studio
            )
            stop = Command("stop", id=f"{self.session}:stop-{next(self._stop_ids)}")
            self._active[stop.id] = _Active(stop, self.session)
            self.robot.submit(stop)

    # ----- departures -------------------------------------------------------------------
    def _collect_results(self) -> None:
        for wire_id in list(self._active):
            res = self.robot.result(wire_id)
            if res is not None:
                self._finish(wire_id, res)

    def _finish(self, wire_id: str, res: CommandResult) -> None:
        active = self._active.pop(wire_id, None)
        state = self._state_body(self.robot.state(), with_objects=True)
        body = result_body(
            CommandResult(wire_id, res.status, res.message, res.held), self.session, state
        )
        self.ledger.finished(wire_id, self.link.publish("result", self.topics.of("result"), body))
        kind = active.command.kind if active else None
        event = _event_for_result(kind, res.status)
        if event:
            self._event(event, wire_id, res.held, res.message)

    def _held_events(self, state: RobotState) -> None:
        """grasped: the held object appears; dropped: it vanishes with the gripper still closed."""
        prev, self._prev = self._prev, state
        if prev is None or prev.held == state.held:
            return
        running = next(iter(self._active), None)
        if state.held is not None:
            self._event("grasped", running, state.held, f"holding the {state.held}")
        elif state.gripper_closed:
            self._event("dropped", running, prev.held, f"lost the {prev.held}")

    def _event(self, kind: str, command: str | None, obj: str | None, message: str) -> None:
        body = {
            "session": self.session, "kind": kind, "command": command, "object": obj,
            "message": message[:2000], "time": round(float(self.robot.state().time), 6),
        }  # fmt: skip
        self.link.publish("event", self.topics.of("event"), body)

    def _state_body(self, state: RobotState, with_objects: bool) -> dict[str, Any]:
        objects = self._poses.body() if with_objects else None
        return state_body(state, list(self._active), objects)


def _event_for_result(kind: str | None, status: str) -> str | None:
    """Which event a finished command is (drops come from the held object vanishing)."""
    if status in ("ok", "contact") and kind in ("move", "move_joints"):
        return "arrived"
    return {"unreachable": "unreachable", "error": "faulted", "stopped": "stopped"}.get(status)
