"""The three ur-rtde interfaces the studio uses, as protocols, and how the real ones connect.

Only :func:`connect_ur_rtde` imports ur-rtde; tests stand in for the controller at exactly
these protocols (``tests/ur_rtde_standin.py``).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Protocol, overload


class RtdeControl(Protocol):
    """What the studio uses of ``rtde_control.RTDEControlInterface``."""

    @overload
    def moveJ(
        self, q: list[float], speed: float, acceleration: float, asynchronous: bool
    ) -> bool: ...
    @overload
    def moveJ(self, q: list[list[float]], asynchronous: bool) -> bool:
        """A path: each entry six joints, then speed, acceleration and blend radius (m)."""
        ...

    def moveL(
        self, pose: list[float], speed: float, acceleration: float, asynchronous: bool
    ) -> bool: ...
    def stopJ(self, a: float, asynchronous: bool) -> None: ...
    def stopL(self, a: float, asynchronous: bool) -> None: ...
    def isPoseWithinSafetyLimits(self, pose: list[float]) -> bool: ...
    def isJointsWithinSafetyLimits(self, q: list[float]) -> bool: ...
    def getAsyncOperationProgress(self) -> int: ...
    def setTcp(self, tcp_offset: list[float]) -> bool: ...
    def setPayload(self, mass: float, cog: list[float]) -> bool: ...
    def isConnected(self) -> bool: ...
    def reconnect(self) -> bool: ...
    def disconnect(self) -> None: ...


class RtdeReceive(Protocol):
    """What the studio uses of ``rtde_receive.RTDEReceiveInterface``."""

    def getActualQ(self) -> list[float]: ...
    def getActualTCPForce(self) -> list[float]: ...
    def isProtectiveStopped(self) -> bool: ...
    def isConnected(self) -> bool: ...
    def reconnect(self) -> bool: ...
    def disconnect(self) -> None: ...


class RtdeIO(Protocol):
    """What the studio uses of ``rtde_io.RTDEIOInterface``."""

    def setToolDigitalOut(self, output_id: int, signal_level: bool) -> bool: ...
    def setStandardDigitalOut(self, output_id: int, signal_level: bool) -> bool: ...
    def reconnect(self) -> bool: ...
    def disconnect(self) -> None: ...


@dataclass(frozen=True)
class RtdeInterfaces:
    """One controller's three RTDE interfaces."""

    control: RtdeControl
    receive: RtdeReceive
    io: RtdeIO


Connect = Callable[[str], RtdeInterfaces]


def connect_ur_rtde(host: str) -> RtdeInterfaces:
    """The real ur-rtde interfaces to the controller at ``host`` (RuntimeError if unreachable).

    :func:`studio.rtde.probe.probe_controller` asks first, with a deadline: ur-rtde's
    constructors would wait forever on a peer that accepts and never answers."""
    import rtde_control
    import rtde_io
    import rtde_receive

    from studio.rtde.probe import probe_controller

    probe_controller(host)
    with _native_stderr_muted():  # ur-rtde also prints its connection errors itself
        return RtdeInterfaces(
            rtde_control.RTDEControlInterface(host),
            rtde_receive.RTDEReceiveInterface(host),
            rtde_io.RTDEIOInterface(host),
        )


@contextmanager
def _native_stderr_muted() -> Iterator[None]:
    """File descriptor 2 to /dev/null meanwhile: the RuntimeError says the same in one line."""
    saved, null = os.dup(2), os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 2)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)
