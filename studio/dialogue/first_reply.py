"""What the robot would first say to an utterance in a fresh session, without a robot.

``studio parse`` reports frames; a frame that grounds nothing ("pick the red cube" in a
kitchen with no red cube) used to be all nulls with no word of why. The dialogue's own
pieces say why: the parameter builder's replies (unknown words, a count that selects
nothing, a force of 0 N), the Confirm question for the first of several alike things,
the reason words that named something taught nothing, or "Sorry, I didn't understand".
The same functions as the session, on a fresh task state, so a script author reads the
reply the dialogue would give. Commands ("go", "help") get no reply here: their
answer depends on the session.
"""

from __future__ import annotations

from studio.dialogue import replies
from studio.dialogue.language import Understanding
from studio.dialogue.params import ParameterBuilder
from studio.dialogue.teaching import ungroundable
from studio.formats.taskfile import Modality, descriptor_defaults
from studio.pose import Pose
from studio.scene import Scene
from studio.task import model

#: the intents that teach (the others are commands whose answer depends on the session)
TEACHING = ("teach", "reject", "confirm")


class FirstReply:
    """The first reply to utterances about one scene (built once per scene, like its model)."""

    def __init__(self, scene: Scene, builder: ParameterBuilder) -> None:
        self.scene, self.builder = scene, builder
        self.fresh = model.reset(descriptor_defaults(scene))

    def reply(self, u: Understanding) -> str | None:
        """The robot's words, or None for a command (go, stop, help, ...)."""
        if u.intent == "unknown":
            return replies.not_understood(u.text)
        if u.intent not in TEACHING:
            return None
        built = self.builder.build(u, None, Modality.TYPED, self.fresh, _no_tcp)
        said = list(built.replies)
        if built.params:
            state, _ = model.give(self.fresh, dict(built.params))
            if state.candidate is not None:
                c = state.candidate
                said.append(replies.confirm_question(self.scene, c.param.value, c.value))
        elif not built.explained:
            if u.object is not None or u.destination is not None:
                question = replies.request("object")
                said.append(ungroundable(self.scene, u, question))
            else:
                said.append(replies.not_understood(u.text))
        return " ".join(said) or None


def _no_tcp() -> Pose:
    """A fresh session's arm is at home; no utterance parsed here names its pose as a value."""
    return Pose((0.0, 0.0, 0.0))
