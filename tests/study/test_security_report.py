"""Crafted recordings against ``studio report`` (issue 22, defects 4 and 5).

Each crafted file is put beside one good recording: the report must skip it with
one warning line naming it, write the page and the CSV from the good one, and
never print a traceback or hang. Labels reach the spreadsheet neutralised
(OWASP CSV injection) and the plots literally (no matplotlib math).
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from studio.formats.recording import FORMAT, MAX_RECORDING_BYTES, RecordingError, read_recording
from studio.study.metrics import session_metrics
from studio.study.report import read_folder, report_html, write_csv

ROOT = Path(__file__).resolve().parents[2]


def header(**changes) -> dict:
    info = {
        "format": FORMAT,
        "scene": {"name": "workbench", "content_hash": "sha256:" + "0" * 64, "path": None},
        "studio": "0",
        "robot": "kinematic",
        "participant": "P01",
        "condition": "speech",
        "started": "2026-12-22T10:00:00+00:00",
    }
    info.update(changes)
    return {"recording": info}


GOOD_LINES = [
    {"say": "pick up the red cube", "t": 0.5},
    {"observed": {"state": "Confirm", "executing": False, "candidate": "red_cube", "params": {}}, "t": 0.6},
    {"confirm": True, "t": 1.0},
    {"executed": {"status": "success", "sim_seconds": 3.0}, "t": 5.0},
]  # fmt: skip


def write(path: Path, first: dict, lines: list[dict]) -> Path:
    path.write_text("".join(json.dumps(x) + "\n" for x in [first, *lines]), encoding="utf-8")
    return path


CRAFTED = {
    "math_label": (header(participant="a$^$b"), GOOD_LINES),
    "int_label": (header(participant=7), GOOD_LINES),
    "dict_label": (header(condition={"x": 1}), GOOD_LINES),
    "list_label": (header(condition=["x"]), GOOD_LINES),
    "long_label": (header(participant="P" * 500), GOOD_LINES),
    "label_event_int": (header(), [{"label": {"participant": 3}, "t": 0.1}, *GOOD_LINES]),
    "executed_list": (header(), [{"executed": ["success"], "t": 1.0}]),
    "executed_status_dict": (header(), [{"executed": {"status": {}}, "t": 1.0}]),
    "sim_seconds_text": (header(), [{"executed": {"status": "x", "sim_seconds": "a"}, "t": 1.0}]),
    "params_list": (
        header(),
        [{"observed": {"state": "Request", "executing": False, "candidate": None, "params": []}}],
    ),
    "scene_text": (header(scene="x"), GOOD_LINES),
    "scene_markup": (header(scene={"name": "<b>x</b>", "content_hash": "x"}), GOOD_LINES),
}


@pytest.mark.parametrize("kind", sorted(CRAFTED))
def test_a_crafted_recording_is_refused_by_the_reader(tmp_path, kind):
    first, lines = CRAFTED[kind]
    if kind == "math_label":  # a participant may type that: it is read, and shown literally
        rec = read_recording(write(tmp_path / "r.jsonl", first, lines))
        html = report_html([session_metrics(rec)], "t")
        assert "a$^$b" in html or "a\\$^\\$b" in html
        return
    with pytest.raises(RecordingError, match="r.jsonl"):
        read_recording(write(tmp_path / "r.jsonl", first, lines))


def special_files(folder: Path) -> None:
    os.mkfifo(folder / "fifo.jsonl")
    (folder / "zero.jsonl").symlink_to("/dev/zero")
    big = folder / "big.jsonl"
    with big.open("w") as f:
        f.write(json.dumps(header()) + "\n")
        line = json.dumps({"robot": "x" * 1000, "t": 1.0}) + "\n"
        f.write(line * (MAX_RECORDING_BYTES // len(line) + 1))


def test_studio_report_skips_every_bad_file_with_one_line_and_still_writes(tmp_path):
    folder = tmp_path / "study"
    folder.mkdir()
    write(folder / "good.jsonl", header(participant='=HYPERLINK("http://x")'), GOOD_LINES)
    for kind, (first, lines) in CRAFTED.items():
        if kind != "math_label":
            write(folder / f"{kind}.jsonl", first, lines)
    write(folder / "math_label.jsonl", *CRAFTED["math_label"])
    special_files(folder)
    out, sheet = tmp_path / "report.html", tmp_path / "metrics.csv"
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "report", str(folder), "-o", str(out),
         "--csv", str(sheet)],
        capture_output=True, text=True, timeout=120, cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert "Traceback" not in proc.stderr
    warnings = [line for line in proc.stderr.splitlines() if "warning" in line]
    expected = [k for k in CRAFTED if k != "math_label"] + ["fifo", "zero", "big"]
    for kind in expected:
        assert sum(f"{kind}.jsonl" in line for line in warnings) == 1, (kind, proc.stderr)
    assert "2 sessions" in proc.stdout
    with sheet.open(newline="") as f:
        rows = list(csv.DictReader(f))
    participants = {r["participant"] for r in rows}
    assert participants == {'\'=HYPERLINK("http://x")', "a$^$b"}


@pytest.mark.parametrize("label", ["=1+1", "+1", "-1", "@SUM(A1)", "\tx", "\rx"])
def test_csv_cells_that_a_spreadsheet_would_run_are_neutralised(tmp_path, label):
    rec = read_recording(write(tmp_path / "r.jsonl", header(condition=label), GOOD_LINES))
    write_csv([session_metrics(rec)], tmp_path / "m.csv")
    with (tmp_path / "m.csv").open(newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert row["condition"] == "'" + label
    assert row["turns"] == "2"  # numbers stay numbers


def test_read_folder_reports_a_fifo_without_hanging(tmp_path):
    os.mkfifo(tmp_path / "x.jsonl")
    sessions, problems = read_folder(tmp_path)
    assert sessions == [] and len(problems) == 1 and "x.jsonl" in problems[0]
