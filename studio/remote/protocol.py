"""The teachin-mqtt/1 contract: topic names, and JSON payloads checked against a schema.

Both sides (:mod:`studio.remote.client`, :mod:`studio.remote.server`) and any
third-party robot driver speak only what this module encodes, so the wire format
lives in one place; ``docs/mqtt.md`` describes it for people and
``static/mqtt.schema.json`` for machines. Decoding never trusts the network:
size, JSON syntax and schema are checked before a field is read, and every
failure is one :class:`PayloadError` the caller logs and drops.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlparse

from studio import jsonio, schemas
from studio.pose import Pose
from studio.robot import Command, CommandResult, RobotState

VERSION = "teachin-mqtt/1"
TOPIC_ROOT = "teachin/v1"
#: Larger payloads are dropped unread: a state message of a 50-twin cell is ~10 KB.
MAX_PAYLOAD = 256 * 1024
DEFAULT_PORT = 1883
DEFAULT_TLS_PORT = 8883
#: Message kinds, each with its definition in the schema and its topic below.
KINDS = ("command", "result", "state", "event", "connection", "query", "answer")
QOS = {"command": 1, "result": 1, "state": 0, "event": 1, "connection": 1, "query": 1, "answer": 1}
CONNECTION_STATES = ("ONLINE", "OFFLINE", "CONNECTIONBROKEN")


class PayloadError(ValueError):
    """A message that is not a valid teachin-mqtt/1 payload; the text says why."""


@dataclass(frozen=True)
class Topics:
    """The topics of one work cell: ``teachin/v1/{cell}/{kind}``."""

    cell: str

    def __post_init__(self) -> None:
        check_cell_name(self.cell)

    def of(self, kind: str) -> str:
        """The topic of a message kind (see :data:`KINDS`)."""
        return f"{TOPIC_ROOT}/{self.cell}/{kind}"

    def studio_connection(self, client: str) -> str:
        """Each studio's own retained connection topic (its last will goes there too)."""
        return f"{TOPIC_ROOT}/{self.cell}/studio/{client}/connection"

    @property
    def studio_connections(self) -> str:
        return f"{TOPIC_ROOT}/{self.cell}/studio/+/connection"


def check_cell_name(cell: str) -> str:
    """Cells become topic levels: no '/', no MQTT wildcards, nothing invisible."""
    if not cell or len(cell) > 64 or not all(c.isalnum() or c in "-_." for c in cell):
        raise ValueError(f"cell name {cell!r}: use 1-64 letters, digits, '-', '_' or '.'")
    return cell


@dataclass(frozen=True)
class BrokerAddress:
    """Where the broker is, and whether the connection is TLS (``mqtts://``)."""

    host: str
    port: int
    tls: bool = False


def parse_broker_url(url: str) -> BrokerAddress:
    """``mqtt://HOST:PORT`` (or ``HOST:PORT``, ``HOST``), or ``mqtts://HOST[:8883]`` for TLS.

    Credentials never go in the URL (it shows in ``ps`` and in logs): they come from
    the environment (:mod:`studio.remote.link`), so a user name in it is refused.
    """
    parsed = urlparse(url if "://" in url else f"mqtt://{url}")
    if parsed.scheme not in ("mqtt", "tcp", "mqtts", "ssl") or not parsed.hostname:
        raise ValueError(f"broker {url!r}: expected mqtt://HOST:PORT or mqtts://HOST:PORT")
    if parsed.username or parsed.password:
        raise ValueError(
            "broker URL: no user name or password in it; set TEACHIN_MQTT_USERNAME and "
            "TEACHIN_MQTT_PASSWORD (or TEACHIN_MQTT_PASSWORD_FILE) instead"
        )
    tls = parsed.scheme in ("mqtts", "ssl")
    try:
        port = parsed.port or (DEFAULT_TLS_PORT if tls else DEFAULT_PORT)
    except ValueError as exc:
        raise ValueError(f"broker {url!r}: bad port") from exc
    return BrokerAddress(parsed.hostname, port, tls)


# ----- encoding and decoding -------------------------------------------------


def encode(body: dict[str, Any], seq: int) -> bytes:
    """A payload with the teachin-mqtt/1 header (version, seq, stamp) added."""
    message = {"version": VERSION, "seq": seq, "stamp": round(time.time(), 6), **body}
    return json.dumps(message, allow_nan=False, separators=(",", ":")).encode()


