"""Write the LIBERO and CALVIN corpus lines (dev and blind) from the sources' own files.

    python build_lines.py OUT_DIR CALVIN_TRAIN.yaml CALVIN_VALIDATION.yaml

after make_libero_scenes.py and make_calvin_scenes.py wrote OUT_DIR/scenes and
OUT_DIR/libero_index.json; the CALVIN files are calvin_models/conf/annotations/
new_playtable.yaml and new_playtable_validation.yaml. The output is byte for byte the
committed corpus (fixed seeds).

LIBERO: each task's :language and its :goal (the ground truth the benchmark checks) give the
expected move(s). CALVIN: each annotation's task name (the benchmark's own label) gives it.
"""

import json
import random
import re
import sys
from pathlib import Path

OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")
NO_MOVE = re.compile(r"^(open|close|turn on|turn off)\b[^,]*$", re.I)


def empty_frame(obj, dest, part=None):
    params = {"object": obj, "destination": dest, "release": None, "force": None}
    if part is not None:
        params["part"] = part
    return {"intent": "teach", "params": params, "deixis": {"object": False, "destination": False}}


# ---------------------------------------------------------------- LIBERO
REL = {"right": "right_of", "left": "left_of", "front": "front_of", "back": "behind"}
LANDMARK = {
    "plate": "plate_1",
    "porcelain_mug": "porcelain_mug_1",
    "desk_caddy": "desk_caddy_1",
    "stove": "flat_stove_1",
}
PART = {
    "top_region": "top_drawer",
    "middle_region": "middle_drawer",
    "bottom_region": "bottom_drawer",
}
SHELF_PART = {"top_region": "top_level", "bottom_region": "bottom_level"}


def libero_dest(target: str, scene_twins: dict):
    """(destination, part) for a goal's target: a twin, a twin's region, or a table region."""
    if target in scene_twins:
        return target, None
    m = re.match(
        r"(?:main_table|kitchen_table|living_room_table|study_table)_(.+)_(right|left|front|back)_region$",
        target,
    )
    if m:
        return {"relation": REL[m.group(2)], "landmark": LANDMARK[m.group(1)]}, None
    for twin in scene_twins:
        if target.startswith(twin + "_"):
            region = target[len(twin) + 1 :]
            if region in ("contain_region", "heating_region", "cook_region", "top_side"):
                if twin.startswith("wooden_two_layer_shelf") and region == "top_side":
                    return twin, [None, "top_board"]
                return twin, None
            if twin.startswith("wooden_two_layer_shelf"):
                return twin, SHELF_PART[region]
            if twin.startswith("wine_rack"):
                return twin, None
            if twin.startswith("desk_caddy"):
                return twin, region.split("_")[0] + "_compartment"
            return twin, PART[region]
    raise ValueError(target)


def refused_words(text: str) -> list[str]:
    t = text.lower()
    words = []
    for w in ("turn on", "turn off", "open", "close"):
        if re.search(rf"\b{w}\b", t):
            words.append(w)
    return words


def libero_phenomenon(text: str, moves: list, refused: list) -> tuple[str, list[str]]:
    t = text.lower()
    tags = []
    if refused or t.startswith("push"):
        tags.append("unsupported_verb")
    if len(moves) > 1:
        tags.append("multi_move")
    if any(isinstance(m["destination"], dict) for m in moves):
        tags.append("relation_destination")
    if "middle" in t:
        tags.append("middle_of_group")
    if re.search(r"layer|cabinet shelf|top of the drawer|table center|at the (back|front) in", t):
        tags.append("undeclared_part")
    m = re.match(
        r"^pick (up )?the [\w ]+? (on|next to|between|in|from) (the )?([\w ]+?) and (place|put)", t
    )
    if m and m.group(4) not in ("left", "right", "middle"):
        tags.append("landmark_modifier")
    if "akita" in t:
        tags.append("unknown_modifier")
    return (tags[0] if tags else "plain"), tags[1:]


