"""``studio parse``: how one utterance (or a corpus of them) is understood, as JSON frames.

For evaluating the language understanding on its own, without a session:
``studio parse "put the red cube in the box"`` prints one frame;
``studio parse --audio FILE.wav`` recognises speech first and adds what it heard;
``studio parse --batch corpus.jsonl`` reads ``{"text": ..., "scene": ...}`` lines and writes
one frame a line, in order, building each scene's language model once. An utterance of
several moves ("put the red cube in the box and the blue cube in the tray") adds a
``program`` list: one params object per move, in order. Every frame carries ``reply``:
what the robot would first say to it in a fresh session (why a frame is empty: "I don't
see the red cube here; ..."), or null for a command such as "go".
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any, TextIO

from studio import jsonio
from studio.cli import fail
from studio.dialogue.first_reply import FirstReply
from studio.dialogue.forms import form_of
from studio.dialogue.language import PERSON, LanguageModel, Reference, Understanding
from studio.dialogue.logical_form import render
from studio.dialogue.params import ParameterBuilder, bounded_lift
from studio.grasp import default_grasp, lifted
from studio.paths import OutsideError, confined_scene
from studio.pose import Pose
from studio.scene import SceneError, load_scene
from studio.tracked_world import TrackedWorld
from studio.world.queries import WorldQueries


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("text", nargs="?", help="the utterance to understand")
    parser.add_argument(
        "--scene", help="scene file, or a shipped scene's name such as kitchen (default: workbench)"
    )
    parser.add_argument(
        "--batch", metavar="FILE.jsonl", help='read {"text", "scene"} lines, write one frame a line'
    )
    parser.add_argument(
        "--form",
        action="store_true",
        help="print the logical form (what the words mean, before grounding) instead of the frame;"
        ' with --batch, add it to each frame as "form"',
    )
    parser.add_argument(
        "--audio",
        metavar="FILE.wav",
        help="recognise this audio first: the frame adds the words heard",
    )


def run(args: argparse.Namespace) -> int:
    if args.batch:
        return _run_batch(Path(args.batch), args.scene, sys.stdout, args.form)
    if args.audio:
        return _run_audio(Path(args.audio), args.scene)
    if args.text is None:
        return fail("parse", "give an utterance, or --batch FILE.jsonl")
    try:
        model = LanguageModel(load_scene(args.scene))
    except SceneError as exc:
        return fail("parse", str(exc))
    moves = model.understand_moves(args.text)
    print(render(form_of(moves)) if args.form else json.dumps(program_frame(moves, model)))
    return 0


def _run_audio(path: Path, scene_name: str | None) -> int:
    """The frame of what was heard in ``path``, with the words, their times and confidences."""
    from studio.speech.audio import AudioError, read_wav  # speech only when asked for

    try:
        scene = load_scene(scene_name)
        samples = read_wav(path)
    except (SceneError, AudioError) as exc:
        return fail("parse", str(exc))
    from studio.speech.recogniser import recogniser_for

    heard = recogniser_for(scene).hear(samples)
    model = LanguageModel(scene)
    out = program_frame(model.understand_moves(heard.text), model)
    out["heard"] = heard.to_json()
    print(json.dumps(out))
    return 0


def program_frame(moves: Sequence[Understanding], model: LanguageModel) -> dict[str, Any]:
    """The frame of the first move, and with several moves a ``program``: each move's params;
    ``reply``: the robot's first words to the first move."""
    first = frame(moves[0], model)
    if len(moves) > 1:
        first["program"] = [frame(u, model)["params"] for u in moves]
    if moves[0].refused:  # "open the box and put the duck in it": what cannot be done
        first["refused"] = [words for _, words in moves[0].refused]
    first["reply"] = first_reply(model).reply(moves[0])
    return first


@functools.lru_cache(maxsize=16)
def first_reply(model: LanguageModel) -> FirstReply:
    """The dialogue's replies for a scene's model, its twins where the scene file puts them."""
    scene = model.scene
    world = TrackedWorld(scene, tcp=lambda: Pose((0.0, 0.0, 0.0)))
    return FirstReply(scene, ParameterBuilder(scene, model, WorldQueries(scene, world)))


