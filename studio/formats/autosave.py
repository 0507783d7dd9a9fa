"""``teachin-autosave/1``: what a studio session has taught so far, kept on disk.

The studio writes it after every change and reads it back with ``--autosave``:
the task being taught (the values in S_m and who taught each), the tasks
finished before it and, while a program is taught, its steps taught so far and the moves
said but not yet taught (``pending_moves``, each as the values it is to teach). Versioned, with a schema (static/autosave.schema.json), so
a file from another program or another scene is refused with a clear message
instead of being read as an empty session. Files from before the format was
versioned (``{"memory", "provenance", "completed_tasks"}``) are still read.
"""

from __future__ import annotations

import fcntl
import json
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from studio import jsonio, schemas
from studio.formats.taskfile import Provenance, SurfacePoint, decode_value, encode_value
from studio.scene import Scene
from studio.task import model
from studio.task.model import Param

FORMAT = "teachin-autosave/1"
_LEGACY_KEYS = frozenset(("memory", "provenance", "completed_tasks"))


class AutosaveError(ValueError):
    """The file is not an autosave this studio can resume (says which file and why)."""


@dataclass
class Autosaved:
    """A session's teaching as the file holds it."""

    memory: dict[Param, Any] = field(default_factory=dict)
    provenance: dict[Param, Provenance] = field(default_factory=dict)
    completed_tasks: list[dict[str, Any]] = field(default_factory=list)
    #: a program's steps taught before the task being taught (teachin-task/1 documents)
    program_steps: list[dict[str, Any]] = field(default_factory=list)
    #: a program's moves said but not yet taught, in order
    pending_moves: list[KeptMove] = field(default_factory=list)
    #: the pending moves are "all the cubes", whose list the person had not yet confirmed
    list_unconfirmed: bool = False
    #: saved while a program ran: ``{"step": k, "steps": n}``, step k of n on the robot. The
    #: steps from k on are then ``program_steps`` and the task in ``memory``; those before k
    #: are in ``completed_tasks``. A restart resumes at step k, saying so, running nothing.
    interrupted: dict[str, int] | None = None

    def to_json(self, scene: Scene) -> dict[str, Any]:
        steps: dict[str, Any] = (
            {"program_steps": list(self.program_steps)} if self.program_steps else {}
        )
        if self.pending_moves:
            steps["pending_moves"] = [m.to_json() for m in self.pending_moves]
        if self.list_unconfirmed and self.pending_moves:
            steps["list_unconfirmed"] = True
        if self.interrupted is not None:
            steps["interrupted"] = dict(self.interrupted)
        return {
            "format": FORMAT,
            "scene": {"name": scene.name, "hash": scene.content_hash},
            "saved_at": datetime.now(UTC).isoformat(timespec="seconds").replace("+00:00", "Z"),
            "memory": {p.value: encode_value(p, v) for p, v in self.memory.items()},
            "provenance": {p.value: prov.to_json() for p, prov in self.provenance.items()},
            "completed_tasks": list(self.completed_tasks),
            **steps,
        }


@dataclass(frozen=True)
class KeptMove:
    """A move said but not yet taught, kept as the values it is to teach (its object, its
    destination, release, force...): words would need the utterance around them to be read
    again ("and the blue one in the tray"). A value still to choose among several twins (an
    ambiguous object) is kept as its ``candidates``."""

    values: Mapping[Param, Any] = field(default_factory=dict)
    candidates: Mapping[Param, tuple[str, ...]] = field(default_factory=dict)
    listed: bool = False  # one of "all the cubes"

    @classmethod
    def of(cls, values: Mapping[Param, Any], listed: bool) -> KeptMove:
        plain = {p: v for p, v in values.items() if not isinstance(v, model.Candidates)}
        several = {p: v.values for p, v in values.items() if isinstance(v, model.Candidates)}
        return cls(plain, several, listed)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "values": {p.value: encode_value(p, v) for p, v in self.values.items()}
        }
        if self.candidates:
            out["candidates"] = {p.value: list(ids) for p, ids in self.candidates.items()}
        return {**out, "listed": self.listed}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> KeptMove:
        values = {Param(k): decode_value(Param(k), v) for k, v in data["values"].items()}
        several = {Param(k): tuple(v) for k, v in data.get("candidates", {}).items()}
        return cls(values, several, bool(data.get("listed", False)))

    def usable(self, scene: Scene) -> KeptMove:
        """The move without what no longer fits the scene (a twin removed since)."""
        several = {
            p: ids
            for p, ids in self.candidates.items()
            if all(_usable(p, i, scene) for i in ids) and ids
        }
        return KeptMove(usable_memory(self.values, scene), several, self.listed)


