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


ERD_SUBDIR = Path("cmeel.prefix") / "share" / "example-robot-data"


def _installed_locations() -> list[Path]:
    """Where pip put example-robot-data's files, read from the distribution's own record.

    The package installs its robots under ``cmeel.prefix/share/`` beside (or, as data,
    outside) site-packages, so neither ``import`` nor ``site.getsitepackages()`` finds them
    in every environment: a venv that reaches another one's packages through a ``.pth``
    sees the distribution on ``sys.path`` but not in its own site folders. The record
    says where the files are wherever the distribution was found.
    """
    import importlib.metadata as md

    try:
        dist = md.distribution("example-robot-data")
    except md.PackageNotFoundError:
        return []
    marker = "robots/ur_description/urdf/ur10_robot.urdf"
    for f in dist.files or ():
        if str(f).replace("\\", "/").endswith(marker):
            path = Path(str(dist.locate_file(f))).resolve()
            return [path.parents[3]]  # .../example-robot-data/robots/ur_description/urdf/x
    return []


@lru_cache(maxsize=1)
def example_robot_data_root() -> Path:
    """The folder that ``package://example-robot-data/`` stands for.

    example-robot-data installs under ``cmeel.prefix/`` beside site-packages; the folder is
    found from the distribution's own record first, then the install paths. ``cmeel`` itself is a build backend and is not
    imported: its import makes a ``TemporaryDirectory`` it never cleans up, which printed
    a ResourceWarning at every ``studio serve``."""
    import site
    import sys
    import sysconfig

    candidates = _installed_locations()
    bases = [sysconfig.get_paths()["purelib"], *site.getsitepackages(), *sys.path]
    candidates += [Path(b) / ERD_SUBDIR for b in bases if b]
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
