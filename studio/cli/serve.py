"""``studio serve``: open the browser studio on a scene and print its URL.

It listens on 127.0.0.1 unless ``--host`` says otherwise: viser's own default is
every interface with no login, which is not what a person expects of a local
tool. A taken port moves on to the next free one (and says so), unless ``--port``
was given explicitly: then it is an error, exit code 2, because a script that
asked for a port must not silently get another.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import io
import os
import signal
import socket
import threading
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING, Any

from studio.cli.cells import add_robot_arguments

if TYPE_CHECKING:
    from studio.formats.autosave import AutosaveLock
    from studio.formats.recording import Recorder
    from studio.robot import Cell
    from studio.scene import Scene
    from studio.ui.origin_guard import OriginPolicy

from studio.cli import fail, warn

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8080
PORT_TRIES = 100
MAX_PORT = 65535
#: Default autosave slots per scene: a second studio on one scene takes the next one.
AUTOSAVE_SLOTS = 20


class PortError(RuntimeError):
    """No port to listen on (the explicit one is taken, or none near the default is free)."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--scene",
        metavar="FILE",
        help="scene file, or a shipped scene's name such as kitchen (default: workbench)",
    )
    parser.add_argument(
        "--host",
        default=DEFAULT_HOST,
        help=f"interface to listen on (default {DEFAULT_HOST}; 0.0.0.0 for all)",
    )
    parser.add_argument(
        "--port",
        type=int,
        default=None,
        help=f"port (default {DEFAULT_PORT}, or the next free one)",
    )
    parser.add_argument(
        "--autosave",
        metavar="FILE",
        type=Path,
        default=None,
        help="keep the taught task in FILE after every change, and resume from it if it exists",
    )
    parser.add_argument(
        "--allow-origin",
        action="append",
        default=[],
        metavar="ORIGIN",
        help="also accept browser connections from this web origin, e.g. http://proxy:9000 "
        "(repeatable; by default only the studio's own page may connect: docs/security.md)",
    )
    record = parser.add_mutually_exclusive_group()
    record.add_argument(
        "--record",
        metavar="DIR",
        type=Path,
        default=None,
        help="record each session as a teachin-recording/1 file in DIR "
        "(default: recordings/ in the studio's data folder)",
    )
    record.add_argument("--no-record", action="store_true", help="do not record the session")
    parser.add_argument("--participant", default=None, help="participant label for the recording")
    parser.add_argument("--condition", default=None, help="study condition label for the recording")
    add_robot_arguments(parser)


def check_host(host: str) -> None:
    """``--host`` must be an address of this machine (or 0.0.0.0 / :: for all of them)."""
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except socket.gaierror as exc:
        raise PortError(
            f"--host {host!r}: not an address or a known host name ({exc.strerror})"
        ) from None
    family, _, _, _, addr = infos[0]
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        try:
            sock.bind((addr[0], 0))
        except OSError as exc:
            if exc.errno == errno.EADDRNOTAVAIL:
                raise PortError(
                    f"--host {host}: not an address of this machine "
                    "(use 127.0.0.1, 0.0.0.0 for all interfaces, or one of its own addresses)"
                ) from None
            raise PortError(f"--host {host}: cannot listen there ({exc.strerror})") from None


def port_free(host: str, port: int) -> bool:
    """Whether ``host:port`` can be bound right now, checked the way the server binds it.

    With ``SO_REUSEADDR``, as asyncio's server sets it: a port whose last connections
    are in TIME-WAIT (for about a minute after a studio stopped) is free to the server,
    so it must be free to the probe too, or a restart right after Ctrl-C would be
    refused or moved to another port, leaving the person's open tab dead.
    """
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError:
            return False
    return True


def check_port(port: int | None) -> None:
    if port is not None and not 0 <= port <= MAX_PORT:
        raise PortError(f"--port {port}: must be from 0 to {MAX_PORT} (0: let the system choose)")


def choose_port(host: str, requested: int | None) -> int:
    """The requested port if free; else (only when none was requested) the next free one."""
    check_port(requested)
    check_host(host)
    if requested is not None:
        if requested != 0 and not port_free(host, requested):
            raise PortError(
                f"port {requested} on {host} is already in use; choose another with --port"
            )
        return requested
    for port in range(DEFAULT_PORT, DEFAULT_PORT + PORT_TRIES):
        if port_free(host, port):
            return port
    raise PortError(f"no free port in {DEFAULT_PORT}-{DEFAULT_PORT + PORT_TRIES - 1} on {host}")


