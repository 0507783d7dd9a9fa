"""The studio side of teachin-mqtt/1: :class:`MqttRobot` is a :class:`studio.robot.Controller`
whose arm and gripper are another process, reached through an MQTT broker; its
:attr:`MqttRobot.cell` is the engine's seam.

The executor cannot tell it from the in-process simulator: ``submit`` publishes
and returns, ``advance`` waits real time while paho's thread receives,
``result`` gives each command's one result. What the network adds is made
explicit instead of hanging the task: a robot that is gone gives ``offline``
results at once, one that stops answering gives ``timeout``; duplicates and
stale messages are ignored by id and sequence; bad payloads are logged and dropped.
"""

from __future__ import annotations

import itertools
import logging
import threading
import time
import uuid
from collections import deque
from dataclasses import dataclass, replace
from typing import Any

from studio.pose import Pose
from studio.remote.link import Link, refused_message
from studio.remote.protocol import (
    Topics,
    command_body,
    objects_from,
    result_from,
    state_from,
)
from studio.robot import (
    Cell,
    Command,
    CommandResult,
    Joints,
    ResultStatus,
    RobotState,
    RobotUnavailable,
    cell_of,
)
from studio.scene import Scene
from studio.ur10.kinematics import UR10Kinematics

log = logging.getLogger("studio.remote")

DEFAULT_TIMEOUT = 5.0
#: How long pending commands wait for a robot that went offline to come back as the same
#: session (a broker restart also fires its last will); then they are ``offline``.
OFFLINE_GRACE = 1.5
#: The robot streams its state at 30 Hz: this long without one (or its presence), it is gone,
#: though the broker's last will for it comes only after 1.5 x its keep-alive (7.5 s).
STATE_SILENCE = 2.0
_SILENT = f"no state from it for {STATE_SILENCE:g} s"
_NO_STATE = RobotState((0.0,) * 6, Pose((0.0, 0.0, 0.0)), 0.0, False, None, False, online=False)


@dataclass
class _Pending:
    local_id: str
    kind: str
    payload: bytes  # as sent: a resend after a broker outage is the same message
    session: str | None
    deadline: float


