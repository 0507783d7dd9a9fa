"""Where the project's data folders are: inside the installed package, else the repository.

A wheel (``pip install .``) ships ``robots/``, ``scenes/`` and ``static/`` as
``studio/_data/`` (setup.py copies them at build time). An editable install or a
source checkout has no ``_data``: the folders sit beside the package, at the
repository root.
"""

from __future__ import annotations

import re
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
INSTALLED_DATA = PACKAGE_DIR / "_data"
#: The folder holding robots/, scenes/ and static/.
ROOT = INSTALLED_DATA if (INSTALLED_DATA / "scenes").is_dir() else PACKAGE_DIR.parent
ROBOTS_DIR = ROOT / "robots"
SCENES_DIR = ROOT / "scenes"
STATIC_DIR = ROOT / "static"


def shipped_scene_file(name: str) -> Path | None:
    """The shipped scene file a bare name means (``kitchen`` -> ``scenes/kitchen.json``);
    None for anything else: a name is never a path (``../../x`` names no file)."""
    if not re.fullmatch(r"[A-Za-z0-9_][A-Za-z0-9_.-]*", name):
        return None
    path = (SCENES_DIR / f"{name}.json").resolve()
    return path if path.parent == SCENES_DIR.resolve() and path.is_file() else None


def shipped_scenes() -> list[str]:
    """The names of the scenes that come with the studio (``kitchen``, ``workbench``, ...)."""
    return sorted(p.stem for p in SCENES_DIR.glob("*.json"))
