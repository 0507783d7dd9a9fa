"""Taught tasks as files: ``teachin-task/1``, schema in ``static/task.schema.json``.

A :class:`TaughtTask` is what a teaching session leaves behind: the scene it was
taught in, every parameter's value and how each value came to be (its
:class:`Provenance`: modality and time). It converts to and from the task
model's memory, so a file can be replayed and a session can be saved.

Importing checks the file against the schema and then against the scene (the
object must exist and be graspable, the destination must be a container or a
surface or ``"person"``). Every problem becomes one line naming file, field and
reason, collected into one :class:`TaskFileError`; nothing is half-loaded. A
different scene hash is only a :class:`TaskFileWarning` when every id still
resolves: objects moving about the cell is what object-relative poses are for.
"""

from __future__ import annotations

import json
import math
import re
import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import UTC, datetime
from enum import StrEnum
from pathlib import Path
from types import MappingProxyType
from typing import Any

from studio import jsonio, schemas
from studio.geometry import SurfacePoint
from studio.grasp import default_force, default_grasp
from studio.paths import OutsideError, confined_scene
from studio.pose import Pose, vec3
from studio.scene import PERSON, Scene, SceneError, Twin, load_scene
from studio.task.model import ORDER, Defaults, Param, TaskState, from_memory, value

FORMAT = "teachin-task/1"
#: Destination value for handing the object over to the person.
POSE_PARAMS = (Param.PRE, Param.G, Param.POST)
#: How far (metres) a surface point may lie beyond its twin's footprint (pointing is not exact).
POINT_TOLERANCE = 0.02


class Modality(StrEnum):
    """How a parameter was taught; ``default`` = from the object's descriptor, ``import`` = from a file."""

    SPEECH = "speech"
    TYPED = "typed"
    POINTING = "pointing"
    CONFIRMATION = "confirmation"
    GUIDING = "guiding"
    DEFAULT = "default"
    IMPORT = "import"


class TaskFileError(ValueError):
    """A task file that cannot be loaded; ``problems`` holds one 'file: field: why' line each."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = list(problems)
        super().__init__("\n".join(self.problems))


class TaskFileWarning(UserWarning):
    """A task that loads, but not quite as taught (another scene version, another scene name)."""


@dataclass(frozen=True)
class Provenance:
    """Which modality taught a value, and when: seconds into the session and ISO wall time."""

    modality: Modality
    session_s: float | None = None
    time: str | None = None

    @staticmethod
    def now(modality: Modality | str, session_s: float | None = None) -> Provenance:
        wall = datetime.now(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")
        return Provenance(Modality(modality), session_s, wall)

    def to_json(self) -> dict[str, Any]:
        return {"modality": str(self.modality), "session_s": self.session_s, "time": self.time}

    @staticmethod
    def from_json(data: Mapping[str, Any]) -> Provenance:
        return Provenance(Modality(data["modality"]), data.get("session_s"), data.get("time"))


@dataclass(frozen=True)
class TaughtTask:
    """A taught task: all seven values (O a twin id; Pre, G, Post object-relative :class:`Pose`;
    F newtons; D a twin id, :class:`SurfacePoint` or ``"person"``; R ``"drop"``/``"place"``)
    and each value's provenance. Values are kept in their file precision, so that export
    then import gives back an equal task."""

    scene_name: str
    scene_hash: str
    values: Mapping[Param, Any]
    provenance: Mapping[Param, Provenance]
    description: str = ""

    def __post_init__(self) -> None:
        values = {
            Param(p): decode_value(Param(p), encode_value(Param(p), v))
            for p, v in self.values.items()
        }
        object.__setattr__(self, "values", MappingProxyType(values))
        object.__setattr__(
            self, "provenance", MappingProxyType({Param(p): v for p, v in self.provenance.items()})
        )

    def taught(self, p: Param) -> bool:
        return self.provenance[p].modality is not Modality.DEFAULT

    def to_memory(self) -> dict[Param, Any]:
        """S_m of the task model: the taught values (defaults are derived again from the scene)."""
        return {p: v for p, v in self.values.items() if self.taught(p)}

    def to_state(self, scene: Scene) -> TaskState:
        """A model state ready to execute in ``scene`` (O and D count as confirmed)."""
        return from_memory(self.to_memory(), descriptor_defaults(scene))

    @staticmethod
    def from_state(
        state: TaskState,
        scene: Scene,
        provenance: Mapping[Param, Provenance],
        description: str = "",
    ) -> TaughtTask:
        """Save a session: values from S_m or the defaults; a value without a provenance is a
        ``default`` if it is the default, else ``import`` (its origin is unknown)."""
        values = {p: value(state, p) for p in ORDER}
        absent = [p.value for p, v in values.items() if v is None]
        if absent:
            raise ValueError(f"the task is not taught yet: no {', '.join(absent)}")
        prov = {p: provenance.get(p) or _unknown(state, p) for p in ORDER}
        return TaughtTask(scene.name, scene.content_hash, values, prov, description)

    def to_json(self) -> dict[str, Any]:
        data: dict[str, Any] = {"format": FORMAT}
        if self.description:
            data["description"] = self.description
        data["scene"] = {"name": self.scene_name, "hash": self.scene_hash}
        data["parameters"] = {
            p.value: {
                "value": encode_value(p, self.values[p]),
                "provenance": self.provenance[p].to_json(),
            }
            for p in ORDER
            if p in self.values
        }
        return data


def _unknown(state: TaskState, p: Param) -> Provenance:
    is_default = p not in state.memory or state.defaults.get(p) == state.memory[p]
    return Provenance(Modality.DEFAULT if is_default else Modality.IMPORT)


def encode_value(p: Param, v: Any) -> Any:
    """A parameter's value as the file writes it (poses as Pose JSON, numbers rounded to 1 µm)."""
    if p in POSE_PARAMS:
        return v.to_json()
    if p is Param.F:
        return round(float(v), 6)
    if isinstance(v, SurfacePoint):
        return {"twin": v.twin, "point": [round(float(c), 6) for c in v.point]}
    return v


