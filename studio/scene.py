"""Scenes and their digital twins: load, validate, look up by name.

A scene file (``teachin-scene/1``, schema in ``static/scene.schema.json``) lists
the things a person can point at and talk about. Everything downstream (the
simulation, the language vocabulary, the pointing resolver) is built from a
:class:`Scene`, never from a hard-coded default, so any work cell works.

A bad file raises :class:`SceneError` with one message naming the file, the twin
and the field; nothing is half-loaded.
"""

from __future__ import annotations

import hashlib
import json
import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from studio import jsonio, schemas
from studio.paths import SCENES_DIR, shipped_scenes
from studio.pose import Pose, vec3

FORMAT = "teachin-scene/1"
DEFAULT_SCENE = SCENES_DIR / "workbench.json"
#: Beyond this horizontal distance from the base the UR-10 cannot grasp from above.
UR10_GRASP_REACH = 1.15
_DEFAULT_SIZE = (0.05, 0.05, 0.05)
#: The most twins a scene may have. Pointing, grounding and the simulation scale with
#: the twins (1,000 twins took 63 s for one ``studio pick``; 10,000 did not finish in
#: 800 s), and no work cell a person teaches in holds more than a few dozen things.
MAX_TWINS = 500
#: The destination that is the person (a hand-over): a place in every scene, at ``person_position``.
PERSON = "person"
#: What a twin's ``mesh`` may name: meshes pybullet and trimesh read, or a URDF.
MESH_SUFFIXES = (".obj", ".stl", ".dae", ".urdf")


class SceneError(ValueError):
    """A scene file that cannot be loaded; the message says file, twin and field."""


@dataclass(frozen=True)
class Part:
    """A named place in or on a twin ("the lower drawer", "the left section", "the end"):
    a box in the twin's frame, so it moves with the twin. A part is a destination spot."""

    id: str
    name: str
    synonyms: tuple[str, ...] = ()
    center: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] = _DEFAULT_SIZE

    @property
    def nouns(self) -> tuple[str, ...]:
        return (self.name, *self.synonyms)


@dataclass(frozen=True)
class Twin:
    """A digital twin: something in the cell a person can refer to."""

    id: str
    name: str
    synonyms: tuple[str, ...] = ()
    color: str | None = None
    shape: str = "box"
    size: tuple[float, float, float] = _DEFAULT_SIZE
    mesh: str | None = None
    mesh_scale: float = 1.0
    mesh_rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    grasp_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    position: tuple[float, float, float] = (0.6, 0.0, 0.025)
    yaw: float = 0.0
    mass: float = 0.1
    graspable: bool = True
    container: bool = False
    surface: bool = False
    static: bool = False
    wall: float = 0.01
    #: every colour word of a twin of several colours ("black and red"); ``color`` is the first
    colors: tuple[str, ...] = ()
    parts: tuple[Part, ...] = ()
    #: a rack of shelves: its parts are boards, with two side panels (studio.geometry.shelving_parts)
    shelving: bool = False

    @property
    def nouns(self) -> tuple[str, ...]:
        """The head noun and its synonyms: every word a person may call it by."""
        return (self.name, *self.synonyms)

    @property
    def part_ids(self) -> tuple[str, ...]:
        return tuple(p.id for p in self.parts)

    def part(self, part_id: str) -> Part:
        for p in self.parts:
            if p.id == part_id:
                return p
        raise KeyError(part_id)

    @property
    def is_destination(self) -> bool:
        return self.container or self.surface

    @property
    def pose(self) -> Pose:
        return Pose.from_xyz_yaw(self.position, math.radians(self.yaw))

    @property
    def top_z(self) -> float:
        return self.position[2] + self.size[2] / 2.0


@dataclass(frozen=True)
class Scene:
    """A loaded scene. ``content_hash`` identifies it in taught-task files."""

    name: str
    twins: tuple[Twin, ...]
    robot_base: Pose = field(default_factory=lambda: Pose((0.0, 0.0, 0.0)))
    person_position: tuple[float, float, float] = (1.45, 0.0, 0.45)
    path: Path | None = None
    content_hash: str = ""
    description: str = ""

    def twin(self, twin_id: str) -> Twin:
        for t in self.twins:
            if t.id == twin_id:
                return t
        raise KeyError(twin_id)

    def has(self, twin_id: str) -> bool:
        return any(t.id == twin_id for t in self.twins)

    @property
    def ids(self) -> tuple[str, ...]:
        return tuple(t.id for t in self.twins)

    @property
    def graspable(self) -> tuple[Twin, ...]:
        return tuple(t for t in self.twins if t.graspable)

    @property
    def destinations(self) -> tuple[Twin, ...]:
        return tuple(t for t in self.twins if t.is_destination)

    def base_file_dir(self) -> Path:
        return self.path.parent if self.path else SCENES_DIR


def load_scene(path: str | Path | None = None) -> Scene:
    """Load and validate a scene file (the default work bench when ``path`` is None)."""
    path = scene_path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError(
            f"{path}: no such scene file (shipped scenes: {', '.join(shipped_scenes())})"
        ) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(f"{path}: cannot read the scene file ({exc})") from None
    try:
        data = jsonio.loads(text)
    except jsonio.JsonInputError as exc:
        raise SceneError(f"{path}: {exc}") from None
    return scene_from_dict(data, path=path)