def data_folder() -> Path:
    """The studio's own folder (autosaves, recordings): never the working directory."""
    return Path(os.environ.get("TEACHIN_CACHE", Path.home() / ".cache" / "teachin-studio"))


def default_autosave(scene_name: str, slot: int = 1) -> Path:
    """Where the taught task is kept when ``--autosave`` is not given (never the working directory).

    The scene's name becomes one file-name component (``safe_file_stem``): a name
    such as ``x/../../../escaped`` cannot put the file outside the cache folder.
    Slot 1 is ``autosave-SCENE.json``; slot n > 1 is ``autosave-SCENE-n.json``.
    """
    from studio.formats.autosave import safe_file_stem

    suffix = "" if slot == 1 else f"-{slot}"
    return data_folder() / f"autosave-{safe_file_stem(scene_name)}{suffix}.json"


class ClaimedAutosave:
    """The autosave file this studio holds (locked), and whether to resume from it."""

    def __init__(self, path: Path, lock: AutosaveLock, resume: bool) -> None:
        self.path, self.lock, self.resume = path, lock, resume


def claim_autosave(given: Path | None, scene: Scene) -> ClaimedAutosave:
    """Lock the autosave this studio will write; :class:`AutosaveClaimError` if it cannot.

    ``--autosave PATH``: that file, resumed if it exists (a file that is not an
    autosave of this scene is refused, never overwritten); another studio holding it is
    an error. Without it: the first default slot of the scene no other studio holds,
    resumed if it holds this scene's teaching (a plain restart, even after SIGKILL,
    carries on with what was taught); a slot whose file is not a readable autosave
    is left as it is and the next slot is used.
    """
    from studio.formats.autosave import AutosaveError, read_autosave

    if given is not None:
        if given.is_dir():
            raise AutosaveClaimError(f"--autosave {given}: is a folder, not a file")
        try:
            given.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise AutosaveClaimError(
                f"--autosave {given}: cannot make its folder ({exc.strerror})"
            ) from None
        if given.exists():
            read_autosave(given, scene)  # raises AutosaveError: refused, left untouched
        lock = _lock(given)
        if lock is None:
            raise AutosaveClaimError(f"--autosave {given}: another studio is autosaving to it")
        return ClaimedAutosave(given, lock, given.exists())
    try:
        data_folder().mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise AutosaveClaimError(f"cannot make {data_folder()} ({exc.strerror})") from None
    for slot in range(1, AUTOSAVE_SLOTS + 1):
        path = default_autosave(scene.name, slot)
        lock = _lock(path)
        if lock is None:
            continue
        if not path.exists():
            return ClaimedAutosave(path, lock, False)
        try:
            read_autosave(path, scene)
        except AutosaveError as exc:
            warn("serve", f"{exc}; leaving it as it is")
            lock.release()
            continue
        return ClaimedAutosave(path, lock, True)
    raise AutosaveClaimError(
        f"all {AUTOSAVE_SLOTS} autosave slots of scene '{scene.name}' in {data_folder()} are "
        "in use; give one with --autosave FILE"
    )


def _lock(path: Path) -> AutosaveLock | None:
    from studio.formats.autosave import AutosaveLock

    try:
        return AutosaveLock.acquire(path)
    except OSError as exc:
        raise AutosaveClaimError(f"cannot autosave to {path} ({exc.strerror})") from None


class AutosaveClaimError(ValueError):
    """No autosave file this studio may write."""


def recording_folder(args: argparse.Namespace) -> Path | None:
    """``--record DIR``, else the data folder's recordings/; None with ``--no-record``."""
    if args.no_record:
        return None
    return args.record or data_folder() / "recordings"


def new_recorder(
    folder: Path, scene: Scene, args: argparse.Namespace, resumed: dict[str, Any] | None
) -> Recorder:
    """A new recording file in ``folder`` (old ones are kept), its header written.

    A session resumed from an autosave starts with that teaching: the header keeps
    it (``resumed``, a teachin-autosave/1 document) so ``studio run`` starts there too.
    """
    from studio import __version__
    from studio.formats.recording import Recorder, header

    robot = "remote" if args.broker else args.robot
    first = header(
        scene.name,
        scene.content_hash,
        None if scene.path is None else str(Path(scene.path).resolve()),
        __version__,
        robot,
        participant=args.participant,
        condition=args.condition,
    )
    if resumed is not None:
        first["recording"]["resumed"] = resumed
    return Recorder(folder, first)