def decode_value(p: Param, v: Any) -> Any:
    """A parameter value as the file holds it, back in memory form (the inverse of encode_value)."""
    if p in POSE_PARAMS:
        return Pose.from_json(v)
    if p is Param.F:
        return float(v)
    if p is Param.D and isinstance(v, Mapping):
        return SurfacePoint(v["twin"], vec3(v["point"]))
    return v


def descriptor_defaults(scene: Scene) -> Defaults:
    """The model's ``defaults_for``: Pre, G, Post and F from the object's descriptor (studio.grasp)."""

    def defaults(obj: Any) -> Mapping[Param, Any]:
        if not isinstance(obj, str) or not scene.has(obj):
            return {}
        twin = scene.twin(obj)
        poses = default_grasp(twin)
        return {
            Param.PRE: poses.pregrasp,
            Param.G: poses.grasp,
            Param.POST: poses.postgrasp,
            Param.F: default_force(twin),
        }

    return defaults


# --- files --------------------------------------------------------------------------------------


def dump_task(task: TaughtTask) -> str:
    """Indented JSON with number arrays on one line, so a pose reads as two short lines."""
    text = json.dumps(task.to_json(), indent=2)
    return _NUMBER_ARRAY.sub(lambda m: "[" + " ".join(m.group(1).split()) + "]", text) + "\n"


_NUMBER_ARRAY = re.compile(r"\[\s*([-0-9.eE+,\s]+?)\s*\]")


def save_task(task: TaughtTask, path: str | Path) -> None:
    jsonio.write_atomic(path, dump_task(task))


