"""The built wheel installs and works from any folder, without the repository.

From a copy of the tracked files (no build products, no editable install), build
the sdist and the wheel from it (``python -m build --no-isolation``: the build
tools come from the test extras, nothing is downloaded), install the wheel into a
fresh venv that sees this interpreter's packages (``--system-site-packages``,
``pip --no-index``), and run the installed ``studio`` from a folder outside the
clone, with no PYTHONPATH: it must use its own ``studio/_data``.
"""

from __future__ import annotations

import json
import os
import select
import shutil
import site
import subprocess
import sys
from pathlib import Path

import pytest

from studio.motion.kernels import NOTICE

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]


def run(argv: list[str], **kw) -> subprocess.CompletedProcess:
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=180, **kw)
    assert proc.returncode == 0, f"{argv}\n{proc.stdout}\n{proc.stderr}"
    return proc


def tracked_copy(dest: Path) -> Path:
    """The repository's tracked files, as they are in the work tree, copied to ``dest``."""
    if shutil.which("git") is None or not (REPO / ".git").exists():
        pytest.skip("needs a git checkout to know which files are tracked")
    names = run(["git", "-C", str(REPO), "ls-files", "-z"]).stdout.split("\0")
    for name in filter(None, names):
        src = REPO / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    return dest


def make_venv(path: Path) -> Path:
    """A venv with this interpreter's packages visible, even when this one is a venv itself."""
    run([sys.executable, "-m", "venv", "--system-site-packages", str(path)])
    python = path / "bin" / "python"
    if sys.prefix != sys.base_prefix:  # --system-site-packages reaches the base, not this venv
        purelib = run([str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"])
        lines = "".join(f"import site; site.addsitedir({d!r})\n" for d in site.getsitepackages())
        (Path(purelib.stdout.strip()) / "zz_parent_env.pth").write_text(lines)
    return python


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    for tool in ("build", "wheel", "setuptools"):
        pytest.importorskip(tool, reason=f"{tool} (a test extra) builds the wheel offline")
    tmp = tmp_path_factory.mktemp("wheel")
    src = tracked_copy(tmp / "src")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    run(
        [sys.executable, "-m", "build", "--no-isolation", "-o", str(tmp / "dist"), str(src)],
        env=env,
    )
    (wheel,) = (tmp / "dist").glob("*.whl")
    python = make_venv(tmp / "venv")
    run([str(python), "-m", "pip", "install", "-q", "--no-index", str(wheel)], env=env)
    outside = tmp / "elsewhere"
    outside.mkdir()
    return {
        "python": python,
        "studio": python.parent / "studio",
        "cwd": outside,
        "venv": tmp / "venv",
    }


def in_venv(installed: dict[str, Path], *argv: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["TEACHIN_CACHE"] = str(installed["cwd"] / "cache")
    return run([str(installed["studio"]), *argv], cwd=installed["cwd"], env=env)


def test_the_venv_runs_its_own_installed_copy(installed: dict[str, Path]) -> None:
    code = "import studio, studio.paths as p; print(studio.__file__); print(p.SCENES_DIR)"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    out = run([str(installed["python"]), "-c", code], cwd=installed["cwd"], env=env).stdout
    module, scenes = (Path(line) for line in out.splitlines())
    venv = installed["venv"].resolve()
    assert module.resolve().is_relative_to(venv), module
    assert scenes.resolve().is_relative_to(venv) and scenes.name == "scenes", scenes
    assert sorted(p.stem for p in scenes.glob("*.json")) == sorted(
        p.stem for p in (REPO / "scenes").glob("*.json")
    )


def test_pick(installed: dict[str, Path]) -> None:
    proc = in_venv(installed, "pick", "red_cube", "--to", "box")
    assert json.loads(proc.stdout)["status"] == "success"
    # nothing on stderr but, on a cold numba cache, the one line saying it prepares the kernels
    assert all(line.startswith(NOTICE) for line in proc.stderr.splitlines()), proc.stderr


def test_parse_a_shipped_scene_by_name(installed: dict[str, Path]) -> None:
    proc = in_venv(installed, "parse", "pick the red cube", "--scene", "kitchen")
    assert json.loads(proc.stdout)["intent"] == "teach"
    proc = in_venv(installed, "parse", "put the apple in the basket", "--scene", "kitchen")
    assert json.loads(proc.stdout)["params"]["object"] == "apple"


def test_serve_starts_and_prints_its_url(installed: dict[str, Path]) -> None:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["TEACHIN_CACHE"] = str(installed["cwd"] / "cache")
    proc = subprocess.Popen(
        [str(installed["studio"]), "serve", "--port", "0"],
        cwd=installed["cwd"],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        ready, _, _ = select.select([proc.stdout], [], [], 60)
        assert ready, "studio serve printed nothing in 60 s"
        first = proc.stdout.readline()  # type: ignore[union-attr]
        if not first:  # it ended: say why
            proc.wait(timeout=10)
            pytest.fail(f"studio serve exited {proc.returncode}: {proc.stderr.read()[-2000:]}")  # type: ignore[union-attr]
        assert first.startswith("Teach-in Studio (workbench) at http://127.0.0.1:"), first
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
