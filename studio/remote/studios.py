"""The studios a robot has seen on its cell: who may command it, and whose motion to stop.

A studio announces itself ``ONLINE`` (retained) on ``teachin/v1/CELL/studio/ID/connection``
and leaves its last will there. The robot runs commands only from a studio it has seen
(issue 22: on a broker without an ACL anyone could command it), and a studio gone (its last
will, or ``OFFLINE``) gets :data:`STUDIO_GRACE` to come back before its motion is stopped
(the dead-man's switch) and its commands are refused.
"""

from __future__ import annotations

import time
from typing import Any

STUDIO_GRACE = 3.0  # seconds a vanished studio has to come back before its motion is stopped


class Studios:
    """Studio sessions seen ONLINE, and when each that went away must be given up on."""

    def __init__(self) -> None:
        self._present: set[str] = set()
        self._gone: dict[str, float] = {}  # studio session -> when to stop its motions

    def __contains__(self, session: object) -> bool:
        return session in self._present

    def heard(self, data: dict[str, Any]) -> None:
        """A presence message (the robot's own and other robots' are not studios)."""
        if data.get("role") != "studio":
            return
        if data["state"] == "ONLINE":
            self._present.add(data["session"])
            self._gone.pop(data["session"], None)
        else:
            self._gone[data["session"]] = time.monotonic() + STUDIO_GRACE

    def given_up(self, connected: bool) -> list[str]:
        """The studios that stayed away past their grace (now no longer present).

        Mosquitto also fires every last will when it shuts down, so a broker restart
        looks like a dead studio; the grace runs only while the robot is ``connected``,
        giving the studio time to reconnect and announce itself again."""
        now, out = time.monotonic(), []
        for studio, deadline in list(self._gone.items()):
            if not connected:
                self._gone[studio] = now + STUDIO_GRACE
            elif now > deadline:
                del self._gone[studio]
                self._present.discard(studio)
                out.append(studio)
        return out
