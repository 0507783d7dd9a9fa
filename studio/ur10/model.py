"""The robot's URDF, with its mesh paths resolved for whoever loads it.

``robots/ur10_teachin.urdf`` references the UR-10 meshes as
``package://example-robot-data/...``. yourdfpy resolves that by itself, but
pybullet does not find the meshes once the URDF lives elsewhere (FIELD_NOTES), so
we write a copy whose mesh paths are absolute, computed at run time from the
installed example-robot-data package, never from one machine's path.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from functools import lru_cache
from pathlib import Path

from studio.paths import ROBOTS_DIR

URDF_PATH = ROBOTS_DIR / "ur10_teachin.urdf"
PACKAGE_PREFIX = "package://example-robot-data/"
ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
FINGER_JOINTS = ("finger_left_joint", "finger_right_joint")
TCP_LINK = "tcp"
#: tool0 -> TCP: 12 cm along the flange's z axis (see the URDF's tcp_joint).
TCP_OFFSET = 0.12
FINGER_MAX = 0.055
#: The pose the arm starts in (P_1 of the task model): elbow up, gripper down, over the table.
HOME_JOINTS = (0.0, -1.9, 1.9, -1.571, -1.571, 0.0)


class RobotModelError(RuntimeError):
    """The robot's files cannot be found (example-robot-data missing or broken)."""


@lru_cache(maxsize=1)
def example_robot_data_root() -> Path:
    """The folder that ``package://example-robot-data/`` stands for.

    example-robot-data installs under ``cmeel.prefix/`` in site-packages; the folder is
    found from the install paths alone. ``cmeel`` itself is a build backend and is not
    imported: its import makes a ``TemporaryDirectory`` it never cleans up, which printed
    a ResourceWarning at every ``studio serve``."""
    import sysconfig

    candidates = [
        Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data"
    ]
    for base in map(Path, __import__("site").getsitepackages()):
        candidates.append(base / "cmeel.prefix" / "share" / "example-robot-data")
    for c in candidates:
        if (c / "robots" / "ur_description").is_dir():
            return c
    raise RobotModelError(
        "example-robot-data is not installed (pip install example-robot-data): the UR-10 meshes come from it"
    )


@lru_cache(maxsize=1)
def resolved_urdf() -> Path:
    """A copy of the robot URDF with absolute mesh paths, for pybullet."""
    text = URDF_PATH.read_text(encoding="utf-8")
    root = example_robot_data_root()
    resolved = text.replace(PACKAGE_PREFIX, f"{root.as_posix()}/")
    digest = hashlib.sha1(resolved.encode()).hexdigest()[:12]
    out_dir = Path(os.environ.get("TEACHIN_CACHE", Path(tempfile.gettempdir()) / "teachin-studio"))
    out_dir.mkdir(parents=True, exist_ok=True)
    out = out_dir / f"ur10_teachin.{digest}.urdf"
    if not out.exists():
        tmp = out.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(resolved, encoding="utf-8")
        os.replace(tmp, out)
    return out


def mesh_filename_handler(fname: str) -> str:
    """For yourdfpy: ``package://example-robot-data/...`` -> the installed file."""
    if fname.startswith(PACKAGE_PREFIX):
        return str(example_robot_data_root() / fname[len(PACKAGE_PREFIX) :])
    return fname


def load_yourdfpy(load_meshes: bool = True):
    """The robot as a ``yourdfpy.URDF`` (for viser), meshes from example-robot-data."""
    import yourdfpy

    return yourdfpy.URDF.load(
        str(URDF_PATH),
        filename_handler=mesh_filename_handler,
        load_meshes=load_meshes,
        load_collision_meshes=False,
        build_collision_scene_graph=False,
    )
