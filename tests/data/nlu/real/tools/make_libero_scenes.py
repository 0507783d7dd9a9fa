"""Build teachin-scene/1 scenes from LIBERO BDDL task files (objects, fixtures, init regions).

    python make_libero_scenes.py BDDL_DIR OUT_DIR

BDDL_DIR holds LIBERO's ``libero/libero/bddl_files/<suite>/*.bddl`` (suites libero_spatial,
libero_object, libero_goal, libero_90, libero_10); OUT_DIR/scenes gets the scenes and OUT_DIR
the index of tasks (language, goal, scene) that build_lines.py reads.

LIBERO frame: table centre at origin, robot at -x facing +x, camera at +x; ours: robot at origin,
so x_ours = X0 + x_libero, y the same. Sizes are real-world estimates of each LIBERO asset.
"""

import hashlib
import json
import math
import re
import sys
from pathlib import Path

from scene_json import dump

X0 = 0.70

BOWL = {"container": True, "graspable": True, "static": False}
# category -> (name, synonyms, colour, shape, size, extra)
OBJ = {
    "akita_black_bowl": ("bowl", [], "black", "cylinder", [0.085, 0.085, 0.05], BOWL),
    "white_bowl": ("bowl", [], "white", "cylinder", [0.12, 0.12, 0.05], BOWL),
    "plate": (
        "plate",
        [],
        "white",
        "cylinder",
        [0.13, 0.13, 0.02],
        {"surface": True, "static": False, "graspable": True},
    ),
    "glazed_rim_porcelain_ramekin": ("ramekin", [], "white", "cylinder", [0.09, 0.09, 0.045], {}),
    "cookies": ("cookie box", ["box of cookies"], "red", "box", [0.16, 0.11, 0.05], {}),
    "alphabet_soup": (
        "alphabet soup",
        ["soup", "soup can"],
        "red",
        "cylinder",
        [0.068, 0.068, 0.1],
        {},
    ),
    "tomato_sauce": (
        "tomato sauce",
        ["sauce", "sauce can"],
        "red",
        "cylinder",
        [0.068, 0.068, 0.1],
        {},
    ),
    "cream_cheese": (
        "cream cheese",
        ["cream cheese box", "cheese"],
        "blue",
        "box",
        [0.1, 0.06, 0.035],
        {},
    ),
    "ketchup": ("ketchup", ["ketchup bottle"], "red", "box", [0.06, 0.045, 0.15], {}),
    "butter": ("butter", ["butter box"], "yellow", "box", [0.1, 0.05, 0.03], {}),
    "milk": ("milk", ["milk carton"], "white", "box", [0.065, 0.065, 0.15], {}),
    "orange_juice": (
        "orange juice",
        ["juice", "juice carton"],
        "orange",
        "box",
        [0.065, 0.065, 0.15],
        {},
    ),
    "chocolate_pudding": (
        "chocolate pudding",
        ["pudding", "pudding box"],
        "brown",
        "box",
        [0.08, 0.05, 0.035],
        {},
    ),
    "salad_dressing": (
        "salad dressing",
        ["dressing", "dressing bottle"],
        "green",
        "cylinder",
        [0.06, 0.06, 0.15],
        {},
    ),
    "new_salad_dressing": (
        "salad dressing",
        ["dressing", "dressing bottle"],
        "green",
        "cylinder",
        [0.06, 0.06, 0.15],
        {},
    ),
    "bbq_sauce": (
        "bbq sauce",
        ["barbecue sauce", "sauce bottle"],
        "brown",
        "cylinder",
        [0.06, 0.06, 0.15],
        {},
    ),
    "basket": ("basket", [], "brown", "box", [0.26, 0.2, 0.1], {"container": True, "static": True}),
    "wooden_tray": (
        "tray",
        ["wooden tray"],
        "brown",
        "box",
        [0.3, 0.22, 0.03],
        {"container": True, "static": True},
    ),
    "red_coffee_mug": ("mug", ["coffee mug", "cup"], "red", "cylinder", [0.085, 0.085, 0.1], {}),
    "white_yellow_mug": ("mug", ["cup"], ["yellow", "white"], "cylinder", [0.085, 0.085, 0.1], {}),
    "porcelain_mug": ("mug", ["cup"], "white", "cylinder", [0.085, 0.085, 0.1], {}),
    "moka_pot": ("moka pot", ["coffee pot", "pot"], "silver", "cylinder", [0.1, 0.1, 0.17], {}),
    "chefmate_8_frypan": ("frying pan", ["pan", "frypan"], "black", "box", [0.36, 0.2, 0.05], {}),
    "wine_bottle": ("wine bottle", ["bottle"], "green", "cylinder", [0.075, 0.075, 0.3], {}),
    "black_book": ("book", [], "black", "box", [0.04, 0.15, 0.21], {}),
    "yellow_book": ("book", [], "yellow", "box", [0.04, 0.15, 0.21], {}),
}


