"""The pybullet work cell: the world and the simulated robot (the UR-10's kinematics are
:mod:`studio.ur10`, shared with every back end).

pybullet's C code prints its build time on import (on stderr, and other
builds print on stdout); that would corrupt the JSON the CLI prints and clutter
every command's output, so it is imported here, once, with file descriptors 1
and 2 both silenced. Everything that uses pybullet imports it through this
package (``studio.sim.world``, ``studio.sim.robot``), so this runs first.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def native_output_silenced() -> Iterator[None]:
    """Silence what pybullet's C code prints (``argv[0]=``, importer warnings) on fds 1 and 2.

    C code writes through its own stdio buffers: they are flushed before fds come back.
    """
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
        ctypes.CDLL(None).fflush(None)
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


if "pybullet" not in sys.modules:
    with native_output_silenced():
        import pybullet  # noqa: F401
