"""Dialogue turn latency without robot motion: parse, fusion, grounding, model, reply.

1000 seeded turns over the default scene. Each turn is one ``Session.say`` (or a
point + say pair for deictic turns); the arm's motion is not simulated. Prints
p50/p95 and, last, the ratio of a turn to the language understanding alone.
Run by hand: ``python bench/dialogue_latency.py``.
"""

from __future__ import annotations

import random
import time

import numpy as np

from studio.engine.session import Session
from studio.kinematic import kinematic_cell
from studio.robot import Command
from studio.scene import load_scene
from studio.sim.robot import sim_cell

TURNS = [
    "pick the red cube", "no, the blue one", "yes", "put it in the box", "grip it gently",
    "lift it 30 cm", "drop it into the tray", "what do you know?", "the mug please",
    "could you take the duck and place it on the table", "no", "correct", "asdf", "help",
    "robot, could you pick this and place it inside the box", "put it there", "undo",
]  # fmt: skip


def main(n: int = 1000, seed: int = 0) -> None:
    scene = load_scene()
    session = Session(scene, sim_cell(scene), ghost_cell=kinematic_cell)
    rng = random.Random(seed)
    turn_times, nlu_times = [], []
    for i in range(n):
        text = rng.choice(TURNS)
        if i % 50 == 0:
            session.reset()
        t0 = time.perf_counter()
        if "this" in text or "there" in text:
            session.point(rng.choice(scene.ids))
        session.say(text)
        turn_times.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        session.language.understand(text)
        nlu_times.append(time.perf_counter() - t0)
        session.cell.submit(Command("stop"))
    session.cell.close()
    t, u = np.array(turn_times) * 1e3, np.array(nlu_times) * 1e3
    print(f"{'measure':28s} {'p50 ms':>8s} {'p95 ms':>8s} {'max ms':>8s}")
    print(
        f"{'dialogue turn':28s} {np.percentile(t, 50):8.3f} {np.percentile(t, 95):8.3f} {t.max():8.3f}"
    )
    print(
        f"{'language understanding':28s} {np.percentile(u, 50):8.3f} {np.percentile(u, 95):8.3f} {u.max():8.3f}"
    )
    print(
        f"ratios: turn/understanding p50 {np.percentile(t, 50) / np.percentile(u, 50):.1f}, p95 {np.percentile(t, 95) / np.percentile(u, 95):.1f}; p95 vs 5 ms goal {np.percentile(t, 95) / 5:.2f}"
    )


if __name__ == "__main__":
    main()
