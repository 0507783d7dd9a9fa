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


class OutsideError(ValueError):
    """A path named inside a file that leads outside what the studio may open; one line."""


def confined_scene(name_or_path: object, explicit: str | Path | None = None) -> Path:
    """The scene file a name found *inside* a file may mean: a shipped scene, or ``explicit``.

    Every scene reference read from a file (a recording's or script's header, a task
    or program file's ``scene.name``, a URScript ``# scene:`` line) goes through here,
    so ``../../../../etc/passwd`` or ``/dev/zero`` in a file opens nothing: a bare
    shipped name (``kitchen`` or ``kitchen.json``) or a path that resolves into the
    shipped scenes folder gives that shipped file; the same file as ``explicit`` (the
    one the person gave on the command line) gives ``explicit``; anything else is an
    :class:`OutsideError` saying to give the file with ``--scene``.
    """
    if not isinstance(name_or_path, str) or not name_or_path.strip() or len(name_or_path) > 4096:
        raise OutsideError(f"{str(name_or_path)[:80]!r} is not a scene name")
    if explicit is not None and _same_file(name_or_path, Path(explicit)):
        return Path(explicit)
    stem = name_or_path.removesuffix(".json")
    if stem in shipped_scenes():
        return SCENES_DIR / f"{stem}.json"
    candidate = _resolved(name_or_path)
    if candidate is not None and candidate.parent == SCENES_DIR.resolve() and candidate.is_file():
        return candidate
    raise OutsideError(
        f"no scene {name_or_path[:80]!r}: it is not a shipped scene's name "
        f"({', '.join(shipped_scenes())}); give the scene file with --scene"
    )


def _resolved(text: str) -> Path | None:
    try:
        return Path(text).resolve()
    except (OSError, RuntimeError, ValueError):  # a loop of links, a NUL byte
        return None


def _same_file(text: str, explicit: Path) -> bool:
    mine, theirs = _resolved(text), _resolved(str(explicit))
    return mine is not None and mine == theirs
