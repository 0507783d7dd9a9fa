"""The ordered input queue: one worker thread feeds the session every browser's inputs in turn.

Inputs from several browsers (and the push-to-talk decoder) arrive in the order they
happened, each under the session's lock; one failing input is logged, never fatal.
"""

from __future__ import annotations

import logging
import queue
import threading
import traceback
from collections.abc import Callable

log = logging.getLogger(__name__)


class InputQueue:
    """Session inputs in arrival order, executed one at a time by a single worker thread."""

    def __init__(self, lock: threading.RLock, on_done: Callable[[], None] | None = None) -> None:
        self._lock = lock
        self._on_done = on_done
        self._queue: queue.Queue[Callable[[], object] | None] = queue.Queue()
        self._thread = threading.Thread(target=self._work, name="studio-inputs", daemon=True)
        self._thread.start()

    def put(self, action: Callable[[], object]) -> None:
        self._queue.put(action)

    def join(self) -> None:
        """Wait until every input queued so far has reached the session (tests, benches)."""
        self._queue.join()

    def close(self) -> None:
        self._queue.put(None)

    def _work(self) -> None:
        while (action := self._queue.get()) is not None:
            try:
                with self._lock:
                    action()
            except Exception:  # noqa: BLE001 - one bad input must not stop the studio
                log.error("input failed:\n%s", traceback.format_exc())
            finally:
                self._queue.task_done()
            if self._on_done is not None:
                self._on_done()
        self._queue.task_done()