def drawers(h: float, d: float, w: float) -> list[dict]:
    third = h / 3
    return [
        {
            "id": f"{p}_drawer",
            "name": f"{p} drawer",
            "center": [0.0, 0.0, round(z * third, 4)],
            "size": [d, w, round(third, 4)],
        }
        for p, z in (("top", 1), ("middle", 0), ("bottom", -1))
    ]


FIX = {
    "wooden_cabinet": (
        "cabinet",
        ["wooden cabinet"],
        "brown",
        [0.2, 0.28, 0.27],
        {"surface": True, "static": True, "graspable": False},
    ),
    "white_cabinet": (
        "cabinet",
        ["white cabinet"],
        "white",
        [0.2, 0.28, 0.27],
        {"surface": True, "static": True, "graspable": False},
    ),
    "flat_stove": (
        "stove",
        ["flat stove", "cooktop"],
        "black",
        [0.3, 0.24, 0.04],
        {"surface": True, "static": True, "graspable": False},
    ),
    "microwave": (
        "microwave",
        ["microwave oven"],
        "white",
        [0.34, 0.46, 0.28],
        {"container": True, "static": True},
    ),
    "wine_rack": (
        "wine rack",
        ["rack"],
        "brown",
        [0.2, 0.3, 0.18],
        {"container": True, "static": True},
    ),
    "desk_caddy": (
        "caddy",
        ["desk caddy"],
        "brown",
        [0.2, 0.3, 0.09],
        {"container": True, "static": True},
    ),
    "wooden_two_layer_shelf": (
        "shelf",
        ["wooden shelf", "two layer shelf"],
        "brown",
        [0.22, 0.34, 0.32],
        {"shelving": True, "static": True, "wall": 0.015},
    ),
}
TABLE = {
    "kitchen_table": "kitchen table",
    "living_room_table": "living room table",
    "study_table": "study table",
    "table": "table",
    "floor": "table",
}


def sexprs(text: str):
    tokens = re.findall(r"\(|\)|[^\s()]+", text)
    stack: list[list] = [[]]
    for t in tokens:
        if t == "(":
            stack.append([])
        elif t == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(t)
    return stack[0][0]


def section(tree, key):
    for item in tree:
        if isinstance(item, list) and item and item[0] == key:
            return item[1:]
    return []


def typed(items):
    out, pending = {}, []
    i = 0
    while i < len(items):
        if items[i] == "-":
            for n in pending:
                out[n] = items[i + 1]
            pending = []
            i += 2
        else:
            pending.append(items[i])
            i += 1
    return out


def parse(path: Path):
    text = path.read_text()
    lang = re.search(r"\(:language ([^)]*)\)", text).group(1).strip()
    tree = sexprs(text)
    regions = {}
    for reg in section(tree, ":regions"):
        name, body = reg[0], reg[1:]
        info = {"target": None, "ranges": None, "yaw": None}
        for b in body:
            if b[0] == ":target":
                info["target"] = b[1]
            elif b[0] == ":ranges":
                info["ranges"] = [float(v) for v in b[1][0]] if b[1] else None
            elif b[0] == ":yaw_rotation":
                info["yaw"] = [float(v) for v in b[1][0]]
        regions[name] = info
    fixtures = typed(section(tree, ":fixtures"))
    objects = typed(section(tree, ":objects"))
    init = [i for i in section(tree, ":init")]
    goal = section(tree, ":goal")
    return lang, regions, fixtures, objects, init, goal


