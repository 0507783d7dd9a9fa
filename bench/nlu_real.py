"""How well the studio understands real commands that nobody here wrote (issue 20's corpus).

Reads ``tests/data/nlu/real/<source>_{dev,blind}.jsonl`` (commands from public robot benchmarks,
with scenes built from each benchmark's own task files; see that folder's README.md for the
sources, licences and the label convention), parses every line through the public
``studio.cli.parse.parse_batch`` (each scene loaded once) and prints, per source, split and
phenomenon: object right, destination right, both right, and for lines with several moves or an
action the arm cannot do, "fully taught or refused" (every move taught in order, every action it
cannot do named in the frame's ``refused`` list). The last line holds the ratios.

    python bench/nlu_real.py [--errors] [--file PATH.jsonl ...]

``--errors`` lists the misses of the dev files only: the blind files are scored, never shown.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from studio.cli.parse import parse_batch  # noqa: E402
from studio.scene import SceneError, load_scene  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "data" / "nlu" / "real"
PHENOMENA = (
    "plain",
    "undeclared_part",
    "landmark_modifier",
    "relation_destination",
    "middle_of_group",
    "unsupported_verb",
    "unknown_modifier",
    "multi_move",
)
RELATION_NAMES = {
    "right": "right_of",
    "right_of": "right_of",
    "to_the_right_of": "right_of",
    "left": "left_of",
    "left_of": "left_of",
    "to_the_left_of": "left_of",
    "front": "front_of",
    "front_of": "front_of",
    "in_front_of": "front_of",
    "back": "behind",
    "back_of": "behind",
    "behind": "behind",
    "near": "near",
    "next_to": "near",
    "beside": "near",
    "close_to": "near",
}
REFUSAL_KEYS = ("refused", "refusals", "unsupported", "cannot")


# ---------------------------------------------------------------- the scene's geometry
@dataclass(frozen=True)
class Box:
    """A twin's (or part's) footprint in the world: centre, half extents, yaw (radians)."""

    x: float
    y: float
    z: float
    hx: float
    hy: float
    yaw: float

    def local(self, px: float, py: float) -> tuple[float, float]:
        dx, dy = px - self.x, py - self.y
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return c * dx + s * dy, -s * dx + c * dy

    def contains(self, px: float, py: float, margin: float = 0.0) -> bool:
        lx, ly = self.local(px, py)
        return abs(lx) <= self.hx + margin and abs(ly) <= self.hy + margin

    def to_world(self, p: list[float]) -> tuple[float, float, float]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + c * p[0] - s * p[1], self.y + s * p[0] + c * p[1], self.z + p[2]


@dataclass
class Scene:
    """What the scorer needs of a scene: the twins' boxes, their parts, the person's place."""

    twins: dict[str, Box]
    parts: dict[tuple[str, str], Box]
    person: tuple[float, float]

    @classmethod
    def load(cls, path: Path) -> Scene:
        doc = json.loads(path.read_text())
        twins: dict[str, Box] = {}
        parts: dict[tuple[str, str], Box] = {}
        for t in doc["twins"]:
            size = t.get("size", [0.05, 0.05, 0.05])
            pos = t.get("position", [0.6, 0.0, size[2] / 2])
            box = Box(
                pos[0], pos[1], pos[2], size[0] / 2, size[1] / 2, math.radians(t.get("yaw", 0.0))
            )
            twins[t["id"]] = box
            for p in t.get("parts", []):
                wx, wy, wz = box.to_world(p["center"])
                parts[(t["id"], p["id"])] = Box(
                    wx, wy, wz, p["size"][0] / 2, p["size"][1] / 2, box.yaw
                )
        person = doc.get("person", {}).get("position", [1.45, 0.0, 0.45])
        return cls(twins, parts, (person[0], person[1]))

    def axes(self, landmark: Box) -> tuple[tuple[float, float], tuple[float, float]]:
        """The person's forward (towards the landmark) and right, in the table plane."""
        fx, fy = landmark.x - self.person[0], landmark.y - self.person[1]
        n = math.hypot(fx, fy) or 1.0
        fx, fy = fx / n, fy / n
        return (fx, fy), (fy, -fx)


