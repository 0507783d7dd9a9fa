"""``studio serve`` starts quietly: nothing on stderr but what the studio itself says.

It used to print ``ResourceWarning: Implicitly cleaning up <TemporaryDirectory
'/tmp/cmeel-…'>`` before its URL line: importing ``cmeel`` (example-robot-data's build
backend) makes a temporary folder at import and drops it. The studio finds the robot's
files without importing it.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

from studio.motion.kernels import NOTICE


def test_serve_prints_no_warning_before_its_url(tmp_path):
    env = {**os.environ, "TEACHIN_CACHE": str(tmp_path)}
    proc = subprocess.Popen(
        [sys.executable, "-m", "studio.cli", "serve", "--port", "0", "--no-record"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
    )  # fmt: skip
    try:
        line, deadline = "", time.monotonic() + 120
        while time.monotonic() < deadline and "Teach-in Studio" not in line:
            line = proc.stdout.readline()
            if not line:
                break
        assert "Teach-in Studio (workbench) at http://127.0.0.1:" in line
    finally:
        proc.terminate()
        _, err = proc.communicate(timeout=30)
    said = [ln for ln in err.splitlines() if ln.strip() and NOTICE not in ln]
    assert not [ln for ln in said if "Warning" in ln or "Traceback" in ln], err


def test_finding_the_robot_files_leaves_no_temporary_folder_behind():
    """The root cause, directly: the warning comes when the garbage collector meets
    cmeel's dropped TemporaryDirectory, whenever that is (at serve time, often mid-start)."""
    code = (
        "import gc, sys\n"
        "from studio.ur10.model import example_robot_data_root\n"
        "example_robot_data_root()\n"
        "gc.collect()\n"
        "print('cmeel' in sys.modules)\n"
    )
    proc = subprocess.run(
        [sys.executable, "-W", "default", "-c", code], capture_output=True, text=True, timeout=60
    )
    assert proc.returncode == 0, proc.stderr
    assert "ResourceWarning" not in proc.stderr, proc.stderr
    assert proc.stdout.strip() == "False"
