"""Imports cost what they must: the heavy libraries load where they are used, not at start-up.

Each check is a fresh interpreter (what is loaded is a property of the process), asked
which modules it has after the import or the command; no wall-clock time is asserted
(``python -X importtime`` figures are in docs/architecture.md and bench/).
"""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("toppra", "matplotlib", "viser", "pybullet", "numba", "ompl", "scipy", "websockets")


def loaded_after(code: str) -> set[str]:
    probe = f"{code}\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))"
    proc = subprocess.run(
        [sys.executable, "-c", probe], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return set(json.loads(proc.stdout.strip().splitlines()[-1]))


def roots(modules: set[str]) -> set[str]:
    return {m.split(".")[0] for m in modules}


def test_importing_the_engine_loads_no_heavy_library() -> None:
    loaded = roots(loaded_after("import studio.engine.session, studio.cli"))
    assert loaded.isdisjoint(HEAVY + ("jsonschema",)), loaded & set(HEAVY + ("jsonschema",))


def test_studio_parse_loads_none_of_the_heavy_libraries() -> None:
    code = (
        "import contextlib, io\n"
        "from studio.cli import main\n"
        "out = io.StringIO()\n"
        "with contextlib.redirect_stdout(out):\n"
        "    code = main(['parse', 'pick the red cube and put it in the box'])\n"
        "assert code in (0, None), code\n"
        "assert json.loads(out.getvalue())['params']['object'] == 'red_cube'\n"
    )
    loaded = roots(loaded_after("import json\n" + code))
    assert loaded.isdisjoint(HEAVY), loaded & set(HEAVY)


def test_timing_a_path_loads_toppra_only_then() -> None:
    code = (
        "import sys, numpy as np\n"
        "from studio.motion import timing\n"
        "assert 'toppra' not in sys.modules\n"
        "pts = np.array([[0.0] * 6, [0.5, 0, 0, 0, 0, 0], [0.5, 0.5, 0, 0, 0, 0]])\n"
        "rows = timing.timed_path(pts, 0.1, timing.velocity_limits(1), timing.acceleration_limits(1), 0.01)\n"
        "assert np.allclose(rows[-1], pts[-1])\n"
    )
    assert "toppra" in roots(loaded_after(code))
