"""Teach-in Studio: teach a UR-10 pick-and-place by pointing, talking, confirming and guiding.

``studio.Session`` is the one engine every front end drives (the browser studio,
``studio run`` scripts, tests); see ``studio/engine/session.py``.
"""

from __future__ import annotations

__version__ = "0.1.0"

__all__ = ["Session", "__version__"]


def __getattr__(name: str):  # lazy: importing the package must not start pybullet
    if name == "Session":
        from studio.engine.session import Session

        return Session
    raise AttributeError(name)
