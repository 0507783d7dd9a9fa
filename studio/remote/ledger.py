"""The robot's durable record of the command ids it ran, per cell, across restarts.

QoS 1 delivers a command at least once, and a broker or a studio may deliver it
again after the robot restarted. Duplicate detection that lives only in memory
ran such a command twice (with ``--ur``: a real arm moving again at start-up).
:class:`CommandLedger` appends each id to a JSON-lines file *before* the command
reaches the robot, then its result once there is one; a restarted robot reads
the file back and answers a known id from it, never running it again. An id
that started but has no result (the robot died mid-motion) is answered as
interrupted. The file keeps the last :data:`KEPT` ids (rewritten atomically when
it holds twice as many).
"""

from __future__ import annotations

import json
import logging
import os
from collections import OrderedDict
from pathlib import Path
from typing import IO

from studio import jsonio

log = logging.getLogger("studio.remote")

KEPT = 5000  # command ids remembered, in memory and in the file
#: the state folder's environment variable (default ``~/.local/state/teachin-studio``)
ENV_STATE = "TEACHIN_STATE"
#: what the ledger holds for an id that started and has no result yet
STARTED = b""


def default_ledger_path(cell: str) -> Path:
    """``$TEACHIN_STATE/robot-CELL.jsonl`` (the cell name is checked by the protocol first)."""
    folder = os.environ.get(ENV_STATE) or Path.home() / ".local" / "state" / "teachin-studio"
    return Path(folder) / f"robot-{cell}.jsonl"


class CommandLedger:
    """Command id -> the result payload as sent (or :data:`STARTED`), oldest first."""

    def __init__(self, path: Path | None, kept: int = KEPT) -> None:
        self.path, self.kept = path, kept
        self._ids: OrderedDict[str, bytes] = OrderedDict()
        self._lines = 0
        self._file: IO[str] | None = None
        if path is not None:
            self._load(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            self._file = path.open("a", encoding="utf-8")

    def get(self, wire_id: str) -> bytes | None:
        """The result sent for ``wire_id``, :data:`STARTED` if it never finished, else None."""
        return self._ids.get(wire_id)

    def started(self, wire_id: str) -> None:
        """Recorded (and flushed) before the command reaches the robot."""
        self._put(wire_id, STARTED)

    def finished(self, wire_id: str, payload: bytes) -> None:
        self._put(wire_id, payload)

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None

    def _put(self, wire_id: str, payload: bytes) -> None:
        self._ids[wire_id] = payload
        self._ids.move_to_end(wire_id)
        while len(self._ids) > self.kept:
            self._ids.popitem(last=False)
        if self._file is None:
            return
        line = {"id": wire_id, "result": payload.decode("utf-8", "replace") or None}
        try:
            self._file.write(json.dumps(line, separators=(",", ":")) + "\n")
            self._file.flush()
            self._lines += 1
            if self._lines > 2 * self.kept:
                self._compact()
        except OSError as exc:  # a full disk: duplicates still caught in memory
            log.error("command ledger %s: %s", self.path, exc)

    def _compact(self) -> None:
        assert self.path is not None and self._file is not None
        text = "".join(
            json.dumps({"id": k, "result": v.decode("utf-8", "replace") or None}) + "\n"
            for k, v in self._ids.items()
        )
        self._file.close()
        jsonio.write_atomic(self.path, text)
        self._file = self.path.open("a", encoding="utf-8")
        self._lines = len(self._ids)

    def _load(self, path: Path) -> None:
        """The ids of earlier runs; a torn or foreign line is skipped (the file is ours)."""
        try:
            text = jsonio.read_bounded(path, 64 * 1024 * 1024)
        except jsonio.InputFileError as exc:
            if path.exists():
                log.warning("command ledger: %s; starting a new one", exc)
            return
        for raw in text.splitlines():
            try:
                item = json.loads(raw)
                wire_id, result = item["id"], item.get("result")
            except (ValueError, KeyError, TypeError):
                continue
            if isinstance(wire_id, str) and (result is None or isinstance(result, str)):
                self._ids[wire_id] = (result or "").encode()
                self._ids.move_to_end(wire_id)
                self._lines += 1
        while len(self._ids) > self.kept:
            self._ids.popitem(last=False)
