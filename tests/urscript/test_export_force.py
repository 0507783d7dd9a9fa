"""The exported grip force: the comment on ``rq_set_force`` says the newtons it sends.

The taught F is mapped onto the Robotiq 2F-85's 20..235 N (its 0..255 setting); where the
2F-85 cannot give the taught force, the comment names the force it does send, the same
figure ``studio export`` warns about, so a reader of the program is never told 10 N when
20 N is what grips.
"""

from __future__ import annotations

import copy
import json
import re
from pathlib import Path

import pytest

from studio import __version__
from studio.cli.export import force_notes
from studio.formats.taskfile import task_from_json
from studio.kinematic import kinematic_cell
from studio.scene import load_scene
from studio.urscript.emit import ExportOptions, robotiq_newtons
from studio.urscript.export import export_urscript

PAPER_TASK = Path(__file__).parents[1] / "data" / "paper_task.json"


def force_line(newtons: float) -> str:
    doc = copy.deepcopy(json.loads(PAPER_TASK.read_text()))
    doc["parameters"]["force"] = {
        "value": newtons,
        "provenance": {"modality": "typed", "session_s": 1.0, "time": None},
    }
    text = export_urscript(
        task_from_json(doc),
        load_scene(),
        ExportOptions(),
        "t.json",
        __version__,
        "2026-01-01",
        ideal_cell=kinematic_cell,
    )
    (line,) = [ln.strip() for ln in text.splitlines() if ln.strip().startswith("rq_set_force(")]
    return line


@pytest.mark.parametrize("taught, sent", [(10.0, 20), (20.0, 20), (50.0, 50), (120.0, 120)])
def test_the_comment_says_the_force_that_is_sent(taught, sent):
    line = force_line(taught)
    setting = int(re.match(r"rq_set_force\((\d+)\)", line).group(1))
    assert f"# sends {sent} N" in line, line
    assert round(robotiq_newtons(setting)) == sent
    assert f"taught {taught:g} N" in line


def test_the_comment_and_the_export_warning_agree_below_the_range():
    line = force_line(10.0)
    (warning,) = force_notes(10.0, "robotiq")
    assert "grips with 20 N" in warning
    assert "sends 20 N, the 2F-85's least" in line
    assert "# 10 N" not in line
