"""Rate budgets for what arrives at the robot: no command rate may starve its state stream.

A flood of valid commands (about 9,000 a second) kept the robot's threads busy
decoding, validating and answering them, and its state stream fell silent for
seconds, so every studio marked the robot offline. Commands now spend from a
:class:`RateLimit` checked before anything costly is done with them; what is
over budget is refused (a result saying why, itself budgeted) or, beyond that,
dropped and counted. The state stream is published every tick, before any
queued command is looked at, so it keeps its own rate whatever arrives.
"""

from __future__ import annotations

import threading
import time

#: commands a second the robot accepts, bursts to twice this: a studio guiding the arm sends
#: 20; each move costs the robot milliseconds to plan, and 100 a second already starved the
#: state stream for 1.9 s in a flood (measured)
COMMANDS_PER_S = 30.0
#: refusals ("too many commands") a second it answers; beyond that it drops silently
REFUSALS_PER_S = 20.0
#: queued arrivals handled per loop tick before the state goes out
DRAIN_PER_TICK = 8


class RateLimit:
    """A token bucket: ``rate`` a second on average, ``burst`` at once; thread-safe."""

    def __init__(self, rate: float, burst: float | None = None) -> None:
        self.rate, self.burst = float(rate), float(burst if burst is not None else 2 * rate)
        self._tokens, self._at = self.burst, time.monotonic()
        self._lock = threading.Lock()
        self.refused = 0  # how many were over budget since the last :meth:`take_refused`

    def take(self) -> bool:
        """Spend one token; False (and counted) when the budget is spent."""
        with self._lock:
            now = time.monotonic()
            self._tokens = min(self.burst, self._tokens + (now - self._at) * self.rate)
            self._at = now
            if self._tokens >= 1.0:
                self._tokens -= 1.0
                return True
            self.refused += 1
            return False

    def take_refused(self) -> int:
        """How many were refused since the last call (for one log line a second)."""
        with self._lock:
            n, self.refused = self.refused, 0
            return n