def scene_path(path: str | Path | None) -> Path:
    """The file a ``--scene`` argument means: a path, else a shipped scene's bare name.

    ``kitchen`` (or ``kitchen.json``) that is not a file here names the shipped
    ``scenes/kitchen.json``; a path with a folder in it is always taken as given.
    """
    if path is None:
        return DEFAULT_SCENE
    path = Path(path)
    if path.exists() or len(path.parts) != 1:
        return path
    shipped = SCENES_DIR / (path.name if path.suffix == ".json" else f"{path.name}.json")
    return shipped if shipped.is_file() else path


def scene_from_dict(data: Any, path: Path | None = None) -> Scene:
    """Validate a parsed scene document and build the :class:`Scene`."""
    where = str(path) if path else "<scene>"
    _check_size(data, where)
    _validate_schema(data, where)
    twins = tuple(_twin_from_dict(t, where) for t in data["twins"])
    _check_unique_ids(twins, where)
    base_dir = path.parent if path else SCENES_DIR
    for t in twins:
        _check_mesh(t, base_dir, where)
    robot = data.get("robot", {})
    base = Pose.from_xyz_yaw(
        robot.get("position", [0.0, 0.0, 0.0]), math.radians(robot.get("yaw", 0.0))
    )
    person = vec3(data.get("person", {}).get("position", (1.45, 0.0, 0.45)))
    scene = Scene(
        name=data["name"],
        twins=twins,
        robot_base=base,
        person_position=person,
        path=path,
        content_hash=content_hash(data),
        description=data.get("description", ""),
    )
    _warn_out_of_reach(scene, where)
    return scene


def content_hash(data: Any) -> str:
    """sha256 of the canonical JSON of a scene document: same content, same hash."""
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"))
    return "sha256:" + hashlib.sha256(canonical.encode()).hexdigest()


def _check_size(data: Any, where: str) -> None:
    twins = data.get("twins") if isinstance(data, dict) else None
    if isinstance(twins, list) and len(twins) > MAX_TWINS:
        raise SceneError(
            f"{where}: field 'twins': {len(twins)} twins is more than the {MAX_TWINS} a scene "
            "may have"
        )


def _validate_schema(data: Any, where: str) -> None:
    found = schemas.problems(schemas.validator("scene"), data)
    if found:
        raise SceneError(
            f"{where}: {_describe_location(data, list(found[0].path))}: {found[0].reason}"
        )


def _describe_location(data: Any, path: list[Any]) -> str:
    """'twin 'red_cube', field 'size'' rather than a JSON pointer."""
    if len(path) >= 2 and path[0] == "twins" and isinstance(path[1], int):
        twin = data["twins"][path[1]]
        label = (
            f"twin '{twin['id']}'"
            if isinstance(twin, dict) and _printable_id(twin.get("id"))
            else f"twin #{path[1] + 1}"
        )
        rest = path[2:]
        return f"{label}, field '{rest[0]}'" if rest else label
    return schemas.dotted(tuple(path))


def _printable_id(value: Any) -> bool:
    """An id fit to be named in a one-line message (a bad one is named by its number)."""
    return isinstance(value, str) and value.isprintable() and len(value) <= 64


def _twin_from_dict(d: dict[str, Any], where: str) -> Twin:
    container = bool(d.get("container", False))
    shelving = bool(d.get("shelving", False))
    surface = bool(d.get("surface", shelving))
    shape = d.get("shape", "mesh" if "mesh" in d else "box")
    size = vec3(d.get("size", _DEFAULT_SIZE))  # the schema checked: three numbers
    if "position" in d:
        position = vec3(d["position"])
    else:
        position = (0.6, 0.0, size[2] / 2.0)
    colors = _colors(d.get("color"))
    if shape == "mesh" and "mesh" not in d:
        raise SceneError(f"{where}: twin '{d['id']}', field 'mesh': shape 'mesh' needs a mesh file")
    if shelving and (shape != "box" or container or not d.get("parts")):
        raise SceneError(
            f"{where}: twin '{d['id']}', field 'shelving': a rack of shelves is a box-shaped "
            "surface (not a container) whose parts are its boards; give at least one part"
        )
    return Twin(
        id=d["id"],
        name=" ".join(d["name"].lower().split()),
        synonyms=tuple(" ".join(s.lower().split()) for s in d.get("synonyms", [])),
        color=colors[0] if colors else None,
        colors=colors,
        shape=shape,
        size=size,
        mesh=d.get("mesh"),
        mesh_scale=float(d.get("mesh_scale", 1.0)),
        mesh_rpy=vec3(d.get("mesh_rpy", (0.0, 0.0, 0.0))),
        grasp_offset=vec3(d.get("grasp_offset", (0.0, 0.0, 0.0))),
        position=position,
        yaw=float(d.get("yaw", 0.0)),
        mass=float(d.get("mass", _default_mass(shape, size))),
        graspable=bool(d.get("graspable", not (container or surface))),
        container=container,
        surface=surface,
        static=bool(d.get("static", container or surface)),
        wall=float(d.get("wall", 0.01)),
        parts=_parts(d.get("parts", []), d["id"], where),
        shelving=shelving,
    )