SIDE_AXIS = {"right_of": (0, 1), "left_of": (0, -1), "front_of": (-1, 0), "behind": (1, 0)}
SIDE_OF = {"right": "right_of", "left": "left_of", "front": "front_of", "back": "behind"}


def extent_along(box: Box, ux: float, uy: float) -> float:
    c, s = math.cos(box.yaw), math.sin(box.yaw)
    return box.hx * abs(c * ux + s * uy) + box.hy * abs(-s * ux + c * uy)


def satisfies(scene: Scene, relation: str, landmark: str, point: tuple[float, float]) -> bool:
    """Whether a free spot lies beside the landmark as the relation says, from the person's view.

    A spot is beside: off the landmark's footprint, within 40 cm of its edge, and (for a side)
    within 50 degrees of that side's direction seen from where the person stands.
    """
    box = scene.twins.get(landmark)
    if box is None or box.contains(*point):
        return False
    dx, dy = point[0] - box.x, point[1] - box.y
    dist = math.hypot(dx, dy)
    if relation == "near":
        return dist <= max(box.hx, box.hy) + 0.25
    if relation not in SIDE_AXIS:
        return False
    (fx, fy), (rx, ry) = scene.axes(box)
    a, b = SIDE_AXIS[relation]
    ux, uy = (a * fx + b * rx, a * fy + b * ry)
    if dist > extent_along(box, ux, uy) + 0.4 or dist == 0:
        return False
    return (dx * ux + dy * uy) / dist >= math.cos(math.radians(50))


def on_side(scene: Scene, twin: str, side: str, point: tuple[float, float]) -> bool:
    box = scene.twins[twin]
    (fx, fy), (rx, ry) = scene.axes(box)
    a, b = SIDE_AXIS[SIDE_OF[side]]
    ux, uy = (a * fx + b * rx, a * fy + b * ry)
    return (point[0] - box.x) * ux + (point[1] - box.y) * uy > 0


# ---------------------------------------------------------------- what the frame says
def got_point(scene: Scene, dest: Any) -> tuple[float, float] | None:
    """The world xy of a destination given as a point (on a twin, in its frame) or a world point."""
    if not isinstance(dest, dict):
        return None
    for key in ("world", "position"):
        if isinstance(dest.get(key), list) and len(dest[key]) >= 2:
            return float(dest[key][0]), float(dest[key][1])
    point, twin = dest.get("point"), dest.get("twin")
    if isinstance(point, list) and len(point) == 3 and twin in scene.twins:
        wx, wy, _ = scene.twins[twin].to_world(point)
        return wx, wy
    return None


def got_twin(dest: Any) -> str | None:
    if isinstance(dest, str):
        return dest
    if isinstance(dest, dict) and isinstance(dest.get("twin"), str):
        return dest["twin"]
    return None


def part_ok(
    scene: Scene, twin: str, want: Any, got_part: Any, point: tuple[float, float] | None
) -> bool:
    accepted = want if isinstance(want, list) else [want]
    if got_part in accepted:
        return True
    return point is not None and any(
        p is not None and (twin, p) in scene.parts and scene.parts[(twin, p)].contains(*point, 0.01)
        for p in accepted
    )


def dest_ok(scene: Scene, want: Any, want_part: Any, dest: Any, part: Any) -> bool:
    """Whether the frame's destination is the labelled one (the convention is in the README)."""
    if isinstance(want, dict) and "any" in want:
        return any(
            dest_ok(scene, alt, alt.get("part") if isinstance(alt, dict) else want_part, dest, part)
            for alt in want["any"]
        )
    if want is None:
        return dest is None
    point = got_point(scene, dest)
    if isinstance(dest, dict) and part is None:
        part = dest.get("part")
    if isinstance(want, dict) and "relation" in want:
        if isinstance(dest, dict) and "relation" in dest:
            rel = RELATION_NAMES.get(str(dest["relation"]).lower().replace(" ", "_"))
            return rel == want["relation"] and dest.get("landmark") == want["landmark"]
        return point is not None and satisfies(scene, want["relation"], want["landmark"], point)
    twin = want if isinstance(want, str) else want.get("twin")
    if got_twin(dest) != twin:
        return False
    if isinstance(want, dict) and "side" in want:
        if point is not None:
            return on_side(scene, twin, want["side"], point)
        if part is not None and (twin, part) in scene.parts:
            p = scene.parts[(twin, part)]
            return on_side(scene, twin, want["side"], (p.x, p.y))
        return True
    if isinstance(want, dict) and "part" in want:
        want_part = want["part"]
    return part_ok(scene, twin, want_part, part, point)


