"""The compiled kernels made ready before they are needed, and said so when that is slow.

numba compiles the IK, the collision check and the roadmap's route search at their
first call and caches them on disk (``cache=True``): later processes load them in a
second or two. After a fresh install (or a change to a kernel, or with a new
``NUMBA_CACHE_DIR``) that first call compiles for about 30 s, which used to pass in
silence. :func:`prepare` finds whether any kernel's cache is cold and, only then, says
one line on stderr with its progress while it compiles every kernel on a small real
workload, so the command's own first motion finds them ready.
"""

from __future__ import annotations

import importlib
import sys
import threading
import time
from collections.abc import Callable
from typing import Any, TextIO

import numpy as np

#: the modules whose ``cache=True`` dispatchers are compiled on first use
KERNEL_MODULES = (
    "studio.ur10.ik_kernel",
    "studio.motion.collision_kernel",
    "studio.motion.route_kernel",
)
NOTICE = "preparing the collision model, once: about 30 s"
#: one preparation at a time (``studio serve`` prepares in a thread while the page loads)
_LOCK = threading.Lock()


def cold_kernels() -> list[str]:
    """The compiled functions whose on-disk cache holds nothing valid for this source.

    numba's index file is keyed by the source file's stamp; an index that is missing or
    stale loads as empty (numba's own ``_load_index``, a private API, hence the guard:
    when it cannot be read nothing is reported cold and nothing is said)."""
    cold = []
    for name in KERNEL_MODULES:
        module = importlib.import_module(name)
        for attr, obj in vars(module).items():
            cache = getattr(obj, "_cache", None)
            if cache is None or not hasattr(obj, "py_func"):
                continue
            try:
                cached = bool(cache._cache_file._load_index())
            except Exception:  # noqa: BLE001 (numba internals changed: stay silent)
                cached = True
            if not cached:
                cold.append(f"{name}.{attr}")
    return cold


def _ik() -> None:
    from studio.pose import Pose
    from studio.ur10.kinematics import UR10Kinematics
    from studio.ur10.model import HOME_JOINTS

    kin = UR10Kinematics(Pose((0.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.0)))
    kin.ik(Pose((0.5, 0.2, 0.3), (0.0, 1.0, 0.0, 0.0)), HOME_JOINTS)


def _collision() -> None:
    from studio.motion.collision import CollisionModel
    from studio.scene import load_scene
    from studio.ur10.kinematics import UR10Kinematics

    scene = load_scene("shelves")
    kin = UR10Kinematics(scene.robot_base)
    model = CollisionModel.of_cell(kin, scene, [(t, t.pose) for t in scene.twins])
    model.free(np.zeros((2, 6)))
    model.state_free(np.zeros(6))
    model.segment_free(np.zeros(6), np.full(6, 0.1))


def _routes() -> None:
    from studio.motion.route_kernel import shortest_route

    shortest_route(np.array([[np.inf, 1.0], [1.0, np.inf]]), 0, 1)


#: what each step compiles, in the order the first motion needs them
STEPS: tuple[tuple[str, Callable[[], Any]], ...] = (
    ("inverse kinematics", _ik),
    ("collision check", _collision),
    ("roadmap routes", _routes),
)


def prepare(out: TextIO | None = None) -> bool:
    """Compile the cold kernels now, saying so on ``out`` (stderr) in one line that grows
    with each step; a warm cache says nothing. True when something was compiled."""
    with _LOCK:
        if not cold_kernels():
            return False
        _compile(sys.stderr if out is None else out)
    return True


def _compile(stream: TextIO) -> None:
    start = time.monotonic()
    stream.write(f"{NOTICE} ...")
    stream.flush()
    for n, (what, step) in enumerate(STEPS, 1):
        step()
        stream.write(f" {what} {n}/{len(STEPS)}")
        stream.flush()
    stream.write(f" · ready in {time.monotonic() - start:.0f} s\n")
    stream.flush()