def libero_lines() -> list[dict]:
    rows = []
    for task in json.loads((OUT / "libero_index.json").read_text()):
        text = task["language"]
        if NO_MOVE.match(text) and " and " not in text.lower():
            continue
        if text.lower().startswith("close the bottom drawer of the cabinet and open"):
            continue
        scene = json.loads((OUT / "scenes" / f"{task['scene']}.json").read_text())
        twins = {t["id"]: t for t in scene["twins"]}
        goal = json.loads(task["goal"])[0][1:]
        moves = []
        for pred in goal:
            if pred[0] in ("On", "In"):
                dest, part = libero_dest(pred[2], twins)
                move = {"object": pred[1], "destination": dest}
                if part is not None:
                    move["part"] = part
                moves.append(move)
        refused = refused_words(text)
        if text.lower().startswith("stack") and len(moves) == 2:
            moves[1]["optional_refusal"] = "carry"
        if "right compartment of the caddy" in text and isinstance(moves[0]["destination"], dict):
            moves[0]["destination"] = {
                "any": [
                    moves[0]["destination"],
                    {"twin": "desk_caddy_1", "part": "right_compartment"},
                ]
            }
        if text.lower().startswith("push"):
            moves[0]["optional_refusal"] = "push"
        phen, also = libero_phenomenon(text, moves, refused)
        first = moves[0]
        row = {
            "text": text,
            "scene": f"scenes/{task['scene']}.json",
            "source": f"LIBERO {task['suite']}/{task['file']}",
            "phenomenon": phen,
        }
        if also:
            row["also"] = also
        row["expected"] = empty_frame(first["object"], first["destination"], first.get("part"))
        if len(moves) > 1 or refused or "optional_refusal" in first:
            row["expected_moves"] = moves
            row["refused"] = refused
            if re.search(r"\bboth\b", text.lower()):
                row["any_order"] = True
        rows.append(row)
    return rows


# ---------------------------------------------------------------- CALVIN
def calvin_yaml(path: str) -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    key = None
    for line in Path(path).read_text().splitlines():
        m = re.match(r"^([a-z_]+):\s*\[(.*)$", line)
        if m:
            key = m.group(1)
            out[key] = []
            line = m.group(2)
        if key:
            out[key] += re.findall(r'"([^"]*)"', line)
    return out


def calvin_row(task: str, text: str, source: str):
    t = text.lower()
    m = re.match(r"lift_(red|blue|pink)_block_(table|slider|drawer)", task)
    if m:
        colour, where = m.groups()
        scene = (
            "calvin_table"
            if where == "table"
            else {
                "drawer": f"calvin_{colour}_in_drawer",
                "slider": "calvin_"
                + {"red": "pink", "blue": "red", "pink": "blue"}[colour]
                + "_in_drawer",
            }[where]
        )
        if "shelf" in t:
            phen = "undeclared_part"
        elif re.search(r"table|drawer|slider|cabinet", t):
            phen = "landmark_modifier"
        else:
            phen = "plain"
        return scene, phen, empty_frame(f"block_{colour}", None), None
    m = re.match(r"push_(red|blue|pink)_block_(right|left)", task)
    if m:
        colour, side = m.groups()
        dest = {"relation": f"{side}_of", "landmark": f"block_{colour}"}
        frame = empty_frame(f"block_{colour}", dest)
        verb = re.search(r"\b(push|sweep|slide)\b", t).group(1)
        if verb == "slide":
            return "calvin_table", "relation_destination", frame, None
        moves = {
            "expected_moves": [
                {
                    "object": f"block_{colour}",
                    "destination": dest,
                    "optional_refusal": "push" if verb == "push" else "sweep",
                }
            ],
            "refused": [],
        }
        return "calvin_table", "unsupported_verb", frame, moves
    if task in ("place_in_slider", "place_in_drawer"):
        dest = "sliding_cabinet" if task == "place_in_slider" else "drawer"
        phen = "undeclared_part" if "slider" in t and "sliding" not in t and False else "plain"
        return "calvin_table", phen, empty_frame(None, dest), None
    if task == "push_into_drawer":
        verb = re.search(r"\b(push|sweep|slide)\b", t).group(1)
        frame = empty_frame(None, "drawer")
        if verb == "slide":
            return "calvin_table", "plain", frame, None
        moves = {
            "expected_moves": [{"object": None, "destination": "drawer", "optional_refusal": verb}],
            "refused": [],
        }
        return "calvin_table", "unsupported_verb", frame, moves
    if task == "stack_block":
        return "calvin_table", "plain", empty_frame(None, None), None
    if task == "unstack_block":
        if "collapse" in t:
            return None
        return (
            "calvin_stacked",
            "landmark_modifier" if re.search(r"stack|tower|on top", t) else "plain",
            empty_frame("block_red", None),
            None,
        )
    return None