def refusals(frame: dict[str, Any]) -> list[str]:
    """The actions the frame says the arm cannot do, as lower-case text."""
    out: list[str] = []
    for key in REFUSAL_KEYS:
        value = frame.get(key)
        items = value if isinstance(value, list) else [value] if value else []
        for item in items:
            if isinstance(item, dict):
                item = " ".join(str(v) for v in item.values())
            out.append(str(item).lower())
    return out


def names(word: str, said: Iterable[str]) -> bool:
    """'turn on' is named by 'turning on the stove', 'close' by 'closing': 4-letter stems."""
    stems = [w[:4] for w in word.lower().split()]
    for text in said:
        tokens = text.replace("-", " ").split()
        if all(any(t.startswith(s) for t in tokens) for s in stems):
            return True
    return False


def taught_moves(frame: dict[str, Any]) -> list[dict[str, Any]]:
    program = frame.get("program")
    if isinstance(program, list) and program:
        return [m for m in program if isinstance(m, dict)]
    params = frame.get("params") or {}
    return [params] if params.get("object") or params.get("destination") else []


def move_ok(scene: Scene, want: dict[str, Any], got: dict[str, Any]) -> bool:
    return got.get("object") == want["object"] and dest_ok(
        scene, want["destination"], want.get("part"), got.get("destination"), got.get("part")
    )


def moves_ok(scene: Scene, row: dict[str, Any], frame: dict[str, Any]) -> bool:
    """Every move taught in order (or its optional refusal named), no extra move, every refusal named."""
    said = refusals(frame)
    if not all(names(w, said) for w in row.get("refused", [])):
        return False
    taught = taught_moves(frame)
    wanted = row["expected_moves"]
    orders = itertools.permutations(wanted) if row.get("any_order") else [wanted]
    for order in orders:
        i = 0
        for want in order:
            if i < len(taught) and move_ok(scene, want, taught[i]):
                i += 1
            elif not (want.get("optional_refusal") and names(want["optional_refusal"], said)):
                break
        else:
            if i == len(taught):
                return True
    return False


# ---------------------------------------------------------------- tallies
@dataclass
class Tally:
    n: int = 0
    obj: int = 0
    dest: int = 0
    both: int = 0
    multi_n: int = 0
    multi_ok: int = 0
    misses: list[str] = field(default_factory=list)

    def add(self, o: bool, d: bool, multi: bool | None) -> None:
        self.n += 1
        self.obj += o
        self.dest += d
        self.both += o and d
        if multi is not None:
            self.multi_n += 1
            self.multi_ok += multi

    def line(self, name: str) -> str:
        def pct(k: int, n: int) -> str:
            return f"{100 * k / n:5.1f}%" if n else "    - "

        multi = f"{self.multi_ok}/{self.multi_n}" if self.multi_n else "-"
        return (
            f"  {name:<24} n={self.n:<4} object {pct(self.obj, self.n)}  destination "
            f"{pct(self.dest, self.n)}  both {pct(self.both, self.n)}  moves taught-or-refused {multi}"
        )


def safe_scene_path(folder: Path, rel: str) -> Path:
    """A row's scene, relative to its corpus file; never a path outside that folder."""
    path = (folder / rel).resolve()
    if folder.resolve() not in path.parents:
        raise SystemExit(f"{rel}: the scene must be inside {folder}")
    return path


