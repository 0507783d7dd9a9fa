"""What the robot says: one place for every sentence, so tone stays consistent.

The paper's Confirm state "generates an utterance matching a human's previous
interaction"; these functions turn model effects into such utterances.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from studio.scene import Scene

HELP = (
    "Tell me what to pick and where to put it, e.g. 'pick the red cube and put it in the box', "
    "or point at things and say 'pick this' / 'put it there'. Answer yes or no when I ask. "
    "You can also say 'grip it gently', 'lift it 30 cm', 'drop it in', 'go', 'stop', 'undo', "
    "'start over' or 'what do you know?'."
)


def describe(scene: Scene, value: Any) -> str:
    """A twin as a person would name it: 'the red cube', 'you' for a hand-over."""
    if value is None:
        return "nothing"
    twin_id = getattr(value, "twin", value)
    if twin_id == "person":
        return "you"
    if not isinstance(twin_id, str) or not scene.has(twin_id):
        return str(value)
    t = scene.twin(twin_id)
    same_name = [o for o in scene.twins if o.name == t.name]
    colour = f"{' and '.join(t.colors)} " if t.colors and len(same_name) > 1 else ""
    where = ", at the spot I am showing" if getattr(value, "point", None) is not None else ""
    return f"the {colour}{t.name}{where}"


def confirm_question(scene: Scene, param: str, value: Any) -> str:
    if param == "object":
        return f"Do you mean {describe(scene, value)}?"
    if value == "person":
        return "Shall I hand it over to you?"
    return f"Should it go {preposition(scene, value)} {describe(scene, value)}?"


NUMBERS = {1: "one", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 7: "seven",
           8: "eight", 9: "nine", 10: "ten", 11: "eleven", 12: "twelve"}  # fmt: skip


def number(n: int) -> str:
    return NUMBERS.get(n, str(n))


def miscounted(said: int, seen: int, kind: tuple[str, str]) -> str:
    """'the two cubes' where the scene has four (or one): what is there, and the question.

    ``kind``: the things said, singular and plural ("red cube", "red cubes")."""
    if seen > said:
        return f"I see {number(seen)} {kind[1]}; which {number(said)}?"
    things = kind[0] if seen == 1 else kind[1]
    return f"I see only {number(seen)} {things}, not {number(said)}; which do you mean?"


def preposition(scene: Scene, value: Any) -> str:
    twin_id = getattr(value, "twin", value)
    if isinstance(twin_id, str) and scene.has(twin_id) and scene.twin(twin_id).container:
        return "into"
    return "onto"


def request(param: str, after_drop: bool = False) -> str:
    if after_drop:
        return "I dropped it! Show me where it is now (point at it or name it), then say go."
    if param == "object":
        return "Which object should I pick? Point at it or tell me."
    if param == "destination":
        return "Where should I put it?"
    return f"What {param} should I use?"


def ready(scene: Scene, memory: Mapping[str, Any]) -> str:
    obj, dest = memory.get("object"), memory.get("destination")
    release = memory.get("release") or "place"
    verb = "drop it" if release == "drop" else "place it"
    if dest == "person":
        return f"I'll pick up {describe(scene, obj)} and hand it to you. Say go when you're ready."
    return f"I'll pick up {describe(scene, obj)} and {verb} {preposition(scene, dest)} {describe(scene, dest)}. Say go when you're ready."


_THANKS = ("thank", "thanks", "thx", "cheers", "danke", "merci", "gracias")
_GREETINGS = ("hello", "hi", "hey", "good morning", "good afternoon", "hallo")


def not_understood(text: str) -> str:
    """A polite answer to what carries no task: nothing, thanks, a greeting, or nonsense."""
    words = text.lower().strip(" !.?,")
    if not words:
        return "I didn't catch anything. Say 'help' to hear what I understand."
    if any(words.startswith(t) for t in _THANKS):
        return "You're welcome!"
    if (
        words in _GREETINGS
        or any(words.startswith(g + " ") for g in _GREETINGS)
        and len(words.split()) <= 3
    ):
        return "Hello! Tell me what to pick and where to put it, or say 'help'."
    return "Sorry, I didn't understand that. Say 'help' to hear what I understand."


def resumed_run(step: int, steps: int) -> str:
    """After a restart that interrupted a program: where it resumes, and that nothing moves."""
    left = steps - step + 1
    return (
        f"The studio stopped while step {step} of {steps} was running. "
        f"I kept the program from that step on ({number(left) if left < 10 else left} "
        f"step{'s' if left != 1 else ''}). Nothing moves until you say go."
    )
