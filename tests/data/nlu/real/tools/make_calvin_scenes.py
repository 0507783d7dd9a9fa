"""CALVIN's play table (calvin_env conf/scene/calvin_scene_D.yaml, table D's URDF, blocks' URDFs).

CALVIN frame: robot base at (-0.34, -0.46), facing +y; the desk top at z = 0.46. Ours: robot at the
origin facing +x: x = y_c + 0.6, y = -(x_c + 0.34), z = z_c - 0.46. CALVIN's left/right are the
robot's and its static camera's (behind the arm), so the person stands behind and beside the robot.

    python make_calvin_scenes.py OUT_DIR/scenes
"""

import sys
from pathlib import Path

from scene_json import dump

TABLE = {
    "id": "desk",
    "name": "desk",
    "synonyms": ["table"],
    "color": "wooden",
    "shape": "box",
    "size": [0.5, 0.9, 0.04],
    "position": [0.55, -0.34, -0.02],
    "surface": True,
    "static": True,
    "graspable": False,
}
CABINET = {
    "id": "sliding_cabinet",
    "name": "sliding cabinet",
    "synonyms": ["slider"],
    "color": "wooden",
    "shape": "box",
    "size": [0.16, 0.5, 0.2],
    "position": [0.69, -0.24, 0.1],
    "container": True,
    "static": True,
    "parts": [
        {
            "id": "left_side",
            "name": "left side",
            "center": [0.0, 0.14, -0.09],
            "size": [0.16, 0.2, 0.02],
        },
        {
            "id": "right_side",
            "name": "right side",
            "center": [0.0, -0.14, -0.09],
            "size": [0.16, 0.2, 0.02],
        },
    ],
}
DOOR = {
    "id": "sliding_door",
    "name": "sliding door",
    "synonyms": ["door"],
    "color": "wooden",
    "shape": "box",
    "size": [0.02, 0.25, 0.18],
    "position": [0.6, -0.115, 0.1],
    "static": True,
    "graspable": False,
}
DRAWER = {
    "id": "drawer",
    "name": "drawer",
    "color": "wooden",
    "shape": "box",
    "size": [0.26, 0.3, 0.08],
    "position": [0.4, -0.52, -0.09],
    "container": True,
    "static": True,
}
BUTTON = {
    "id": "button",
    "name": "button",
    "color": "black",
    "shape": "box",
    "size": [0.04, 0.04, 0.02],
    "position": [0.45, -0.2, 0.01],
    "static": True,
    "graspable": False,
}
SWITCH = {
    "id": "switch",
    "name": "switch",
    "synonyms": ["light switch"],
    "color": "black",
    "shape": "box",
    "size": [0.03, 0.03, 0.08],
    "position": [0.66, -0.66, 0.04],
    "static": True,
    "graspable": False,
}
BULB = {
    "id": "light_bulb",
    "name": "light bulb",
    "synonyms": ["bulb", "lamp", "light"],
    "color": "yellow",
    "shape": "sphere",
    "size": [0.05, 0.05, 0.05],
    "position": [0.73, -0.44, 0.225],
    "static": True,
    "graspable": False,
}
LED = {
    "id": "led",
    "name": "led",
    "synonyms": ["led light", "led lamp", "lamp", "light"],
    "color": "green",
    "shape": "sphere",
    "size": [0.03, 0.03, 0.03],
    "position": [0.73, -0.05, 0.215],
    "static": True,
    "graspable": False,
}
BLOCK_SIZE = {"red": [0.05, 0.07, 0.05], "blue": [0.05, 0.05, 0.05], "pink": [0.05, 0.1, 0.05]}
ON_TABLE = {"red": [0.47, -0.38], "blue": [0.5, -0.5], "pink": [0.46, -0.64]}
IN_DRAWER = [0.4, -0.52, -0.105]
IN_CABINET = [0.69, -0.38, 0.005]  # on the cabinet's floor, its right side


def block(colour: str, where: list[float] | None = None) -> dict:
    size = BLOCK_SIZE[colour]
    pos = where or [*ON_TABLE[colour], size[2] / 2]
    return {
        "id": f"block_{colour}",
        "name": "block",
        "synonyms": ["cube"],
        "color": colour,
        "shape": "box",
        "size": size,
        "position": [round(v, 4) for v in pos],
        "mass": 0.1,
    }


def scene(name: str, description: str, blocks: list[dict]) -> dict:
    return {
        "format": "teachin-scene/1",
        "name": name,
        "description": "CALVIN's play table D (calvin_env scene config and URDFs), re-posed for a UR-10: "
        + description,
        "robot": {"position": [0.0, 0.0, 0.0], "yaw": 0},
        "person": {"position": [-0.3, 0.3, 0.45]},
        "twins": [TABLE, CABINET, DOOR, DRAWER, BUTTON, SWITCH, BULB, LED, *blocks],
    }


def main() -> None:
    out = Path(sys.argv[1])
    out.mkdir(parents=True, exist_ok=True)
    docs = [
        scene(
            "calvin_table",
            "the three blocks on the desk.",
            [block(c) for c in ("red", "blue", "pink")],
        )
    ]
    colours = ["red", "blue", "pink"]
    for i, c in enumerate(colours):
        other = colours[(i + 1) % 3]
        rest = colours[(i + 2) % 3]
        drawer = block(c, [IN_DRAWER[0], IN_DRAWER[1], IN_DRAWER[2] + BLOCK_SIZE[c][2] / 2])
        cab = block(other, [IN_CABINET[0], IN_CABINET[1], IN_CABINET[2] + BLOCK_SIZE[other][2] / 2])
        docs.append(
            scene(
                f"calvin_{c}_in_drawer",
                f"the {c} block in the open drawer, the {other} block in the sliding cabinet, "
                f"the {rest} block on the desk.",
                [drawer, cab, block(rest)],
            )
        )
    blue = block("blue")
    red_on_blue = block("red", [ON_TABLE["blue"][0], ON_TABLE["blue"][1], 0.05 + 0.025])
    docs.append(
        scene(
            "calvin_stacked",
            "the red block stacked on the blue block, the pink block on the desk.",
            [blue, red_on_blue, block("pink")],
        )
    )
    for d in docs:
        (out / f"{d['name']}.json").write_text(dump(d))
    print(len(docs), "scenes")


if __name__ == "__main__":
    main()