def read_rows(f: Path) -> list[tuple[str, str, dict[str, Any], Path]]:
    """One corpus file's rows as (source, split, row, scene path); a bad line ends the run."""
    source, _, split = f.stem.rpartition("_")
    try:
        lines = f.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise SystemExit(f"{f}: cannot read ({exc})") from None
    rows = []
    for k, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            ok = isinstance(row, dict) and isinstance(row.get("text"), str)
            ok = (
                ok
                and isinstance(row.get("scene"), str)
                and isinstance(row["expected"]["params"], dict)
            )
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise SystemExit(f"{f}:{k}: not a corpus line ({exc})") from None
        if not ok:
            raise SystemExit(f"{f}:{k}: a corpus line needs text, scene and expected.params")
        rows.append((source or f.stem, split, row, safe_scene_path(f.parent, row["scene"])))
    return rows


def score(files: list[Path], show_errors: bool) -> dict[str, Tally]:
    rows = [row for f in files for row in read_rows(f)]
    scenes: dict[Path, Scene] = {}
    for *_, path in rows:
        if path not in scenes:
            try:
                load_scene(path)  # the studio's own validation first: one clear line if bad
            except SceneError as exc:
                raise SystemExit(str(exc).splitlines()[0]) from None
            scenes[path] = Scene.load(path)
    try:
        frames = list(parse_batch((r[2]["text"], str(r[3])) for r in rows))
    except SceneError as exc:
        raise SystemExit(str(exc).splitlines()[0]) from None
    tallies: dict[str, Tally] = {}
    for (source, split, row, path), frame in zip(rows, frames, strict=True):
        scene = scenes[path]
        want = row["expected"]["params"]
        got = frame.get("params") or {}
        o = got.get("object") == want["object"]
        d = dest_ok(
            scene, want["destination"], want.get("part"), got.get("destination"), got.get("part")
        )
        multi = moves_ok(scene, row, frame) if "expected_moves" in row else None
        tags = [row["phenomenon"], *row.get("also", [])]
        keys = [
            f"{source}/{split}",
            f"{source}/{split}/{row['phenomenon']}",
            f"all/{split}",
            f"all/{split}/{row['phenomenon']}",
        ] + [f"all/{split}/tag:{t}" for t in tags]
        for key in keys:
            tallies.setdefault(key, Tally()).add(o, d, multi)
        if show_errors and split != "blind" and not (o and d and multi is not False):
            tallies[f"{source}/{split}"].misses.append(
                f"    {row['phenomenon']}: {row['text']!r} want {json.dumps(want['object'])} -> "
                f"{json.dumps(want['destination'])} part {json.dumps(want.get('part'))}; got "
                f"{json.dumps(got.get('object'))} -> {json.dumps(got.get('destination'))} part "
                f"{json.dumps(got.get('part'))}" + ("" if multi is None else f"; moves ok: {multi}")
            )
    return tallies


def report(tallies: dict[str, Tally]) -> None:
    groups = sorted(
        {k.rsplit("/", 1)[0] if k.count("/") == 2 else k for k in tallies if k.count("/") >= 1}
    )
    for top in [g for g in groups if g.count("/") == 1]:
        print(f"{top}")
        print(tallies[top].line("(all)"))
        for phen in PHENOMENA:
            if f"{top}/{phen}" in tallies:
                print(tallies[f"{top}/{phen}"].line(phen))
        if top.startswith("all/"):
            for phen in PHENOMENA:
                if f"{top}/tag:{phen}" in tallies:
                    print(tallies[f"{top}/tag:{phen}"].line(f"any tag {phen}"))
        for miss in tallies[top].misses:
            print(miss)
    ratios = []
    for top in sorted(k for k in tallies if k.count("/") == 1 and not k.startswith("all/")):
        t = tallies[top]
        ratios.append(
            f"{top} both={t.both / t.n:.2f} object={t.obj / t.n:.2f} destination={t.dest / t.n:.2f}"
            + (f" moves={t.multi_ok}/{t.multi_n}" if t.multi_n else "")
        )
    print("ratios: " + "; ".join(ratios))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--errors", action="store_true", help="list the dev files' misses (never the blind ones)"
    )
    ap.add_argument("--file", type=Path, action="append", help="score only these files")
    args = ap.parse_args()
    files = args.file or sorted(CORPUS.glob("*_dev.jsonl")) + sorted(CORPUS.glob("*_blind.jsonl"))
    if not files:
        raise SystemExit(f"no corpus files in {CORPUS}")
    report(score(files, args.errors))


if __name__ == "__main__":
    main()