class MqttRobot:
    """A robot cell over MQTT; a :class:`studio.robot.Controller`.

    ``timeout`` is how long a command may go without a sign of life (the robot's
    state stream lists the commands it is working on, so long motions are fine)
    and how long a query (``reachable``, ``reset``) may take.
    """

    def __init__(
        self, broker_url: str, cell: str, base: Pose | None = None, timeout: float = DEFAULT_TIMEOUT
    ) -> None:
        self.broker_url, self.cell_name, self.timeout = broker_url, cell, float(timeout)
        #: the arm's kinematics, known here: reachability needs no round trip
        self.kinematics = UR10Kinematics(base)
        self.topics = Topics(cell)
        self.client = "s" + uuid.uuid4().hex[:10]
        self._lock = threading.Condition(threading.RLock())
        self._pending: dict[str, _Pending] = {}
        self._results: dict[str, CommandResult] = {}
        self._answers: dict[str, dict[str, Any]] = {}
        self._queries = itertools.count(1)
        self._cancels = itertools.count(1)
        self._state: RobotState | None = None
        self._state_seq = -1
        self._state_wall = 0.0
        self._event_seq = -1
        self._objects: dict[str, tuple[Pose, str | None]] = {}
        self._robot_session: str | None = None
        self._robot_online = False
        self._offline_since: float | None = None
        self._offline_reason = ""
        self._events: deque[dict[str, Any]] = deque(maxlen=1000)
        self.ignored = 0  # duplicate, stale or foreign messages ignored (diagnostics, tests)
        t = self.topics
        subscriptions = {
            t.of("connection"): "connection", t.of("state"): "state", t.of("result"): "result",
            t.of("event"): "event", t.of("answer"): "answer",
        }  # fmt: skip
        self.link = Link(
            broker_url, f"studio-{cell}-{self.client}", t.studio_connection(self.client),
            lambda s: {"session": self.client, "role": "studio", "state": s},
            subscriptions, self._on_message, self._on_link,
        )  # fmt: skip
        self.link.start()

    # ----- the Controller interface ------------------------------------------------------
    def submit(self, command: Command) -> str:
        """Publish and return at once; offline gives an ``offline`` result immediately."""
        with self._lock:
            self._results.pop(command.id, None)
            if not self.online:
                msg = f"the robot of cell '{self.cell_name}' is offline; {command.kind} not sent"
                self._results[command.id] = CommandResult(command.id, "offline", msg)
                return command.id
            wire_id = f"{self.client}:{command.id}"
            body = command_body(command, wire_id, self.client)
            payload = self.link.publish("command", self.topics.of("command"), body)
            deadline = time.monotonic() + self.timeout
            self._pending[wire_id] = _Pending(
                command.id, command.kind, payload, self._robot_session, deadline
            )
        return command.id

    def advance(self, seconds: float) -> None:
        """The robot runs in real time: wait, while paho's thread takes in what arrives."""
        time.sleep(max(0.0, seconds))
        with self._lock:
            self._expire()

    def result(self, command_id: str) -> CommandResult | None:
        with self._lock:
            self._expire()
            return self._results.get(command_id)

    def state(self) -> RobotState:
        with self._lock:
            state, online = self._state or _NO_STATE, self.online
            # a robot that cannot be heard is not known to be moving: nobody may wait on it
            return replace(state, online=online, busy=state.busy and online)

    def object_pose(self, twin_id: str) -> Pose:
        """From the state stream (10 Hz, and fresh with every result)."""
        return self._object(twin_id)[0]

    def resting_in(self, twin_id: str) -> str | None:
        return self._object(twin_id)[1]

    def jog(self, joints: Joints) -> None:
        """Guiding over the wire: a joint move at full guiding speed, replacing the last one."""
        self.submit(Command("move_joints", joints=tuple(joints)))

    @property
    def cell(self) -> Cell:
        """This remote robot as the engine's seam; the world model is the robot's own."""
        return cell_of(self, RemoteWorld(self))

    def reset(self) -> None:
        answer = self._query("reset", None)
        if not answer["ok"]:
            raise RobotUnavailable(f"cell '{self.cell_name}': {answer['message']}")

    def close(self) -> None:
        self.link.stop()

    # ----- beyond the interface --------------------------------------------------------
    @property
    def online(self) -> bool:
        """Connected to the broker, and the robot's retained presence says ONLINE."""
        return self.link.connected and self._robot_online

    def wait_online(self, timeout: float) -> bool:
        """Until online with a first full state (objects included), or ``timeout`` passes."""
        with self._lock:
            return self._lock.wait_for(lambda: self.online and bool(self._objects), timeout)

    def events(self) -> list[dict[str, Any]]:
        """The robot's recent events (arrived, grasped, dropped, unreachable, faulted, stopped)."""
        with self._lock:
            return list(self._events)

    # ----- arrivals (paho's network thread) ------------------------------------------------
    def _on_link(self, up: bool) -> None:
        with self._lock:
            if not up:
                self._robot_online = False  # unknown until the retained presence arrives again
            self._lock.notify_all()

    def _on_message(self, kind: str, _topic: str, data: dict[str, Any]) -> None:
        with self._lock:
            {
                "connection": self._on_presence, "state": self._on_state, "result": self._on_result,
                "event": self._on_event, "answer": self._on_answer,
            }[kind](data)  # fmt: skip
            self._lock.notify_all()

    def _on_presence(self, data: dict[str, Any]) -> None:
        session, online = data["session"], data["state"] == "ONLINE"
        if data["role"] != "robot" or (not online and session != self._robot_session):
            self.ignored += 1
            return
        if not online:
            self._robot_online, self._offline_since = False, time.monotonic()
            self._offline_reason = data["state"]
            return
        if session != self._robot_session:
            self._fail_pending(
                "offline", f"the robot of cell '{self.cell_name}' restarted; the command was lost"
            )
            self._robot_session, self._state_seq, self._event_seq = session, -1, -1
        was, self._robot_online, self._offline_since = self._robot_online, True, None
        self._state_wall = time.monotonic()  # a sign of life: silence is measured from here
        if not was:  # back after a broker outage: resend, the robot answers duplicates from memory
            for pending in self._pending.values():
                self.link.republish("command", self.topics.of("command"), pending.payload)

    def _on_state(self, data: dict[str, Any]) -> None:
        if not self._fresh_state(data):
            return
        if self._offline_reason == _SILENT and not self._robot_online:
            self._robot_online, self._offline_since = True, None  # it was only quiet
        now = time.monotonic()
        for wire_id in data["active"]:
            if (pending := self._pending.get(wire_id)) is not None:
                pending.deadline = now + self.timeout
        self._take_state(data, data["seq"])

    def _fresh_state(self, data: dict[str, Any]) -> bool:
        if data["session"] != self._robot_session or data["seq"] <= self._state_seq:
            self.ignored += 1
            return False
        return True

    def _take_state(self, body: dict[str, Any], seq: int) -> None:
        state, objects = state_from(body, True), objects_from(body)
        self._state, self._state_seq, self._state_wall = state, seq, time.monotonic()
        self._objects.update(objects)

    def _on_result(self, data: dict[str, Any]) -> None:
        pending = self._pending.pop(data["id"], None)
        if pending is None:  # a duplicate, an answer given up on, or another studio's
            self.ignored += 1
            return
        self._results[pending.local_id] = result_from(data, pending.local_id)
        if (
            "state" in data
            and data["session"] == self._robot_session
            and data["seq"] > self._state_seq
        ):
            self._take_state(data["state"], data["seq"])  # the state the result left behind

    def _on_event(self, data: dict[str, Any]) -> None:
        if data["session"] != self._robot_session or data["seq"] <= self._event_seq:
            self.ignored += 1
            return
        self._event_seq = data["seq"]
        self._events.append(data)

    def _on_answer(self, data: dict[str, Any]) -> None:
        if data["id"].startswith(self.client + ":"):
            self._answers[data["id"]] = data

    # ----- time-outs, queries, helpers ----------------------------------------------------------
    def _expire(self) -> None:
        """Commands without a sign of life for ``timeout``: a clear ``timeout`` result each;
        all of them ``offline`` once the robot has been gone for :data:`OFFLINE_GRACE`."""
        now = time.monotonic()
        if self.online and self._state is not None and now - self._state_wall > STATE_SILENCE:
            # gone without a word (SIGKILL, a pulled cable): offline now, not at its last will
            self._robot_online, self._offline_reason = False, _SILENT
            self._fail_pending(
                "offline", f"the robot of cell '{self.cell_name}' went offline ({_SILENT})"
            )
        if self._offline_since is not None and now - self._offline_since > OFFLINE_GRACE:
            self._offline_since = None
            why = f"the robot of cell '{self.cell_name}' went offline ({self._offline_reason})"
            self._fail_pending("offline", why)
        for wire_id, pending in list(self._pending.items()):
            if pending.deadline > now:
                continue
            del self._pending[wire_id]
            age = (
                f"its last state is {now - self._state_wall:.1f} s old"
                if self._state
                else "no state yet"
            )
            msg = (
                f"no answer from the robot of cell '{self.cell_name}' to {pending.kind} "
                f"{pending.local_id} within {self.timeout:.1f} s ({age})"
            )
            self._results[pending.local_id] = CommandResult(pending.local_id, "timeout", msg)
            log.warning(msg)
            self._cancel()

    def _cancel(self) -> None:
        """After a timeout, stop the robot: if it wakes up, it must not finish a stale motion."""
        if self.link.connected:
            wire_id = f"{self.client}:cancel-{next(self._cancels)}"
            body = command_body(Command("stop"), wire_id, self.client)
            self.link.publish("command", self.topics.of("command"), body)

    def _fail_pending(self, status: ResultStatus, message: str) -> None:
        for pending in self._pending.values():
            self._results[pending.local_id] = CommandResult(pending.local_id, status, message)
        self._pending.clear()

    def _query(self, kind: str, pose: Pose | None) -> dict[str, Any]:
        with self._lock:
            if not self.online:
                raise RobotUnavailable(f"the robot of cell '{self.cell_name}' is offline ({kind})")
            qid = f"{self.client}:q{next(self._queries)}"
            body = {"id": qid, "client": self.client, "kind": kind, "pose": pose and pose.to_json()}
            self.link.publish("query", self.topics.of("query"), body)
            if not self._lock.wait_for(lambda: qid in self._answers, self.timeout):
                raise RobotUnavailable(
                    f"no answer from the robot of cell '{self.cell_name}' to {kind} within {self.timeout:.1f} s"
                )
            return self._answers.pop(qid)

    def _object(self, twin_id: str) -> tuple[Pose, str | None]:
        with self._lock:
            try:
                return self._objects[twin_id]
            except KeyError:
                raise KeyError(
                    f"'{twin_id}' is not in the state stream of cell '{self.cell_name}'"
                ) from None


