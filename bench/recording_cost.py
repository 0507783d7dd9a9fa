"""What recording costs the studio, per event, and what a study's report costs.

1. Per input event, on the studio's input worker: the recorder's share (stamp,
   hand the line to the writer thread, note what changed) against the session
   handling the same event, over the inputs of the recordings in
   tests/data/recordings replayed many times on the kinematic arm. Also what a
   synchronous ``write + flush`` per line would cost the caller instead.
2. The writer thread's throughput (lines encoded, appended and flushed per second).
3. ``studio report`` over 100 recorded sessions: reading + metrics, and the HTML
   page with its plots.

Run by hand: ``python bench/recording_cost.py``. The last line gives the ratios.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path
from statistics import median

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from studio.engine.session import Session  # noqa: E402
from studio.formats.recording import Recorder, header, read_recording  # noqa: E402
from studio.kinematic import kinematic_cell  # noqa: E402
from studio.scene import load_scene  # noqa: E402
from studio.study.report import read_folder, report_html  # noqa: E402
from studio.ui.recorder import SessionRecorder  # noqa: E402

RECORDINGS = sorted((ROOT / "tests" / "data" / "recordings").glob("*.jsonl"))


def per_event(folder: Path, rounds: int = 20) -> dict[str, list[float]]:
    """Per input event (seconds): the session's handling, the recorder's queueing and
    observing, and what a synchronous write+flush of the line would cost instead."""
    scene = load_scene()
    apply_s: list[float] = []
    queue_s: list[float] = []
    observe_s: list[float] = []
    sync_s: list[float] = []
    sync_file = (folder / "sync.jsonl").open("a", encoding="utf-8")
    for r in range(rounds):
        for path in RECORDINGS:
            session = Session(scene, kinematic_cell(scene), ghost_cell=kinematic_cell)
            rec = SessionRecorder(
                session, Recorder(folder / f"r{r}", header(scene.name, "", None, "0", "kinematic"))
            )
            for ev in read_recording(path).events:
                while session.clock + 1e-9 < (ev.t or 0.0):
                    session.advance(min(1 / 60, (ev.t or 0.0) - session.clock))
                    rec.observe()
                t0 = time.perf_counter()
                stamped = ev.at(session.clock)
                rec.input(stamped)
                t1 = time.perf_counter()
                session.apply(stamped)
                t2 = time.perf_counter()
                rec.observe()
                t3 = time.perf_counter()
                queue_s.append(t1 - t0)
                observe_s.append(t3 - t2)
                apply_s.append(t2 - t1)
                t4 = time.perf_counter()
                sync_file.write(json.dumps(stamped.to_json()) + "\n")
                sync_file.flush()
                sync_s.append(time.perf_counter() - t4)
            rec.close()
            session.cell.close()
    sync_file.close()
    return {"apply": apply_s, "queue": queue_s, "observe": observe_s, "sync": sync_s}


def writer_throughput(folder: Path, n: int = 20_000) -> float:
    rec = Recorder(folder / "throughput", header("workbench", "", None, "0", "kinematic"))
    line = {"say": "robot, could you pick this and place it inside the box", "t": 1.0}
    t0 = time.perf_counter()
    for _ in range(n):
        rec.write(line)
    rec.flush(timeout=60)
    elapsed = time.perf_counter() - t0
    rec.close()
    return n / elapsed


def report_time(folder: Path, sessions: int = 100) -> tuple[float, float]:
    """Seconds to read 100 recordings into metrics, and to build the HTML page."""
    study = folder / "study"
    study.mkdir()
    for i in range(sessions):
        src = RECORDINGS[i % len(RECORDINGS)]
        lines = src.read_text().splitlines()
        head = json.loads(lines[0])
        head["recording"]["participant"] = f"P{i // 4:02d}"
        head["recording"]["condition"] = ("speech", "multimodal")[i % 2]
        (study / f"s{i:03d}.jsonl").write_text("\n".join([json.dumps(head), *lines[1:]]) + "\n")
    t0 = time.perf_counter()
    metrics, problems = read_folder(study)
    t1 = time.perf_counter()
    assert len(metrics) == sessions and not problems
    page = report_html(metrics, "bench")
    t2 = time.perf_counter()
    assert page.count("<svg") >= 3
    return t1 - t0, t2 - t1


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        t = per_event(folder)
        lines_per_s = writer_throughput(folder)
        read_s, html_s = report_time(folder)
    us = 1e6
    med = {k: median(v) for k, v in t.items()}
    record = [q + o for q, o in zip(t["queue"], t["observe"], strict=True)]
    p95 = sorted(record)[int(0.95 * len(record))]
    print(f"input events measured: {len(t['apply'])}")
    p95s = {k: sorted(v)[int(0.95 * len(v))] for k, v in t.items()}
    print(
        f"session handling an event: median {med['apply'] * us:.1f} µs, p95 {p95s['apply'] * us:.0f} µs"
    )
    print(
        f"recorder, queueing the line: median {med['queue'] * us:.1f} µs, p95 {p95s['queue'] * us:.0f} µs"
    )
    print(
        f"recorder, noting what changed: median {med['observe'] * us:.1f} µs, p95 {p95s['observe'] * us:.0f} µs"
    )
    print(f"recorder in all: median {median(record) * us:.1f} µs, p95 {p95 * us:.1f} µs")
    print(f"a synchronous write+flush instead of queueing: median {med['sync'] * us:.1f} µs")
    print(f"writer thread: {lines_per_s:,.0f} lines/s encoded, appended and flushed")
    print(f"report over 100 sessions: read+metrics {read_s:.2f} s, HTML with plots {html_s:.2f} s")
    print(
        f"ratios: recording/handling = {median(record) / med['apply']:.3f}, "
        f"queue/sync-write = {med['queue'] / med['sync']:.3f}, "
        f"report of 100 sessions = {read_s + html_s:.2f} s"
    )


if __name__ == "__main__":
    main()