def build(path: Path):
    lang, regions, fixtures, objects, init, goal = parse(path)
    table_name = next((n for n, c in fixtures.items() if c in TABLE), None)
    twins: dict[str, dict] = {}
    placement = {}
    for pred in init:
        if pred[0] not in ("On", "In"):
            continue
        placement[pred[1]] = (pred[0], pred[2])

    def region_of(ref: str):
        for rname, info in regions.items():
            if info["target"] and ref == f"{info['target']}_{rname}":
                return info["target"], rname, info
        return None, None, None

    def spec(name: str):
        cat = fixtures.get(name) or objects.get(name)
        if cat in OBJ:
            n, syn, col, shape, size, extra = OBJ[cat]
        else:
            n, syn, col, size, extra = FIX[cat]
            shape = "box"
        return cat, n, syn, col, shape, list(size), dict(extra)

    placed: dict[str, tuple[float, float, float]] = {}

    def top_of(name: str) -> float:
        t = twins[name]
        return t["position"][2] + t["size"][2] / 2

    def place(name: str, depth=0):
        if name in placed or depth > 5:
            return
        cat, n, syn, col, shape, size, extra = spec(name)
        twin = {"id": name, "name": n}
        if syn:
            twin["synonyms"] = syn
        twin["color"] = col
        twin["shape"] = shape
        twin["size"] = size
        kind, ref = placement.get(name, ("On", None))
        x, y, z, yaw = X0, 0.0, size[2] / 2, 0.0
        target, rname, info = region_of(ref) if ref else (None, None, None)
        if info and target == table_name and info["ranges"]:
            r = info["ranges"]
            x, y = X0 + (r[0] + r[2]) / 2, (r[1] + r[3]) / 2
            if info["yaw"]:
                yaw = (info["yaw"][0] + info["yaw"][1]) / 2
        elif ref in twins or ref in fixtures or ref in objects:
            place(ref, depth + 1)
            base = twins[ref]
            x, y = base["position"][0], base["position"][1]
            z = top_of(ref) + size[2] / 2
        elif info and target in fixtures:
            place(target, depth + 1)
            base = twins[target]
            x, y = base["position"][0], base["position"][1]
            if rname == "top_side" or rname == "cook_region":
                z = top_of(target) + size[2] / 2
            elif rname.endswith("_region") and "parts" in base:
                part = next(
                    (p for p in base["parts"] if p["id"].startswith(rname.split("_")[0])), None
                )
                if part:
                    cy = math.cos(math.radians(base.get("yaw", 0)))
                    sy = math.sin(math.radians(base.get("yaw", 0)))
                    px, py, pz = part["center"]
                    x, y = x + cy * px - sy * py, y + sy * px + cy * py
                    z = base["position"][2] + pz - part["size"][2] / 2 + size[2] / 2 + 0.01
        if cat in FIX:
            z = size[2] / 2
        twin["position"] = [round(x, 4), round(y, 4), round(z, 4)]
        if abs(yaw) > 1e-6:
            twin["yaw"] = round(math.degrees(yaw), 1) % 360
        twin.update(extra)
        if cat in ("wooden_cabinet", "white_cabinet"):
            twin["parts"] = drawers(size[2], size[0], size[1])
        if cat == "desk_caddy":
            # front = towards the person (+x in the world); the twin's yaw turns its frame
            yw = math.radians(twin.get("yaw", 0))
            parts = []
            for pname, (wx, wy) in {
                "front": (0.05, 0),
                "back": (-0.05, 0),
                "left": (0, -0.075),
                "right": (0, 0.075),
            }.items():
                lx = math.cos(yw) * wx + math.sin(yw) * wy
                ly = -math.sin(yw) * wx + math.cos(yw) * wy
                psize = [0.1, 0.3, 0.09] if wy == 0 else [0.2, 0.15, 0.09]
                if wy == 0 and abs(math.sin(yw)) > 0.7:
                    psize = psize[1::-1] + [0.09]
                parts.append(
                    {
                        "id": f"{pname}_compartment",
                        "name": f"{pname} compartment",
                        "center": [round(lx, 4), round(ly, 4), 0.0],
                        "size": psize,
                    }
                )
            twin["parts"] = parts
        if cat == "wooden_two_layer_shelf" and not any(
            c.endswith("cabinet") for c in fixtures.values()
        ):
            # the task's own language calls this shelf a cabinet ("the cabinet shelf")
            twin["synonyms"] = twin["synonyms"] + ["cabinet"]
        if cat == "wooden_two_layer_shelf":
            twin["parts"] = [
                {
                    "id": "bottom_level",
                    "name": "bottom level",
                    "synonyms": ["lower level"],
                    "center": [0.0, 0.0, -0.15],
                    "size": [0.22, 0.31, 0.02],
                },
                {
                    "id": "top_level",
                    "name": "top level",
                    "synonyms": ["upper level"],
                    "center": [0.0, 0.0, 0.0],
                    "size": [0.22, 0.31, 0.02],
                },
                {
                    "id": "top_board",
                    "name": "top board",
                    "center": [0.0, 0.0, 0.15],
                    "size": [0.22, 0.31, 0.02],
                },
            ]
        twins[name] = twin
        placed[name] = tuple(twin["position"])

    for name in list(fixtures) + list(objects):
        if fixtures.get(name) in TABLE:
            continue
        place(name)
    tname = TABLE.get(fixtures.get(table_name, "table"), "table")
    table = {
        "id": "table",
        "name": "table",
        "color": "wooden",
        "shape": "box",
        "size": [0.8, 1.2, 0.04],
        "position": [X0, 0.0, -0.02],
        "surface": True,
        "static": True,
        "graspable": False,
    }
    if tname != "table":
        table["synonyms"] = [tname]
    ordered = [twins[n] for n in list(fixtures) + list(objects) if n in twins] + [table]
    return lang, goal, ordered, fixtures, objects


