"""Waiting on a condition in tests: poll the truth (the server's, the robot's state) until it holds.

One helper for every test that waits on another thread or process: the browser tests
(through ``conftest_browser``), the MQTT tests and the robot's security tests.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


def wait_until(predicate: Callable[[], Any], timeout: float = 20.0, what: str = "condition") -> Any:
    """``predicate()``'s first truthy value, polled every 50 ms; AssertionError after ``timeout``."""
    deadline = time.monotonic() + timeout
    while not (value := predicate()):
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(0.05)
    return value
