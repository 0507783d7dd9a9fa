"""Every file in examples/ runs and prints what its header says it shows.

The scripts (``.jsonl``) and the Python example run in-process (``studio.cli.main`` and
``runpy``); the shell examples run as a newcomer would run them, in a subprocess with the
``studio`` command on the path. A file added to examples/ without a case here fails.
"""

from __future__ import annotations

import json
import os
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

from studio.cli import main
from studio.paths import ROOT

EXAMPLES = ROOT / "examples"
CHECKED = {
    "README.md",
    "01_pick.sh",
    "02_teach_by_script.jsonl",
    "03_python_session.py",
    "04_program.jsonl",
    "05_export_urscript.sh",
    "06_study_report.sh",
    "07_spoken.jsonl",
    "07_spoken",
}


def run_shell(name: str, out: Path) -> str:
    """The example through ``sh``, the venv's ``studio`` first on the path; its stdout."""
    env = {
        **os.environ,
        "PATH": f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}",
        "PYTHONPATH": os.pathsep.join(p for p in (str(ROOT), os.environ.get("PYTHONPATH")) if p),
        "OUT": str(out),
    }
    proc = subprocess.run(
        ["sh", str(EXAMPLES / name)], capture_output=True, text=True, env=env, cwd=out, timeout=280
    )
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    return proc.stdout


def run_script(name: str, capsys: pytest.CaptureFixture[str]) -> dict:
    assert main(["run", str(EXAMPLES / name), "--robot", "kinematic"]) == 0
    return json.loads(capsys.readouterr().out)


def test_every_example_is_run_here():
    assert {p.name for p in EXAMPLES.iterdir()} == CHECKED


def test_every_example_says_what_it_shows():
    for path in sorted(EXAMPLES.glob("*")):
        if path.suffix in (".sh", ".py"):
            head = path.read_text(encoding="utf-8").splitlines()[:3]
            assert any(path.name[:2] in line for line in head), path
    readme = (EXAMPLES / "README.md").read_text(encoding="utf-8")
    for name in CHECKED - {"README.md", "07_spoken"}:  # the folder is the script's audio
        assert f"`{name}`" in readme and f"examples/{name}" in readme, name


def test_01_pick_puts_the_cube_in_the_box(tmp_path):
    (line,) = run_shell("01_pick.sh", tmp_path).splitlines()
    outcome = json.loads(line)
    assert (outcome["status"], outcome["placed_in"]) == ("success", "box")


def test_02_the_script_teaches_and_runs_the_paper_task(capsys):
    result = run_script("02_teach_by_script.jsonl", capsys)
    assert result["state"] == "Done" and result["confirmations"] == 2
    assert result["execution"]["status"] == "success"
    assert result["params"]["object"] == "red_cube" and result["params"]["destination"] == "box"


def test_03_the_python_session_prints_the_dialogue_and_success(capsys):
    runpy.run_path(str(EXAMPLES / "03_python_session.py"), run_name="__main__")
    lines = capsys.readouterr().out.splitlines()
    assert "robot: Do you mean the red cube?" in lines
    assert "robot: Done: the red cube is in the box." in lines
    assert lines[-1] == "success"


def test_04_the_program_moves_two_cubes(capsys):
    result = run_script("04_program.jsonl", capsys)
    steps = [
        (s["parameters"]["object"]["value"], s["parameters"]["destination"]["value"])
        for s in result["program"]["steps"]
    ]
    assert steps == [("red_cube", "box"), ("blue_cube", "tray")]
    assert result["transcript"][-1]["text"] == "The program is done: 2 steps carried out."


def test_05_the_export_is_dry_run_and_says_the_force_it_sends(tmp_path):
    out = run_shell("05_export_urscript.sh", tmp_path).splitlines()
    dry_run = json.loads(next(line for line in out if line.startswith("{")))
    assert (dry_run["status"], dry_run["placed_in"]) == ("success", "box")
    assert any(line.strip().startswith("rq_set_force(0)  # sends 20 N") for line in out)
    assert (tmp_path / "task.script").read_text().startswith("# Teach-in Studio")


def test_06_the_report_covers_the_six_recordings(tmp_path):
    out = run_shell("06_study_report.sh", tmp_path).splitlines()
    assert out[0].endswith("report.html (6 sessions)")
    assert out[-1].split(",")[:3] == ["file", "participant", "condition"]
    assert "<svg" in (tmp_path / "report.html").read_text()


@pytest.mark.speech
def test_07_the_spoken_session_teaches_and_runs_as_the_typed_one(capsys):
    """The paper's session from the committed WAVs (tools/make_spoken_example.py made them):
    the click on "this" is the blue cube, the spoken correction the red cube, then "go"."""
    result = run_script("07_spoken.jsonl", capsys)
    assert result["state"] == "Done" and result["execution"]["status"] == "success"
    assert result["params"]["object"] == "red_cube" and result["params"]["destination"] == "box"
    spoken = [t for t in result["transcript"] if t.get("spoken")]
    assert [t["text"] for t in spoken] == [
        "robot could you pick this and place it inside the box",
        "no the red cube",
        "go",
    ]
    assert "Do you mean the blue cube?" in [t["text"] for t in result["transcript"]]