def decode(kind: str, payload: bytes | bytearray) -> dict[str, Any]:
    """Size, JSON and schema checks, in that order; raises :class:`PayloadError`."""
    if len(payload) > MAX_PAYLOAD:
        raise PayloadError(f"{kind}: {len(payload)} bytes is over the {MAX_PAYLOAD}-byte limit")
    try:
        data = jsonio.loads(payload)
    except jsonio.JsonInputError as exc:
        raise PayloadError(f"{kind}: {exc}") from None
    if kind not in KINDS:
        raise ValueError(f"unknown message kind {kind!r}")
    problem = schemas.first_problem(schemas.validator("mqtt", kind), data)
    if problem is not None:
        where = "/".join(str(p) for p in problem.path) or "(top)"
        raise PayloadError(f"{kind}: {where}: {problem.reason}")
    return data


# ----- commands and results ---------------------------------------------------


def command_body(command: Command, wire_id: str, client: str) -> dict[str, Any]:
    return {
        "id": wire_id,
        "client": client,
        "kind": command.kind,
        "pose": None if command.pose is None else command.pose.to_json(),
        "joints": None if command.joints is None else [float(v) for v in command.joints],
        "via": [[float(v) for v in q] for q in command.via],
        "blend": command.blend,
        "force": command.force,
        "speed": command.speed,
        "until_contact": command.until_contact,
        "linear": command.linear,
        "watch_held": command.watch_held,
    }


def command_from(data: dict[str, Any]) -> Command:
    """A decoded command payload as a :class:`Command` (its id is the wire id)."""
    pose = data.get("pose")
    joints = data.get("joints")
    try:
        return Command(
            kind=data["kind"],
            pose=None if pose is None else Pose.from_json(pose),
            joints=None if joints is None else tuple(float(v) for v in joints),
            via=tuple(tuple(float(v) for v in q) for q in data.get("via", ())),
            blend=float(data.get("blend", 0.0)),
            force=data.get("force"),
            speed=float(data.get("speed", 1.0)),
            until_contact=bool(data.get("until_contact", False)),
            linear=bool(data.get("linear", False)),
            watch_held=data.get("watch_held"),
            id=data["id"],
        )
    except (ValueError, OverflowError, TypeError) as exc:  # float() of a huge int overflows
        raise PayloadError(f"command {data['id']}: {exc}") from None


def result_body(result: CommandResult, session: str, state: dict[str, Any]) -> dict[str, Any]:
    return {
        "session": session,
        "id": result.id,
        "status": result.status,
        "message": result.message[:2000],
        "held": result.held,
        "state": state,
    }


def result_from(data: dict[str, Any], local_id: str) -> CommandResult:
    return CommandResult(local_id, data["status"], data["message"], data["held"])


# ----- the state stream --------------------------------------------------------


def state_body(
    state: RobotState, active: list[str], objects: dict[str, Any] | None
) -> dict[str, Any]:
    """A robot state as the stream carries it; ``objects`` only when freshly measured."""
    body = {
        "joints": [round(float(v), 6) for v in state.joints],
        "tcp": state.tcp.to_json(),
        "gripper_width": round(max(0.0, float(state.gripper_width)), 6),
        "gripper_closed": state.gripper_closed,
        "held": state.held,
        "busy": state.busy,
        "time": round(float(state.time), 6),
        "active": active[:64],
    }
    if objects is not None:
        body["objects"] = objects
    return body


def objects_body(poses: dict[str, Pose], resting: dict[str, str | None]) -> dict[str, Any]:
    return {k: {"pose": p.to_json(), "resting_in": resting.get(k)} for k, p in poses.items()}


def state_from(data: dict[str, Any], online: bool) -> RobotState:
    """The :class:`RobotState` of a decoded state body; raises :class:`PayloadError`."""
    try:
        return RobotState(
            joints=tuple(float(v) for v in data["joints"]),
            tcp=Pose.from_json(data["tcp"]),
            gripper_width=float(data["gripper_width"]),
            gripper_closed=bool(data["gripper_closed"]),
            held=data["held"],
            busy=bool(data["busy"]),
            online=online,
            time=float(data["time"]),
        )
    except ValueError as exc:
        raise PayloadError(f"state: {exc}") from None


def objects_from(data: dict[str, Any]) -> dict[str, tuple[Pose, str | None]]:
    """Twin poses and resting places of a state body (empty if it carries none)."""
    out: dict[str, tuple[Pose, str | None]] = {}
    for twin, entry in data.get("objects", {}).items():
        try:
            out[twin] = (Pose.from_json(entry["pose"]), entry["resting_in"])
        except ValueError as exc:
            raise PayloadError(f"state: objects/{twin}: {exc}") from None
    return out