def main() -> None:
    src, out = Path(sys.argv[1]), Path(sys.argv[2]) / "scenes"
    out.mkdir(parents=True, exist_ok=True)
    index = []
    scenes: dict[str, str] = {}
    for path in sorted(src.glob("*/*.bddl")):
        suite = path.parent.name
        lang, goal, twins, fixtures, objects = build(path)
        key = hashlib.sha1(json.dumps(twins, sort_keys=True).encode()).hexdigest()[:8]
        fam = re.match(r"([A-Z_]+SCENE\d+)", path.stem)
        family = fam.group(1).lower() if fam else suite
        if key not in scenes:
            prefix = family if family.startswith("libero") else f"libero_{family}"
            n = sum(1 for v in scenes.values() if v.startswith(prefix + "_")) + 1
            sname = f"{prefix}_{n}"
            scenes[key] = sname
            doc = {
                "format": "teachin-scene/1",
                "name": sname,
                "description": f"Built from LIBERO's task file {suite}/{path.name} (objects, fixtures and "
                "initial regions), moved onto a 0.8 x 1.2 m table in front of a UR-10.",
                "robot": {"position": [0.0, 0.0, 0.0], "yaw": 0},
                "person": {"position": [1.45, 0.0, 0.45]},
                "twins": twins,
            }
            (out / f"{sname}.json").write_text(dump(doc))
        index.append(
            {
                "suite": suite,
                "file": path.name,
                "language": lang,
                "scene": scenes[key],
                "goal": json.dumps(goal),
            }
        )
    (out.parent / "libero_index.json").write_text(json.dumps(index, indent=1))
    print(len(index), "tasks", len(scenes), "scenes")


if __name__ == "__main__":
    main()