def frame(u: Understanding, model: LanguageModel) -> dict[str, Any]:
    """The JSON frame of an understanding: best candidates as params, all candidates, deixis."""
    obj = best(u.object)
    poses = _poses(u, model, obj)
    return {
        "intent": u.intent,
        "params": {
            "object": obj,
            "destination": destination(u.destination),
            "part": u.destination.part if u.destination and u.destination.best else None,
            "release": u.release,
            "force": u.force,
            **poses,
        },
        "candidates": {
            "object": list(u.object.candidates) if u.object else [],
            "destination": list(u.destination.candidates) if u.destination else [],
        },
        "deixis": {
            "object": bool(u.object and u.object.deictic),
            "destination": bool(u.destination and u.destination.deictic),
        },
    }


def destination(ref: Reference | None) -> str | dict[str, str] | None:
    """The Destination to report: a twin id, or for a place beside a landmark ("to the right of
    the plate") ``{"twin": surface, "relation": name, "landmark": id}`` (and ``"and"``: the
    second landmark of "between"), since the surface alone does not say where on it."""
    twin = best(ref)
    if ref is None or twin is None or ref.beside is None:
        return twin
    place = {"twin": twin, "relation": ref.beside[0], "landmark": ref.beside[1]}
    return {**place, "and": ref.between} if ref.between else place


def twin_of(dest: Any) -> Any:
    """The twin a reported Destination names (the surface of a place beside a landmark)."""
    return dest.get("twin") if isinstance(dest, dict) else dest


def best(ref: Reference | None) -> str | None:
    """The candidate to report: none for a bare deictic, an ambiguous or an ungroundable reference."""
    return ref.best if ref is not None else None


def _poses(u: Understanding, model: LanguageModel, obj: str | None) -> dict[str, Any]:
    """Pregrasp/Grasp from a named approach, Postgrasp from a lift, for the best object."""
    out: dict[str, Any] = {"pregrasp": None, "grasp": None, "postgrasp": None}
    if obj is None or obj == PERSON or not (u.approach or bounded_lift(u.lift)[0] is not None):
        return out
    base = model.scene.robot_base.position
    grasp = default_grasp(model.scene.twin(obj), u.approach or "above", (base[0], base[1]))
    if u.approach:
        out["pregrasp"], out["grasp"] = grasp.pregrasp.to_json(), grasp.grasp.to_json()
    lift, _ = bounded_lift(u.lift)
    if lift is not None:
        out["postgrasp"] = lifted(grasp.grasp, lift).to_json()
    return out


def _run_batch(path: Path, default_scene: str | None, out: TextIO, form: bool = False) -> int:
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        return fail("parse", f"cannot read {path}: {exc}")
    try:
        for item in parse_batch(_records(lines, path, default_scene), form):
            out.write(json.dumps(item) + "\n")
    except (SceneError, ValueError) as exc:
        return fail("parse", str(exc))
    return 0


def parse_batch(
    records: Iterable[tuple[str, str | None]], form: bool = False
) -> Iterator[dict[str, Any]]:
    """Frames for ``(text, scene path)`` pairs, each scene's model built once; ``form``: with
    the logical form of each as ``"form"``."""
    models: dict[str | None, LanguageModel] = {}
    for text, scene in records:
        if scene not in models:
            models[scene] = LanguageModel(load_scene(scene))
        model = models[scene]
        moves = model.understand_moves(text)
        item = program_frame(moves, model)
        if form:
            item["form"] = render(form_of(moves))
        yield item


def _records(
    lines: list[str], path: Path, default_scene: str | None
) -> list[tuple[str, str | None]]:
    """Validate every line first, so a bad line fails before any output."""
    records = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            item = jsonio.loads(line)
        except jsonio.JsonInputError as exc:
            raise ValueError(f"{path}:{n}: {exc.describe(with_position=False)}") from None
        if not isinstance(item, dict) or not isinstance(item.get("text"), str):
            raise ValueError(f'{path}:{n}: each line must be an object with a "text" string')
        scene = item.get("scene", default_scene)
        if scene is not None and scene != default_scene:
            try:  # a path read from inside a file: a shipped scene or the --scene given
                scene = str(confined_scene(scene, explicit=default_scene))
            except OutsideError as exc:
                raise ValueError(f'{path}:{n}: "scene": {exc}') from None
        records.append((item["text"], scene))
    return records