def usable_memory(memory: Mapping[Param, Any], scene: Scene) -> dict[Param, Any]:
    """The values that still make sense in this scene (an object that is still graspable,
    a destination that is still one); the rest is dropped, not guessed at."""
    return {p: v for p, v in memory.items() if _usable(p, v, scene)}


def _usable(p: Param, v: Any, scene: Scene) -> bool:
    if p is Param.O:
        return isinstance(v, str) and scene.has(v) and scene.twin(v).graspable
    if p is Param.D:
        twin = v.twin if isinstance(v, SurfacePoint) else v
        return v == "person" or (
            isinstance(twin, str) and scene.has(twin) and scene.twin(twin).is_destination
        )
    return v is not None


class AutosaveLock:
    """One studio's exclusive hold on an autosave file: ``flock`` on ``.NAME.lock`` beside it.

    Two studios writing one autosave would each replace the other's teaching with
    their own. The lock is the kernel's, so it goes with the process: a studio
    killed with SIGKILL leaves no stale lock behind for the next one to trip on.
    """

    def __init__(self, path: Path, fd: int) -> None:
        self.path = path
        self._fd = fd

    @staticmethod
    def lock_file(path: Path) -> Path:
        return path.with_name(f".{path.name}.lock")

    @classmethod
    def acquire(cls, path: str | Path) -> AutosaveLock | None:
        """The hold on ``path``, or None while another process has it (never blocks)."""
        path = Path(path)
        fd = os.open(cls.lock_file(path), os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        return cls(path, fd)

    def release(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)  # closing the descriptor drops the flock
            self._fd = -1


def safe_file_stem(name: str) -> str:
    """A name (a scene's, say) as one file-name component: no folders, no leading dots.

    ``x/../../../escaped`` becomes ``x_.._.._.._escaped``: a derived path stays in its folder.
    """
    stem = re.sub(r"[^A-Za-z0-9_.-]", "_", name)[:80].lstrip(".")
    return stem or "scene"


def write_autosave(path: str | Path, saved: Autosaved, scene: Scene) -> None:
    """Write atomically under a unique temporary name: a crash or a second writer loses nothing."""
    jsonio.write_atomic(path, json.dumps(saved.to_json(scene), indent=2, allow_nan=False))


def read_autosave(path: str | Path, scene: Scene) -> Autosaved:
    """The teaching kept in ``path`` for ``scene``; :class:`AutosaveError` if it is not one."""
    path = Path(path)
    try:
        data = jsonio.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise AutosaveError(f"{path}: cannot read it ({exc.__class__.__name__}: {exc})") from None
    except jsonio.JsonInputError as exc:
        raise AutosaveError(f"{path}: {exc}") from None
    return autosave_from_json(data, scene, str(path))


def autosave_from_json(data: Any, scene: Scene, where: str = "<autosave>") -> Autosaved:
    if isinstance(data, Mapping) and "format" not in data and _LEGACY_KEYS <= set(data):
        data = {"format": FORMAT, "scene": {"name": scene.name, "hash": scene.content_hash}, **data}
    if isinstance(data, Mapping) and data.get("format") != FORMAT:
        got = data.get("format")
        raise AutosaveError(f"{where}: not a {FORMAT} file (its format is {json.dumps(got)})")
    problem = schemas.first_problem(schemas.validator("autosave"), data)
    if problem is not None:
        raise AutosaveError(f"{where}: {schemas.dotted(problem.path)}: {problem.reason}")
    if data["scene"]["name"] != scene.name:
        raise AutosaveError(
            f"{where}: taught in scene '{data['scene']['name']}', not '{scene.name}'"
        )
    try:
        memory = {Param(k): decode_value(Param(k), v) for k, v in data["memory"].items()}
        prov = {Param(k): Provenance.from_json(v) for k, v in data["provenance"].items()}
        pending = [KeptMove.from_json(m) for m in data.get("pending_moves", [])]
    except (ValueError, KeyError, TypeError) as exc:
        raise AutosaveError(f"{where}: {exc}") from None
    return Autosaved(
        memory,
        {p: v for p, v in prov.items() if p in memory},
        list(data["completed_tasks"]),
        list(data.get("program_steps", [])),
        pending,
        bool(data.get("list_unconfirmed", False)),
        data.get("interrupted"),
    )