class RemoteWorld:
    """The remote robot's world model (:class:`studio.robot.WorldModel`), from its state stream."""

    def __init__(self, robot: MqttRobot) -> None:
        self._robot = robot

    def pose_of(self, twin_id: str) -> Pose:
        return self._robot.object_pose(twin_id)

    def resting_in(self, twin_id: str) -> str | None:
        return self._robot.resting_in(twin_id)

    def reset(self) -> None:
        self._robot.reset()


def connect_robot(broker_url: str, cell: str, scene: Scene, timeout: float = 10.0) -> MqttRobot:
    """An :class:`MqttRobot` whose robot is online, or :class:`RobotUnavailable` saying why not."""
    robot = MqttRobot(broker_url, cell, scene.robot_base, timeout=min(timeout, DEFAULT_TIMEOUT))
    if robot.wait_online(timeout):
        return robot
    reachable, refused = robot.link.connected, robot.link.refused
    robot.close()
    if refused is not None:
        raise RobotUnavailable(refused_message(broker_url, refused))
    if not reachable:
        raise RobotUnavailable(f"cannot reach the MQTT broker at {broker_url} (is it running?)")
    raise RobotUnavailable(
        f"no robot online for cell '{cell}' on {broker_url} within {timeout:.0f} s "
        f"(start one with: studio robot --broker {broker_url} --cell {cell})"
    )