def load_task(path: str | Path, scene: Scene | None = None) -> TaughtTask:
    """Read, validate and build a task; ``scene`` defaults to ``scenes/<its scene name>.json``."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise TaskFileError([f"{path}: no such task file"]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TaskFileError([f"{path}: cannot read the task file ({exc})"]) from None
    try:
        data = jsonio.loads(text)
    except jsonio.JsonInputError as exc:
        raise TaskFileError([f"{path}: {exc}"]) from None
    return task_from_json(data, scene, where=str(path))


def task_from_json(data: Any, scene: Scene | None = None, where: str = "<task>") -> TaughtTask:
    """Validate a parsed task document against the schema, then against the scene."""
    problems = [f"{where}: {loc}: {why}" for loc, why in _schema_problems(data)]
    if problems:
        raise TaskFileError(problems)
    if scene is None:
        scene = _scene_named(data["scene"]["name"], where)
    problems = [f"{where}: {loc}: {why}" for loc, why in _scene_problems(data["parameters"], scene)]
    if problems:
        raise TaskFileError(problems)
    _warn_other_scene(data["scene"], scene, where)
    return _build(data, scene)


def _scene_named(name: str, where: str) -> Scene:
    """The shipped scene a task file names; a name is never a path (``../../x`` is refused)."""
    try:
        path = confined_scene(name)
    except OutsideError as exc:
        raise TaskFileError([f"{where}: field 'scene.name': {exc}"]) from None
    try:
        return load_scene(path)
    except SceneError as exc:
        raise TaskFileError([f"{where}: field 'scene.name': {exc}"]) from None


def _build(data: Mapping[str, Any], scene: Scene) -> TaughtTask:
    """The task with every parameter; those the file leaves out get descriptor defaults."""
    entries = data["parameters"]
    values = {Param(k): decode_value(Param(k), e["value"]) for k, e in entries.items()}
    prov = {
        Param(k): Provenance.from_json(e.get("provenance", {"modality": "import"}))
        for k, e in entries.items()
    }
    state = from_memory(values, descriptor_defaults(scene))
    for p in ORDER:
        if p not in values:
            values[p] = value(state, p)
            prov[p] = Provenance(Modality.DEFAULT)
    return TaughtTask(
        data["scene"]["name"], data["scene"]["hash"], values, prov, data.get("description", "")
    )


def _warn_other_scene(declared: Mapping[str, str], scene: Scene, where: str) -> None:
    if declared["name"] != scene.name:
        warnings.warn(
            f"{where}: taught in scene '{declared['name']}', loaded into '{scene.name}' (all ids resolve)",
            TaskFileWarning,
            stacklevel=3,
        )
    elif declared["hash"] != scene.content_hash:
        warnings.warn(
            f"{where}: scene '{scene.name}' changed since the task was taught (hash differs; all ids resolve)",
            TaskFileWarning,
            stacklevel=3,
        )


# --- checks -------------------------------------------------------------------------------------


def _schema_problems(data: Any) -> list[tuple[str, str]]:
    found = schemas.problems(schemas.validator("task"), data, _TASK_REASONS)
    return [(schemas.dotted(p.path), p.reason) for p in found]


_DESTINATION_SHAPES = 'a twin id, "person", or {"twin": ID, "point": [x, y, z]}'
_TASK_REASONS = {
    "oneOf": "must be " + _DESTINATION_SHAPES.replace("{", "{{").replace("}", "}}") + ", got {got}"
}


def _scene_problems(entries: Mapping[str, Any], scene: Scene) -> list[tuple[str, str]]:
    problems = _object_problems(entries["object"]["value"], scene)
    problems += _destination_problems(entries["destination"]["value"], scene)
    for p in POSE_PARAMS:
        if p.value in entries:
            try:
                Pose.from_json(entries[p.value]["value"])
            except ValueError as exc:
                problems.append((f"field 'parameters.{p.value}.value'", str(exc)))
    return problems


def _object_problems(obj: str, scene: Scene) -> list[tuple[str, str]]:
    loc = "field 'parameters.object.value'"
    if not scene.has(obj):
        return [(loc, f"no twin '{obj}' in scene '{scene.name}' (it has {', '.join(scene.ids)})")]
    if not scene.twin(obj).graspable:
        return [(loc, f"twin '{obj}' is not graspable")]
    return []


def _destination_problems(dest: Any, scene: Scene) -> list[tuple[str, str]]:
    loc = "field 'parameters.destination.value'"
    if dest == PERSON:
        return []
    twin_id = dest["twin"] if isinstance(dest, Mapping) else dest
    if isinstance(dest, Mapping):
        loc = "field 'parameters.destination.value.twin'"
    if not scene.has(twin_id):
        return [
            (loc, f"no twin '{twin_id}' in scene '{scene.name}' (it has {', '.join(scene.ids)})")
        ]
    twin = scene.twin(twin_id)
    if not twin.is_destination:
        return [(loc, f"twin '{twin_id}' is neither a container nor a surface")]
    if isinstance(dest, Mapping) and not _on_footprint(twin, dest["point"]):
        half = f"±{twin.size[0] / 2:.3f} × ±{twin.size[1] / 2:.3f} m"
        return [
            (
                "field 'parameters.destination.value.point'",
                f"point {dest['point']} is off '{twin_id}' ({half} in its frame)",
            )
        ]
    return []


def _on_footprint(twin: Twin, point: list[float]) -> bool:
    return all(math.fabs(point[i]) <= twin.size[i] / 2 + POINT_TOLERANCE for i in (0, 1))
