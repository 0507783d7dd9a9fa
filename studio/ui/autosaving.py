"""Autosave of the taught task while the studio runs: written on change, retried on failure.

Nothing a person taught is lost: a write that fails leaves the teaching in memory and is
retried, and opening the studio writes nothing (a restart never empties the file).
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from studio.engine.session import Session

log = logging.getLogger(__name__)


class Autosave:
    """Write the taught task to ``path`` whenever what was taught changed (atomically, by the session).

    It starts from what the session holds when the studio opens (empty, or resumed
    from this very file), so opening the studio writes nothing: a restart never
    replaces a taught task with an empty session. A write that fails (folder gone,
    disk full) is reported once through ``report`` and retried every
    :attr:`RETRY_S` seconds; the studio goes on serving and the teaching stays in
    memory until a write succeeds.
    """

    RETRY_S = 2.0

    def __init__(
        self, path: Path, session: Session, report: Callable[[str], None] = log.warning
    ) -> None:
        self.path = Path(path)
        self.report = report
        self._last: str | None = self._key(session)
        #: why the last write failed (None: the file holds the session's teaching)
        self.failure: str | None = None
        self._retry_at = 0.0

    @staticmethod
    def _key(session: Session) -> str:
        return json.dumps(
            [
                session.docs.params_json(),
                session.docs.provenance_json(),
                len(session.completed_tasks),
            ],
            sort_keys=True,
            default=str,
        )

    @property
    def pending(self) -> bool:
        """A failed write waits to be retried."""
        return self.failure is not None

    def maybe_save(self, session: Session) -> bool:
        key = self._key(session)
        if key == self._last or time.monotonic() < self._retry_at:
            return False
        try:
            session.save_autosave(self.path)
        except OSError as exc:
            if self.failure is None:
                self.report(
                    f"cannot autosave to {self.path} ({exc.strerror or exc}); the taught task "
                    f"is kept in memory and saving is retried every {self.RETRY_S:g} s"
                )
            self.failure = str(exc)
            self._retry_at = time.monotonic() + self.RETRY_S
            return False
        if self.failure is not None:
            self.report(f"autosaving to {self.path} works again")
        self.failure = None
        self._last = key
        return True
