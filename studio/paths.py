"""Where the project's data folders are: the repository root, found from this file.

The studio is installed editable (``pip install -e .``), so ``robots/``,
``scenes/`` and ``static/`` sit beside the package.
"""

from __future__ import annotations

from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ROBOTS_DIR = ROOT / "robots"
SCENES_DIR = ROOT / "scenes"
STATIC_DIR = ROOT / "static"
