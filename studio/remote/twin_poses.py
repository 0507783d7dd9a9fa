"""The twins' poses and resting places the robot streams with its state and results."""

from __future__ import annotations

import logging
from collections.abc import Sequence
from typing import Any

from studio.remote.protocol import objects_body
from studio.robot import Cell

log = logging.getLogger("studio.remote")


class TwinPoses:
    """Measured at most once per robot time (they cost ~6 ms for nine twins; several
    results in one tick share them); ``fixed`` twins (the table, a bolted-down box)
    only once."""

    def __init__(self, robot: Cell, twins: Sequence[str], fixed: Sequence[str], cell: str) -> None:
        self.robot, self.cell = robot, cell
        self.moving = tuple(t for t in twins if t not in fixed)
        self._fixed_ids = tuple(t for t in twins if t in fixed)
        self._fixed: dict[str, Any] | None = None
        self._cache: tuple[float, dict[str, Any]] | None = None

    def body(self) -> dict[str, Any]:
        now = self.robot.state().time
        if self._cache is not None and self._cache[0] == now:
            return self._cache[1]
        if self._fixed is None:
            self._fixed = self._measure(self._fixed_ids)
        body = {**self._fixed, **self._measure(self.moving)}
        self._cache = (now, body)
        return body

    def _measure(self, twins: Sequence[str]) -> dict[str, Any]:
        poses, resting = {}, {}
        for twin in twins:
            try:
                poses[twin] = self.robot.world.pose_of(twin)
                resting[twin] = self.robot.world.resting_in(twin)
            except Exception:  # a twin the robot cannot see right now is left out
                log.debug("robot %s: no pose for %s", self.cell, twin, exc_info=True)
        return objects_body(poses, resting)
