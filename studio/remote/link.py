"""One participant's MQTT connection: retained presence with a last will, self-healing, and a
gate that lets only valid teachin-mqtt/1 payloads through.

The studio (client) and the robot (server) need the same things of the broker:
announce ``ONLINE`` on a retained topic and leave ``CONNECTIONBROKEN`` as the last
will, resubscribe after every reconnect (a restarted Mosquitto forgets sessions),
and never let a bad payload reach their logic. Both build on :class:`Link`.
"""

from __future__ import annotations

import itertools
import logging
import os
import socket
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import paho.mqtt.client as mqtt

from studio.remote.budget import RateLimit
from studio.remote.protocol import QOS, PayloadError, decode, encode, parse_broker_url

log = logging.getLogger("studio.remote")

#: (kind, topic, decoded payload) -> None, called on paho's network thread.
Handler = Callable[[str, str, dict[str, Any]], None]
KEEPALIVE = 5  # seconds; the broker sends the last will after 1.5 x this of silence
RECONNECT_MIN, RECONNECT_MAX = 0.2, 2.0  # seconds between reconnection attempts
#: paho's window of QoS 1 messages awaiting their PUBACK; 0 is no window. With paho's
#: default of 20, a flood of commands (60,000 in 5 s on 2 busy cores) left a few of the
#: robot's results without a processed PUBACK; once 20 were, every later result queued
#: behind them for good while the QoS 0 state still flowed (reproduced 5 runs in 5 under
#: load; none with no window). Results are few (the command budget bounds them), so
#: nothing is gained by a window, and an answer must never wait on a lost acknowledgement.
INFLIGHT_WINDOW = 0


ENV_USERNAME = "TEACHIN_MQTT_USERNAME"
ENV_PASSWORD = "TEACHIN_MQTT_PASSWORD"
ENV_PASSWORD_FILE = "TEACHIN_MQTT_PASSWORD_FILE"
ENV_CA_FILE = "TEACHIN_MQTT_CA_FILE"


@dataclass(frozen=True)
class BrokerAuth:
    """Who this participant is to the broker, and whom it trusts for TLS.

    From the environment only, never the command line (``ps`` shows every argument):
    ``TEACHIN_MQTT_USERNAME`` with ``TEACHIN_MQTT_PASSWORD`` or
    ``TEACHIN_MQTT_PASSWORD_FILE`` (the file's first line), and ``TEACHIN_MQTT_CA_FILE``
    for an ``mqtts://`` broker whose certificate is not signed by a system CA.
    """

    username: str | None = None
    password: str | None = None
    ca_file: str | None = None

    @staticmethod
    def from_env(env: Mapping[str, str] | None = None) -> BrokerAuth:
        """The environment's settings; :class:`ValueError` naming the variable when one is bad."""
        env = os.environ if env is None else env
        username = env.get(ENV_USERNAME) or None
        password = env.get(ENV_PASSWORD) or None
        pw_file = env.get(ENV_PASSWORD_FILE)
        if pw_file:
            try:
                lines = Path(pw_file).read_text(encoding="utf-8").splitlines()
            except (OSError, UnicodeDecodeError) as exc:
                raise ValueError(f"{ENV_PASSWORD_FILE}={pw_file}: cannot read it ({exc})") from None
            password = lines[0] if lines else ""
        if password is not None and username is None:
            raise ValueError(f"a broker password is set but no {ENV_USERNAME}")
        ca_file = env.get(ENV_CA_FILE) or None
        if ca_file and not Path(ca_file).is_file():
            raise ValueError(f"{ENV_CA_FILE}={ca_file}: no such file")
        return BrokerAuth(username, password, ca_file)


def refused_message(broker_url: str, reason: str) -> str:
    """One line for a broker that refused a participant, the same from every command."""
    return (
        f"the MQTT broker at {broker_url} refused the connection ({reason}); "
        "check TEACHIN_MQTT_USERNAME and TEACHIN_MQTT_PASSWORD"
    )


