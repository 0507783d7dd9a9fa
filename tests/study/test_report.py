"""``studio report``: a study's measures from its recordings, checked against what was done.

Ten sessions (five participants, two conditions) are recorded through the real
studio app; the driver counts what the person did and what the session asked
on its own, and the report read from the files alone must find the same numbers.
"""

from __future__ import annotations

import csv
import subprocess
import sys

import pytest
from recorded import SCRIPTS, RecordedStudio

from studio.formats.recording import read_recording
from studio.study.metrics import session_metrics, summarise

PLAN = [
    ("P01", "speech", "typed_only"),
    ("P01", "multimodal", "point_and_say"),
    ("P02", "speech", "rejection_first"),
    ("P02", "multimodal", "guided_pregrasp"),
    ("P03", "speech", "nonsense_then_typed"),
    ("P03", "multimodal", "point_and_say"),
    ("P04", "speech", "typed_only"),
    ("P04", "multimodal", "guided_pregrasp"),
    ("P05", "speech", "rejection_first"),
    ("P05", "multimodal", "point_and_say"),
]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    from studio.scene import load_scene
    from studio.ur10.model import load_yourdfpy

    folder = tmp_path_factory.mktemp("study")
    scene, urdf = load_scene(), load_yourdfpy()
    done = []
    for participant, condition, script in PLAN:
        r = RecordedStudio(scene, folder, urdf, participant, condition)
        SCRIPTS[script](r)
        outcome = r.session.execution_outcome
        path = r.close()
        done.append((path, r, outcome))
    return folder, done


def test_the_numbers_per_session_match_what_was_done(study):
    _, done = study
    assert len(done) >= 10
    for (participant, condition, _), (path, r, outcome) in zip(PLAN, done, strict=True):
        m = session_metrics(read_recording(path))
        d = r.did
        where = f"{path.name} ({m.participant}, {m.condition})"
        assert (m.participant, m.condition) == (participant, condition)
        assert m.typed == d["typed"], where
        assert m.pointing == d["pointing"], where
        assert m.guiding == d["guiding"], where
        assert m.buttons == d["buttons"], where
        assert m.turns == d["turns"], where
        assert m.rejections == d["rejections"], where
        assert m.confirm_questions == d["confirm_questions"], where
        assert m.errors.get("not_understood", 0) == d["errors_not_understood"], where
        assert m.teach_time_s == pytest.approx(r.execute_t - r.first_input_t, abs=1e-3), where
        assert m.success == (outcome["status"] == "success") and m.success, where
        assert m.execution_s == pytest.approx(outcome["sim_seconds"], abs=1e-3), where
        assert m.complete and m.corrections == 0


def test_summaries_per_participant_and_condition(study):
    folder, done = study
    from studio.study.report import read_folder

    sessions, problems = read_folder(folder)
    assert not problems and len(sessions) == len(PLAN)
    by_condition = {g.name: g for g in summarise(sessions, "condition")}
    assert set(by_condition) == {"speech", "multimodal"}
    assert by_condition["speech"].sessions == 5 and by_condition["speech"].success_rate == 1.0
    assert by_condition["speech"].means["pointing"] == 0
    assert by_condition["multimodal"].means["pointing"] == pytest.approx(3 / 5)
    by_participant = {g.name: g for g in summarise(sessions, "participant")}
    assert set(by_participant) == {"P01", "P02", "P03", "P04", "P05"}
    assert all(g.sessions == 2 for g in by_participant.values())


def test_studio_report_writes_the_csv_and_a_self_contained_page(study, tmp_path):
    folder, done = study
    (folder / "notes.jsonl").write_text('{"say": "not a recording"}\n')
    out, table = tmp_path / "report.html", tmp_path / "metrics.csv"
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "studio.cli",
            "report",
            str(folder),
            "-o",
            str(out),
            "--csv",
            str(table),
        ],
        capture_output=True,
        text=True,
        timeout=240,
    )
    assert proc.returncode == 0, proc.stderr
    assert "notes.jsonl: skipped" in proc.stderr  # a stray file is named, not fatal
    rows = list(csv.DictReader(table.open()))
    assert len(rows) == len(PLAN)
    by_file = {row["file"]: row for row in rows}
    for path, r, _ in done:
        row = by_file[path.name]
        assert int(row["typed"]) == r.did["typed"] and int(row["buttons"]) == r.did["buttons"]
    page = out.read_text()
    assert page.count("<svg") >= 3  # distributions, modalities, timelines: inline, no files
    assert "src=" not in page and "<link" not in page
    for label in ("P01", "P05", "speech", "multimodal", "Time to teach"):
        assert label in page


def test_an_empty_folder_is_an_error(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "studio.cli", "report", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2 and "no teachin-recording/1 files" in proc.stderr
