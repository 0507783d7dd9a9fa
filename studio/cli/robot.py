"""``studio robot``: the simulated UR-10 cell as its own process, served over MQTT.

It runs until Ctrl-C or SIGTERM, and a broker that is down is no reason to
exit: the robot says so once and keeps retrying, as a cell controller started
before its broker should.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from collections.abc import Callable
from pathlib import Path
from types import FrameType
from typing import TYPE_CHECKING

from studio.cli import fail
from studio.cli.cells import add_robot_arguments
from studio.remote.link import BrokerAuth, refused_message
from studio.remote.protocol import check_cell_name, parse_broker_url

if TYPE_CHECKING:
    from studio.remote.server import RobotServer


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Options of ``studio robot``."""
    parser.add_argument(
        "--broker",
        required=True,
        metavar="mqtt://HOST:PORT",
        help="the MQTT broker, e.g. mqtt://127.0.0.1:1883",
    )
    parser.add_argument(
        "--cell",
        required=True,
        metavar="NAME",
        help="the work cell's name: topics are teachin/v1/NAME/...",
    )
    parser.add_argument(
        "--scene",
        type=Path,
        metavar="FILE",
        help="scene file, or a shipped scene's name such as kitchen (default: workbench)",
    )
    parser.add_argument(
        "--time-scale",
        type=float,
        default=1.0,
        metavar="X",
        help="run the simulation X times faster than real time (default 1)",
    )
    parser.add_argument("--quiet", action="store_true", help="log warnings only")
    add_robot_arguments(parser, remote=False)


def run(args: argparse.Namespace) -> int:
    try:
        parse_broker_url(args.broker)
        BrokerAuth.from_env()
        check_cell_name(args.cell)
    except ValueError as exc:
        return fail("robot", str(exc))
    if not args.time_scale > 0:
        return fail("robot", "--time-scale must be greater than 0")
    logging.basicConfig(
        level=logging.WARNING if args.quiet else logging.INFO,
        format="%(asctime)s %(levelname)s %(message)s",
        stream=sys.stderr,
    )
    server = _make_server(args)
    if server is None:
        return 2
    signal.signal(signal.SIGTERM, _stop_on_signal(server))
    print(
        f"robot for cell '{args.cell}' on {args.broker} (session {server.session}); Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    if server.refused is not None:  # the same line and exit code as studio run
        return fail("robot", refused_message(args.broker, server.refused))
    return 0


def _make_server(args: argparse.Namespace) -> RobotServer | None:
    """The simulated robot for the scene, or None after printing why the scene is bad.

    pybullet is imported here, not at the top, so ``studio --help`` stays quick."""
    from studio.cli.cells import CellError, robot_cell
    from studio.remote.ledger import default_ledger_path
    from studio.remote.server import RobotServer
    from studio.scene import SceneError, load_scene

    try:
        scene = load_scene(args.scene)
    except (SceneError, OSError) as exc:
        fail("robot", str(exc))
        return None
    from studio.motion.kernels import prepare

    prepare()
    try:
        cell = robot_cell(args, scene)
    except CellError as exc:
        fail("robot", str(exc))
        return None
    info = {"name": scene.name, "hash": scene.content_hash}
    twins = [t.id for t in scene.twins]
    fixed = [t.id for t in scene.twins if t.static]
    return RobotServer(
        cell,
        args.broker,
        args.cell,
        twins,
        fixed=fixed,
        time_scale=args.time_scale,
        scene_info=info,
        ledger=default_ledger_path(args.cell),
    )


def _stop_on_signal(server: RobotServer) -> Callable[[int, FrameType | None], None]:
    """SIGTERM ends the loop the same way Ctrl-C does: OFFLINE published, then exit."""

    def handler(_signum: int, _frame: FrameType | None) -> None:
        server.stop()

    return handler