class Link:
    """A paho client that keeps itself connected and subscribed; see the module docstring."""

    def __init__(
        self,
        broker_url: str,
        client_id: str,
        presence_topic: str,
        presence: Callable[[str], dict[str, Any]],
        subscriptions: dict[str, str],
        handler: Handler,
        on_change: Callable[[bool], None] | None = None,
        *,
        fresh_only: frozenset[str] = frozenset(),
        budgets: Mapping[str, RateLimit] | None = None,
        over_budget: Callable[[str, bytes], None] | None = None,
    ) -> None:
        """``presence(state)`` builds the connection payload; ``subscriptions`` maps
        topic filters to message kinds (the schema definition a payload must match).

        Messages of a kind in ``fresh_only`` that the broker retained are ignored (a
        retained command is a planted one: it would run at every start). A kind with a
        ``budgets`` entry spends from it before its payload is even decoded; what is
        over budget goes, undecoded, to ``over_budget``."""
        address = parse_broker_url(broker_url)
        self.host, self.port, self.tls = address.host, address.port, address.tls
        self.auth = BrokerAuth.from_env()
        #: why the broker last refused this participant ("Not authorized", ...), else None
        self.refused: str | None = None
        self.client_id = client_id
        self._presence_topic, self._presence = presence_topic, presence
        self._subscriptions, self._handler, self._on_change = subscriptions, handler, on_change
        self._fresh_only, self._budgets = fresh_only, dict(budgets or {})
        self._over_budget = over_budget
        self.ignored_retained = 0  # retained messages of a fresh-only kind, ignored
        self._seq = itertools.count(1)
        self._connected = threading.Event()
        self._warned_unreachable = False
        self._closing = False
        self.dropped = 0  # payloads dropped as malformed, for tests and diagnostics
        self._mqtt = self._make_client()

    def _make_client(self) -> mqtt.Client:
        c = mqtt.Client(
            mqtt.CallbackAPIVersion.VERSION2, client_id=self.client_id, clean_session=True
        )
        will = encode(self._presence("CONNECTIONBROKEN"), 0)
        c.will_set(self._presence_topic, will, qos=1, retain=True)
        c.max_inflight_messages_set(INFLIGHT_WINDOW)
        # paho-mqtt 2 annotates the delays as int; they are used as float seconds
        c.reconnect_delay_set(RECONNECT_MIN, RECONNECT_MAX)  # type: ignore[arg-type]
        c.on_connect, c.on_disconnect = self._on_connect, self._on_disconnect
        c.on_connect_fail, c.on_message = self._on_connect_fail, self._on_message
        c.on_socket_open = _no_delay
        if self.auth.username is not None:
            c.username_pw_set(self.auth.username, self.auth.password)
        if self.tls:
            c.tls_set(ca_certs=self.auth.ca_file)  # None: the system's CAs; hostname checked
        return c

    # ----- lifecycle ------------------------------------------------------------
    def start(self) -> None:
        """Connect in the background; paho keeps retrying until :meth:`stop`."""
        self._mqtt.connect_async(self.host, self.port, keepalive=KEEPALIVE)
        self._mqtt.loop_start()

    def stop(self) -> None:
        """Leave cleanly: ``OFFLINE`` on the presence topic, then disconnect."""
        self._closing = True
        if self._connected.is_set():
            info = self._mqtt.publish(
                self._presence_topic, encode(self._presence("OFFLINE"), self.next_seq()), 1, True
            )
            try:
                info.wait_for_publish(timeout=1.0)
            except RuntimeError:
                pass
        self._mqtt.disconnect()
        self._mqtt.loop_stop()

    @property
    def connected(self) -> bool:
        return self._connected.is_set()

    def wait_connected(self, timeout: float) -> bool:
        return self._connected.wait(timeout)

    def budget_refused(self, kind: str) -> int:
        """How many ``kind`` messages were over budget since the last call."""
        budget = self._budgets.get(kind)
        return 0 if budget is None else budget.take_refused()

    def next_seq(self) -> int:
        return next(self._seq)

    def publish(self, kind: str, topic: str, body: dict[str, Any], retain: bool = False) -> bytes:
        """Send one message (QoS by kind) and return its bytes; paho queues QoS 1 while offline."""
        payload = encode(body, self.next_seq())
        self.republish(kind, topic, payload, retain)
        return payload

    def republish(self, kind: str, topic: str, payload: bytes, retain: bool = False) -> None:
        """Send a message again byte for byte (same seq), as an answer to a duplicate."""
        self._mqtt.publish(topic, payload, qos=QOS[kind], retain=retain)

    # ----- paho callbacks (network thread) ---------------------------------------
    def _on_connect(self, client: mqtt.Client, _u: Any, _f: Any, reason: Any, _p: Any) -> None:
        if reason.is_failure:
            first = self.refused is None
            self.refused = str(reason)
            if not first:
                return
            log.warning(
                "%s: broker %s:%d refused the connection: %s",
                self.client_id,
                self.host,
                self.port,
                reason,
            )
            return
        for topic_filter, kind in self._subscriptions.items():
            client.subscribe(topic_filter, qos=QOS[kind])
        presence = encode(self._presence("ONLINE"), self.next_seq())
        client.publish(self._presence_topic, presence, qos=1, retain=True)
        self._warned_unreachable = False
        self.refused = None
        self._connected.set()
        log.info("%s: connected to %s:%d", self.client_id, self.host, self.port)
        if self._on_change:
            self._on_change(True)

    def _on_disconnect(self, _c: mqtt.Client, _u: Any, _f: Any, reason: Any, _p: Any) -> None:
        was = self._connected.is_set()
        self._connected.clear()
        if was and not self._closing:
            log.warning("%s: lost the broker (%s); reconnecting", self.client_id, reason)
        if was and self._on_change:
            self._on_change(False)

    def _on_connect_fail(self, _c: mqtt.Client, _u: Any) -> None:
        if not self._warned_unreachable:
            log.warning(
                "%s: cannot reach the MQTT broker at %s:%d; retrying every %.0f s",
                self.client_id, self.host, self.port, RECONNECT_MAX,
            )  # fmt: skip
            self._warned_unreachable = True

    def _on_message(self, _c: mqtt.Client, _u: Any, msg: mqtt.MQTTMessage) -> None:
        kind = self._kind_of(msg.topic)
        if kind is None:
            return
        if msg.retain and kind in self._fresh_only:
            self.ignored_retained += 1
            log.warning("%s: ignored a retained %s on %s", self.client_id, kind, msg.topic)
            return
        budget = self._budgets.get(kind)
        if budget is not None and not budget.take():
            if self._over_budget is not None:
                self._over_budget(kind, bytes(msg.payload))
            return
        try:
            data = decode(kind, msg.payload)
            self._handler(kind, msg.topic, data)
        except PayloadError as exc:
            self.dropped += 1
            log.warning("%s: dropped a message on %s: %s", self.client_id, msg.topic, exc)
        except Exception:  # a handler bug must not kill paho's network thread
            self.dropped += 1
            log.exception("%s: failed to handle a message on %s", self.client_id, msg.topic)

    def _kind_of(self, topic: str) -> str | None:
        for topic_filter, kind in self._subscriptions.items():
            if mqtt.topic_matches_sub(topic_filter, topic):
                return kind
        return None


def _no_delay(_c: mqtt.Client, _u: Any, sock: Any) -> None:
    """Send small messages at once: with Nagle's algorithm a command's round trip gains ~40 ms
    (paho does not set TCP_NODELAY; the broker needs ``set_tcp_nodelay true`` too)."""
    try:
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
    except (OSError, AttributeError):  # not a TCP socket (e.g. websockets): nothing to tune
        pass