def url_for(host: str, port: int) -> str:
    """The address to open: a wildcard host is reached on loopback, an IPv6 one in brackets."""
    shown = {"0.0.0.0": "127.0.0.1", "": "127.0.0.1", "::": "::1"}.get(host, host)
    return f"http://[{shown}]:{port}" if ":" in shown else f"http://{shown}:{port}"


def run(args: argparse.Namespace) -> int:
    from studio.scene import SceneError, load_scene
    from studio.ui.origin_guard import OriginPolicy

    try:
        scene = load_scene(args.scene)
        port = choose_port(args.host, args.port)
        policy = OriginPolicy.for_server(args.host, args.allow_origin)
    except (SceneError, PortError, ValueError) as exc:
        return fail("serve", str(exc))
    if args.port is None and port != DEFAULT_PORT:
        print(f"port {DEFAULT_PORT} is taken; using {port}", flush=True)
    from studio.cli.cells import CellError, build_cell
    from studio.motion.kernels import prepare

    # the numba kernels compile (once, about 30 s) while the page loads, not at the first Confirm
    threading.Thread(target=prepare, name="prepare-kernels", daemon=True).start()
    try:
        cell = build_cell(args, scene)
    except CellError as exc:
        return fail("serve", str(exc))
    return serve(
        scene,
        cell,
        args.host,
        port,
        args.autosave,
        args.port is not None,
        policy,
        record=(recording_folder(args), args),
    )


def serve(
    scene: Scene,
    cell: Cell,
    host: str,
    port: int,
    autosave: Path | None,
    explicit_port: bool,
    policy: OriginPolicy,
    record: tuple[Path | None, argparse.Namespace] | None = None,
) -> int:
    """Start the session, server and studio (both modes); block until Ctrl-C."""
    import viser

    from studio.engine.session import Session
    from studio.formats.autosave import AutosaveError
    from studio.kinematic import kinematic_cell
    from studio.ui.modes import build_studio
    from studio.ui.origin_guard import guarding

    session = Session(scene, cell, ghost_cell=kinematic_cell)
    try:
        claimed = claim_autosave(autosave, scene)
        if claimed.resume:
            session.load_autosave(claimed.path)
    except (AutosaveError, AutosaveClaimError) as exc:
        cell.close()
        return fail("serve", str(exc))
    path = claimed.path
    if claimed.resume and (session.state.memory or session.completed_tasks):
        print(f"resumed the taught task from {path}", flush=True)
    # viser 1.x prints its own banner box (with the URL) even when not verbose: our
    # one URL line below replaces it.
    with contextlib.redirect_stdout(io.StringIO()), guarding(policy):
        server = viser.ViserServer(host=host, port=port, verbose=False)
    if explicit_port and port != 0 and server.get_port() != port:
        server.stop()
        claimed.lock.release()
        return fail("serve", f"port {port} on {host} is already in use")
    folder, flags = record if record is not None else (None, None)
    try:
        resumed = session.docs.autosaved().to_json(scene) if claimed.resume else None
        recorder = (
            None
            if folder is None or flags is None
            else new_recorder(folder, scene, flags, resumed=resumed)
        )
    except OSError as exc:
        server.stop()
        cell.close()
        claimed.lock.release()
        return fail("serve", f"cannot record into {folder}: {exc}")
    app, joint, _ = build_studio(session, server, autosave=path, recorder=recorder)
    app.start()
    print(f"Teach-in Studio ({scene.name}) at {url_for(host, server.get_port())}", flush=True)
    print(f"autosaving the taught task to {path} (resume with --autosave {path})", flush=True)
    if recorder is not None:
        print(f"recording this session to {recorder.path} (off with --no-record)", flush=True)
    # a plain `kill` ends the session cleanly too (the recording gets its outcome line)
    signal.signal(signal.SIGTERM, _interrupt)
    try:
        threading.Event().wait()
    except KeyboardInterrupt:
        pass
    finally:
        joint.close()
        app.close()
        server.stop()
        claimed.lock.release()
    return 0


def _interrupt(signum: int, frame: FrameType | None) -> None:
    raise KeyboardInterrupt