def _colors(value: str | list[str] | None) -> tuple[str, ...]:
    """A colour word or a list of them (schema-checked), lower-cased."""
    if value is None:
        return ()
    words = [value] if isinstance(value, str) else value
    return tuple(" ".join(w.lower().split()) for w in words)


def _parts(items: list[dict[str, Any]], twin_id: str, where: str) -> tuple[Part, ...]:
    parts = tuple(
        Part(
            id=p["id"],
            name=" ".join(p["name"].lower().split()),
            synonyms=tuple(" ".join(s.lower().split()) for s in p.get("synonyms", [])),
            center=vec3(p["center"]),
            size=vec3(p["size"]),
        )
        for p in items
    )
    ids = [p.id for p in parts]
    for pid in ids:
        if ids.count(pid) > 1:
            raise SceneError(f"{where}: twin '{twin_id}', field 'parts': duplicate part id '{pid}'")
    return parts


def _default_mass(shape: str, size: tuple[float, ...]) -> float:
    """Plastic-like density (~400 kg/m3), kept within what a gripper can hold."""
    volume = size[0] * size[1] * size[2]
    if shape == "cylinder":
        volume *= math.pi / 4
    elif shape == "sphere":
        volume *= math.pi / 6
    return float(min(1.0, max(0.02, 400.0 * volume)))


def _check_unique_ids(twins: tuple[Twin, ...], where: str) -> None:
    seen: set[str] = set()
    for t in twins:
        if t.id in seen:
            raise SceneError(
                f"{where}: twin '{t.id}', field 'id': duplicate id (ids must be unique)"
            )
        seen.add(t.id)


def _check_mesh(t: Twin, base_dir: Path, where: str) -> None:
    """A mesh (or URDF) inside the scene's folder or pybullet_data, and nothing else.

    A scene is a document people share: its ``mesh`` must not make the studio read
    ``/etc/passwd`` or ``../../secrets.obj`` (it reached pybullet and ended in a
    traceback). A URDF's own mesh files are held to the same folders.
    """
    if t.shape != "mesh" or t.mesh is None:
        return
    here = f"{where}: twin '{t.id}', field 'mesh'"
    if Path(t.mesh).is_absolute():
        raise SceneError(f"{here}: '{t.mesh}' must be relative to the scene's folder")
    if not t.mesh.lower().endswith(MESH_SUFFIXES):
        raise SceneError(f"{here}: '{t.mesh}' must be a {', '.join(MESH_SUFFIXES)} file")
    found = resolve_mesh(t.mesh, base_dir)
    if found is None:
        raise SceneError(
            f"{here}: file '{t.mesh}' not found in the scene's folder or in pybullet_data"
        )
    if found.suffix.lower() == ".urdf":
        _check_urdf_meshes(found, base_dir, here)


def _mesh_roots(base_dir: Path) -> tuple[Path, ...]:
    import pybullet_data

    return (base_dir.resolve(), Path(pybullet_data.getDataPath()).resolve())


def resolve_mesh(name: str, base_dir: Path) -> Path | None:
    """A mesh path relative to the scene file, else from pybullet_data; never outside both."""
    if Path(name).is_absolute():
        return None
    for root in _mesh_roots(base_dir):
        candidate = (root / name).resolve()
        if candidate.is_file() and candidate.is_relative_to(root):
            return candidate
    return None


def _check_urdf_meshes(urdf: Path, base_dir: Path, here: str) -> None:
    """Every ``<mesh filename>`` of a URDF resolves inside the allowed folders."""
    import xml.etree.ElementTree as ET

    try:
        tree = ET.parse(urdf)
    except (ET.ParseError, OSError) as exc:
        raise SceneError(f"{here}: '{urdf.name}' is not a readable URDF ({exc})") from None
    roots = _mesh_roots(base_dir)
    for mesh in tree.iter("mesh"):
        name = mesh.get("filename", "")
        target = (urdf.parent / name).resolve()
        if name.startswith(("package://", "file://")) or Path(name).is_absolute():
            raise SceneError(f"{here}: '{urdf.name}' names mesh '{name}' outside its folder")
        if not any(target.is_relative_to(r) for r in roots):
            raise SceneError(f"{here}: '{urdf.name}' names mesh '{name}' outside its folder")


def _warn_out_of_reach(scene: Scene, where: str) -> None:
    base = scene.robot_base.position
    for t in scene.twins:
        if t.is_destination and t.surface and t.size[0] > 0.5:
            continue  # a large surface such as the table is partly reachable by nature
        d = math.hypot(t.position[0] - base[0], t.position[1] - base[1])
        if d > UR10_GRASP_REACH:
            warnings.warn(
                f"{where}: twin '{t.id}' is {d:.2f} m from the robot, beyond its reach",
                stacklevel=3,
            )