def calvin_lines(path: str, split_hint: str) -> list[dict]:
    rows = []
    for task, texts in calvin_yaml(path).items():
        for text in texts:
            got = calvin_row(task, text, path)
            if got is None:
                continue
            scene, phen, frame, moves = got
            row = {
                "text": text,
                "scene": f"scenes/{scene}.json",
                "source": f"CALVIN {split_hint} {task}",
                "phenomenon": phen,
                "expected": frame,
            }
            if moves:
                row.update(moves)
            rows.append(row)
    return rows


def split(rows: list[dict], blind_share: float, seed: int) -> tuple[list[dict], list[dict]]:
    """Stratified by phenomenon: about blind_share of each phenomenon goes to the blind part."""
    rng = random.Random(seed)
    dev, blind = [], []
    by: dict[str, list[dict]] = {}
    for r in rows:
        by.setdefault(r["phenomenon"], []).append(r)
    for phen in sorted(by):
        group = by[phen][:]
        rng.shuffle(group)
        k = round(len(group) * blind_share)
        blind += group[:k]
        dev += group[k:]
    return dev, blind


def corrected(rows: list[dict]) -> list[dict]:
    """The hand corrections made after the split (see the README's "Decisions worth knowing")."""
    for r in rows:
        if r["text"] == "stack the black bowl in the middle on the black bowl at the front":
            r["expected"]["params"]["destination"] = {
                "any": ["akita_black_bowl_1", "akita_black_bowl_3"]
            }
        if r["text"] == "unstack the blocks":
            r["phenomenon"] = "plain"
    return rows


def write(path: Path, rows: list[dict]) -> None:
    rows = corrected(rows)
    path.write_text("".join(json.dumps(r, ensure_ascii=False) + "\n" for r in rows))


def main() -> None:
    lib = libero_lines()
    dev, blind = split(lib, 0.32, 20)
    write(OUT / "libero_dev.jsonl", dev)
    write(OUT / "libero_blind.jsonl", blind)
    train = calvin_lines(sys.argv[2], "new_playtable.yaml")
    val = calvin_lines(sys.argv[3], "new_playtable_validation.yaml")
    rng = random.Random(21)
    by: dict[str, list[dict]] = {}
    for r in train:
        by.setdefault(r["source"].split()[-1].rsplit("_", 0)[0], []).append(r)
    # a stratified sample of the training annotations: about 2 of every 7 lines of each task
    pool = []
    for task in sorted(by):
        group = by[task][:]
        rng.shuffle(group)
        pool += group[: max(2, round(len(group) * 0.42))]
    cdev, cblind = split(pool, 0.2, 22)
    seen = {(r["text"], r["scene"]) for r in cdev + cblind}
    cblind += [r for r in val if (r["text"], r["scene"]) not in seen]
    write(OUT / "calvin_dev.jsonl", cdev)
    write(OUT / "calvin_blind.jsonl", cblind)
    for name, rows in (
        ("libero dev", dev),
        ("libero blind", blind),
        ("calvin dev", cdev),
        ("calvin blind", cblind),
    ):
        counts: dict[str, int] = {}
        for r in rows:
            counts[r["phenomenon"]] = counts.get(r["phenomenon"], 0) + 1
        print(name, len(rows), counts)


if __name__ == "__main__":
    main()
