"""The pybullet work cell: world, UR-10 kinematics, simulated robot.

pybullet's C code prints its build time on import; that would corrupt the JSON
the CLI prints on stdout, so it is imported here with native output silenced.
"""

from __future__ import annotations

import ctypes
import os
import sys


def _import_pybullet_quietly() -> None:
    if "pybullet" in sys.modules:
        return
    sys.stdout.flush()
    saved = os.dup(1)
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        import pybullet  # noqa: F401

        ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(devnull)


_import_pybullet_quietly()
