"""From an understood utterance (and the gesture fused with it) to task-model parameters.

A pure builder: it reads the scene, the language model, the world as it is now
and the task state, and *returns* the parameters, the modality each came by, the
replies to say and whether one of them already explained a refusal. It sets
nothing; the dialogue decides what to do with what it returns.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from studio.dialogue import replies
from studio.dialogue.actions import refusal
from studio.dialogue.fusion import Gesture
from studio.dialogue.language import LanguageModel, Reference, Understanding, combine
from studio.dialogue.relations import Relation
from studio.dialogue.vocabulary import plurals
from studio.formats.taskfile import Modality
from studio.grasp import MAX_GRASP_WIDTH, can_grasp, default_grasp, grasp_width, lifted
from studio.pose import Pose
from studio.scene import PERSON, Scene
from studio.task import model
from studio.task.model import Param, TaskState
from studio.world.queries import WorldQueries, twin_of

MAX_FORCE = 200.0  # newtons: what the gripper's motors can give
#: metres above the grasp: higher would leave the carry height the planner allows
MAX_LIFT = 0.5


def bounded_lift(lift: float | None) -> tuple[float | None, str | None]:
    """A lift as said, bounded when taught: (the lift to teach or None, what to say about it)."""
    if lift is None:
        return None, None
    if lift <= 0:
        return None, f"I can only lift it up; {lift:g} m would go down. Tell me a height above 0."
    if lift > MAX_LIFT:
        return MAX_LIFT, f"{lift:g} m is higher than I can lift it; I'll lift it {MAX_LIFT:g} m."
    return lift, None


@dataclass
class Built:
    """What one input teaches: parameters, who taught each, and what to say about it."""

    params: dict[Param, Any] = field(default_factory=dict)
    modalities: dict[Param, Modality] = field(default_factory=dict)
    replies: list[str] = field(default_factory=list)
    #: a reply already said why a reference was not used (no "I didn't understand" after it)
    explained: bool = False

    def add(self, p: Param, value: Any, modality: Modality) -> None:
        self.params[p] = value
        self.modalities[p] = modality


class ParameterBuilder:
    """Language slots fused with pointing, as the task model's parameters."""

    def __init__(self, scene: Scene, language: LanguageModel, where: WorldQueries) -> None:
        self.scene, self.language, self.where = scene, language, where

    def build(
        self,
        u: Understanding,
        gesture: Gesture | None,
        modality: Modality,
        state: TaskState,
        tcp: Callable[[], Pose],
    ) -> Built:
        """``tcp`` is asked only when the words name the arm's pose ("this is the grasp")."""
        out = Built()
        pointed = list(gesture.result.candidates) if gesture else []
        if u.refused:  # "open the box and put the duck in it": said, and the rest taught
            out.replies.append(refusal(u.refused, rest_taught=True))
        out.replies.extend(f"I don't know '{w}'." for w in _set_aside(u))
        self._object(u, pointed, modality, out)
        if u.carries and u.object is not None:
            base = u.object.text
            out.replies.append(
                f"I'll carry {base} with {u.carries} on it; I hold only {base}, so {u.carries} "
                "may slip off on the way."
            )
        on_dest = gesture.then if gesture is not None and gesture.then is not None else gesture
        dest_pointed = list(on_dest.result.candidates) if on_dest else []
        dest = self._destination(u.destination, on_dest, dest_pointed, state, out)
        if dest is not None:
            deictic = u.destination is not None and u.destination.deictic
            out.add(Param.D, dest, Modality.POINTING if deictic else modality)
        if u.release:
            out.add(Param.R, u.release, modality)
        if u.force is not None and u.force <= 0:
            out.replies.append(f"A grip of {u.force:g} N is no grip; tell me a force above 0 N.")
            out.explained = True
        elif u.force is not None:
            out.add(Param.F, float(min(u.force, MAX_FORCE)), modality)
            if u.force > MAX_FORCE:
                out.replies.append(f"The most I can grip with is {MAX_FORCE:.0f} N; I'll use that.")
        self._poses(u, state, modality, out)
        for p, v in u.preset.items():  # a move kept in an autosave: its values, not words
            if p not in out.params:
                out.add(p, v, modality)
        if u.pose_label:
            poses, said = self.current_pose_as(u.pose_label, state, tcp())
            out.replies.extend(said)
            for p, v in poses.items():
                out.add(p, v, modality)
        return out

    def move_values(self, u: Understanding) -> dict[Param, Any]:
        """What a move said but not yet taught would teach, as values (what an autosave keeps of
        it): its object, destination, release, force and poses, grounded in the world now. (A
        pose label, "this is the grasp", means the arm's pose when it is taught: not kept.)"""
        obj = u.object.best if u.object is not None else None
        state = TaskState(memory={Param.O: obj} if obj is not None else {})
        plain = replace(u, pose_label=None)
        return dict(self.build(plain, None, Modality.TYPED, state, lambda: Pose((0, 0, 0))).params)

    def _object(
        self, u: Understanding, pointed: list[tuple[str, float]], modality: Modality, out: Built
    ) -> None:
        if u.object is not None and u.object.counted is not None and not pointed:
            out.replies.append(replies.miscounted(*u.object.counted, self._kind(u.object)))
            out.explained = True
            return
        ids = self.ground(u.object, pointed, graspable=True)
        too_wide = [i for i in ids if not can_grasp(self.scene.twin(i))]
        if too_wide and len(too_wide) == len(ids):
            t = self.scene.twin(too_wide[0])
            out.replies.append(
                f"{replies.describe(self.scene, t.id).capitalize()} is {grasp_width(t) * 100:.0f} cm wide; "
                f"my gripper opens only {MAX_GRASP_WIDTH * 100:.0f} cm."
            )
            out.explained = True
            return
        ids = tuple(i for i in ids if i not in too_wide)
        if ids:
            deictic = u.object is not None and u.object.deictic
            value = model.Candidates(ids) if len(ids) > 1 else ids[0]
            out.add(Param.O, value, Modality.POINTING if deictic else modality)

    def _kind(self, ref: Reference) -> tuple[str, str]:
        """The things a count was about, singular and plural: "red cube", "red cubes"."""
        noun = self.scene.twin(ref.candidates[0]).name if ref.candidates else "thing"
        colours = " ".join(ref.description.colours) + " " if ref.description is not None else ""
        return (colours + noun).strip(), (colours + plurals(noun)[0]).strip()

    def _poses(self, u: Understanding, state: TaskState, modality: Modality, out: Built) -> None:
        """Approach side and lift height: poses relative to the object being taught."""
        given = out.params.get(Param.O)
        obj = given if isinstance(given, str) else state.memory.get(Param.O)
        lift, said = bounded_lift(u.lift)
        if said:
            out.replies.append(said)
            out.explained = True
        if not (u.approach or lift) or not isinstance(obj, str) or not self.scene.has(obj):
            return
        g = default_grasp(
            self.scene.twin(obj), u.approach or "above", self.scene.robot_base.position[:2]
        )
        if u.approach:
            out.add(Param.PRE, g.pregrasp, modality)
            out.add(Param.G, g.grasp, modality)
        grasp = out.params.get(Param.G) or model.value(state, Param.G) or g.grasp
        if lift:
            out.add(Param.POST, lifted(grasp, lift), modality)
        elif u.approach:
            out.add(Param.POST, g.postgrasp, modality)

    def ground(
        self, ref: Reference | None, pointed: list[tuple[str, float]], graspable: bool
    ) -> tuple[str, ...]:
        """Ranked twin ids for a reference: words fused with pointing, filtered by role.

        One id when the words are unambiguous; several (for Confirm, best first) when
        they are ambiguous; none when a deictic word has no gesture to fuse with.
        """
        if ref is None or (ref.deictic and not pointed):
            return ()
        ids = combine(ref, pointed, self.language) if pointed else ref.candidates
        keep = tuple(
            i for i in ids if self.scene.has(i) and self.scene.twin(i).graspable == graspable
        )
        if keep and not ref.ambiguous and not ref.deictic:
            return keep[:1]
        return keep

    def _destination(
        self,
        ref: Reference | None,
        gesture: Gesture | None,
        pointed: list[tuple[str, float]],
        state: TaskState,
        out: Built,
    ) -> Any:
        if ref is None:
            return None
        entry = self.language.relations.get(ref.beside[0]) if ref.beside is not None else None
        if ref.beside is not None and entry is not None and entry.below and not ref.deictic:
            return self._under(ref, entry, ref.beside[1], _object_of(out, state), out)
        if ref.candidates and ref.candidates[0] == PERSON:
            return PERSON
        if ref.deictic:
            return None if gesture is None else self._pointed_destination(gesture, pointed)
        ids = [i for i in ref.candidates if self.scene.has(i) and self.scene.twin(i).is_destination]
        if not ids:
            if ref.best is not None and self.scene.has(ref.best):  # "stack it on the blue cube"
                name = replies.describe(self.scene, ref.best)
                out.replies.append(
                    f"I can't stack things on {name}: I place them only on surfaces and into "
                    "containers."
                )
            return None
        view = self.language.robot_view if ref.robot_view else self.language.grounder
        if ref.part is not None and not ref.ambiguous:
            side = view.side_axis(ref.part)
            return self.where.part_spot(ids[0], ref.part, side, _object_of(out, state))
        beside = ref.beside
        if beside and self.scene.has(beside[1]) and self.scene.twin(ids[0]).surface:
            # "to the right of the radio": a free spot that side of it, on what it stands on
            landmarks = (beside[1], ref.between) if ref.between else (beside[1],)
            if entry is not None and entry.spot is not None and len(landmarks) == entry.arity:
                return entry.spot(self.where, ids[0], landmarks, _object_taught(state), view)
            return self.where.spot_beside(ids[0], beside[1], _object_taught(state))
        return model.Candidates(tuple(ids)) if ref.ambiguous and len(ids) > 1 else ids[0]

    def _under(
        self, ref: Reference, entry: Relation, landmark: str, obj: str | None, out: Built
    ) -> Any:
        """'under the bench': a spot on what is below it, or a reply saying there is no room."""
        surfaces = [i for i in ref.candidates if self.scene.has(i) and self.scene.twin(i).surface]
        spot = (
            entry.spot(self.where, surfaces[0], (landmark,), obj, self.language.grounder)
            if surfaces and self.scene.has(landmark) and entry.spot is not None
            else None
        )
        name = replies.describe(self.scene, landmark)
        if spot is None and self.scene.has(landmark):
            what = replies.describe(self.scene, obj) if obj else "anything"
            out.replies.append(f"There's no room under {name} for {what}.")
            out.explained = True
        elif spot is not None:  # said now, not only when "go" is refused
            out.replies.append(
                f"There's room under {name}, but I place from above, so {name} will be in my "
                "way when I run it."
            )
        return spot

    def _pointed_destination(self, gesture: Gesture, pointed: list[tuple[str, float]]) -> Any:
        dests = [i for i, _ in pointed if self.scene.has(i) and self.scene.twin(i).is_destination]
        hit = gesture.result.hit
        if dests and self.scene.twin(dests[0]).container:
            return dests[0]
        if hit is not None and self.scene.has(hit[0]) and self.scene.twin(hit[0]).surface:
            return self.where.surface_point(hit[0], hit[1])
        return dests[0] if dests else None

    def current_pose_as(
        self, label: str, state: TaskState, tcp: Pose
    ) -> tuple[dict[Param, Any], list[str]]:
        """'This is the pregrasp': the arm's current TCP pose, relative to the object."""
        if label == "destination":
            dest = self.where.destination_under(tcp)
            return ({} if dest is None else {Param.D: dest}), []
        obj = state.memory.get(Param.O)
        if not isinstance(obj, str):
            return {}, ["Tell me the object first; poses are kept relative to it."]
        frame = self.where.pose(obj).upright()
        return {Param(label): tcp.relative_to(frame)}, []


def _object_taught(state: TaskState) -> str | None:
    """The object in memory, else the one under confirmation."""
    obj = state.memory.get(Param.O)
    if isinstance(obj, str):
        return obj
    c = state.candidate
    if c is not None and c.param is Param.O:
        return twin_of(c.value)
    return None


def _object_of(out: Built, state: TaskState) -> str | None:
    """The object this input names, else the one already taught (or under confirmation)."""
    given = out.params.get(Param.O)
    if isinstance(given, str):
        return given
    if isinstance(given, model.Candidates):
        return twin_of(given)
    return _object_taught(state)


def _set_aside(u: Understanding) -> tuple[str, ...]:
    """Words read past in the references ("acme" in "the acme red cube"), to mention once."""
    words: list[str] = []
    for ref in (u.object, u.destination):
        if ref is not None and ref.description is not None:
            words += [w for w in ref.description.set_aside if w not in words]
    return tuple(words)
