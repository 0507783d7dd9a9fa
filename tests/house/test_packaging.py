"""The package metadata builds in the current setuptools form, with no deprecation warning.

setuptools >= 77 deprecates ``project.license`` as a TOML table (builds stop on
2027-02-18); the SPDX string ``license = "MIT"`` is the current form. The sdist is
built offline from a copy of the tracked files (``python -m build --sdist
--no-isolation``, the build tools from the test extras) and its whole output read.
"""

from __future__ import annotations

import subprocess
import sys
import tarfile
import tomllib
from pathlib import Path

from test_wheel import tracked_copy

REPO = Path(__file__).resolve().parents[2]


def test_the_license_is_an_spdx_string():
    project = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    assert project["license"] == "MIT"


def test_the_sdist_builds_without_a_deprecation_warning(tmp_path):
    src = tracked_copy(tmp_path / "src")
    proc = subprocess.run(
        [sys.executable, "-m", "build", "--sdist", "--no-isolation", "-o", str(tmp_path / "dist")],
        cwd=src,
        capture_output=True,
        text=True,
        timeout=240,
    )
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output
    assert "deprecat" not in output.lower(), output
    (sdist,) = (tmp_path / "dist").glob("*.tar.gz")
    with tarfile.open(sdist) as tar:
        (info,) = [
            m for m in tar.getmembers() if m.name.count("/") == 1 and m.name.endswith("/PKG-INFO")
        ]
        metadata = tar.extractfile(info).read().decode()
    assert "License-Expression: MIT" in metadata.splitlines()
