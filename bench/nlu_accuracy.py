"""Accuracy and speed of the offline language understanding on the NLU development set.

Reads every ``tests/data/nlu/*.jsonl`` (one split per file: ``dev``, ``heldout``, ...),
each line ``{"text", "scene", "expect": {"intent", "params": {object, destination,
release, force}, "deixis": {object, destination}}}``, parses them as ``studio parse
--batch`` does, and prints per split and scene: intent accuracy, slot F1 (over the
params and deixis flags that are set) and exact-frame accuracy. Then latency of one
``understand()``, and last the ratios: batch parsing (each scene loaded once) against
re-loading the scene for every line, both measured here in the same run.

    python bench/nlu_accuracy.py [--errors] [--file PATH.jsonl ...]

``--file`` scores only the given files (any path); the expected frame may be under
``"expect"`` or ``"expected"`` (the blind set, written by a second person, uses the latter).
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any

from studio.cli.parse import parse_batch, program_frame, twin_of
from studio.dialogue.language import LanguageModel
from studio.scene import load_scene

DATA = Path(__file__).resolve().parents[1] / "tests" / "data" / "nlu"
PARAMS = ("object", "destination", "release", "force")
DEIXIS = ("object", "destination")


def load_file(path: Path) -> list[dict[str, Any]]:
    """The rows of one set, each tagged with its split (the file's stem) and its expected
    frame under ``"expect"`` whichever of the two spellings the file used."""
    rows = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if line.strip():
            row = json.loads(line)
            row["expect"] = row.get("expect", row.get("expected"))
            rows.append({**row, "split": path.stem})
    return rows


def load(data_dir: Path = DATA, files: list[Path] | None = None) -> list[dict[str, Any]]:
    """Every set in ``data_dir``, or only ``files`` when given."""
    paths = files if files else sorted(data_dir.glob("*.jsonl"))
    return [row for path in paths for row in load_file(path)]


def slots(f: dict[str, Any]) -> set[tuple[str, Any]]:
    """The set slots of a frame, as (name, value) pairs; what slot F1 counts."""
    out = {(k, _param(f, k)) for k in PARAMS if f["params"].get(k) is not None}
    out |= {("deixis_" + k, True) for k in DEIXIS if f["deixis"].get(k)}
    return out


def exact(expected: dict[str, Any], got: dict[str, Any]) -> bool:
    """Intent, params and deixis flags equal; a ``part`` and a ``program`` (the moves' object,
    destination and part) only where the expected frame names them (null: a single task)."""
    return (
        expected["intent"] == got["intent"]
        and all(expected["params"].get(k) == _param(got, k) for k in PARAMS)
        and all(bool(expected["deixis"].get(k)) == bool(got["deixis"].get(k)) for k in DEIXIS)
        and (
            "part" not in expected["params"] or expected["params"]["part"] == got["params"]["part"]
        )
        and ("program" not in expected or _moves(expected["program"]) == _moves(got.get("program")))
    )


def _param(frame: dict[str, Any], key: str) -> Any:
    """A frame's param as these sets write it: a place beside a landmark by its surface."""
    value = frame["params"].get(key)
    return twin_of(value) if key == "destination" else value


def _moves(program: list[dict[str, Any]] | None) -> list[tuple[Any, ...]] | None:
    if program is None:
        return None
    return [(m.get("object"), twin_of(m.get("destination")), m.get("part")) for m in program]


def score(
    rows: list[dict[str, Any]], frames: list[dict[str, Any]]
) -> dict[tuple[str, str], dict[str, float]]:
    groups: dict[tuple[str, str], list[tuple[dict, dict]]] = defaultdict(list)
    for row, got in zip(rows, frames, strict=True):
        scene = Path(row["scene"]).stem
        for key in ((row["split"], scene), (row["split"], "all"), ("all", "all")):
            groups[key].append((row["expect"], got))
    table = {}
    for key, pairs in groups.items():
        tp = fp = fn = 0
        for e, g in pairs:
            es, gs = slots(e), slots(g)
            tp, fp, fn = tp + len(es & gs), fp + len(gs - es), fn + len(es - gs)
        table[key] = {
            "n": len(pairs),
            "intent": sum(e["intent"] == g["intent"] for e, g in pairs) / len(pairs),
            "slot_f1": 2 * tp / (2 * tp + fp + fn) if tp + fp + fn else 1.0,
            "exact": sum(exact(e, g) for e, g in pairs) / len(pairs),
        }
    return table


def latency(rows: list[dict[str, Any]]) -> tuple[float, float, float]:
    """p50 and p95 of one understand_moves() in milliseconds (models built beforehand), and the
    p95 over lines of each line's best of the three runs: on a machine shared with other work,
    the all-calls p95 mostly measures the scheduler; the best of three is the parser's cost."""
    models = {s: LanguageModel(load_scene(s)) for s in {r["scene"] for r in rows}}
    times = []
    best = [math.inf] * len(rows)
    for _ in range(3):
        for k, r in enumerate(rows):
            t0 = time.perf_counter()
            models[r["scene"]].understand_moves(r["text"])  # what a session turn reads
            times.append((time.perf_counter() - t0) * 1000)
            best[k] = min(best[k], times[-1])
    times.sort()
    best.sort()
    p95 = int(0.95 * (len(rows) - 1))
    return statistics.median(times), times[int(0.95 * (len(times) - 1))], best[p95]


def reload_per_line(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """The naive way: load the scene and build its model for every line."""
    out = []
    for r in rows:
        model = LanguageModel(load_scene(r["scene"]))
        out.append(program_frame(model.understand_moves(r["text"]), model))
    return out


def print_phenomena(rows: list[dict[str, Any]], frames: list[dict[str, Any]]) -> None:
    """Exact-frame accuracy per phenomenon, for the rows that name one (the *_alike sets)."""
    groups: dict[tuple[str, str], list[bool]] = defaultdict(list)
    for r, g in zip(rows, frames, strict=True):
        if r.get("phenomenon"):
            groups[(r["split"], r["phenomenon"])].append(exact(r["expect"], g))
    if groups:
        print(f"{'split':12} {'phenomenon':20} {'n':>4} {'exact':>7}")
    for (split, name), hits in sorted(groups.items()):
        print(f"{split:12} {name:20} {len(hits):>4} {sum(hits) / len(hits):>7.1%}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--errors", action="store_true", help="list the utterances whose frame differs")
    ap.add_argument(
        "--file", type=Path, action="append", help="score only this .jsonl (repeatable)"
    )
    args = ap.parse_args(argv)
    rows = load(files=args.file)
    t0 = time.perf_counter()
    frames = list(parse_batch((r["text"], r["scene"]) for r in rows))
    batch_s = time.perf_counter() - t0
    table = score(rows, frames)
    print(f"{'split':8} {'scene':10} {'n':>4} {'intent':>7} {'slotF1':>7} {'exact':>7}")
    for (split, scene), m in sorted(
        table.items(), key=lambda kv: (kv[0][0] == "all", kv[0][0], kv[0][1] == "all", kv[0][1])
    ):
        print(
            f"{split:8} {scene:10} {m['n']:>4} {m['intent']:>7.1%} {m['slot_f1']:>7.1%} {m['exact']:>7.1%}"
        )
    print_phenomena(rows, frames)
    if args.errors:
        for r, g in zip(rows, frames, strict=True):
            if not exact(r["expect"], g):
                got = {
                    "intent": g["intent"],
                    **{k: g["params"][k] for k in PARAMS},
                    **{"d_" + k: g["deixis"][k] for k in DEIXIS},
                }
                print(
                    f"  [{r['split']}/{Path(r['scene']).stem}] {r['text']!r}\n      got {got}\n      exp {r['expect']}"
                )
    p50, p95, best95 = latency(rows)
    print(
        f"understand_moves(): p50 {p50:.3f} ms, p95 {p95:.3f} ms over {3 * len(rows)} calls; "
        f"p95 of each line's best of 3: {best95:.3f} ms"
    )
    t0 = time.perf_counter()
    naive = reload_per_line(rows)
    reload_s = time.perf_counter() - t0
    assert naive == frames, "batch and per-line parsing disagree"
    print(
        f"ratios: batch {batch_s:.3f} s vs per-line scene reload {reload_s:.3f} s for {len(rows)} lines = "
        f"{reload_s / batch_s:.1f}x faster; exact-frame held-out/dev "
        f"{table.get(('heldout', 'all'), {}).get('exact', 0):.3f}/{table.get(('dev', 'all'), {}).get('exact', 0):.3f}; "
        f"understand p95 (best of 3) / 1 ms budget {best95:.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
