"""The ``studio`` command: one subcommand per front end, each in the module that owns it.

Each subcommand module exposes ``add_arguments(parser)`` and ``run(args) -> int``;
they are imported only when used, so ``studio --help`` and ``studio parse`` do
not pay for pybullet or viser start-up.

Every error is one line on stderr, ``studio CMD: error: ...``, and bad input
exits 2 (the same as argparse's own usage errors): a subcommand returns
``fail(CMD, message)`` or raises :class:`CliError`, which ``main`` reports.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
import warnings


class CliError(Exception):
    """Bad input found deep in a subcommand: ``main`` prints it with ``fail`` and exits ``code``."""

    def __init__(self, message: str, code: int = 2) -> None:
        super().__init__(message)
        self.code = code


def fail(command: str, message: str, code: int = 2) -> int:
    """Print ``studio COMMAND: error: MESSAGE`` on stderr; return the exit code (2: bad input)."""
    print(f"studio {command}: error: {message}", file=sys.stderr, flush=True)
    return code


def warn(command: str, message: str) -> None:
    """Print ``studio COMMAND: warning: MESSAGE`` on stderr (the command goes on)."""
    print(f"studio {command}: warning: {message}", file=sys.stderr, flush=True)


#: name -> (module, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "serve": (
        "studio.cli.serve",
        "open the browser studio (teach by pointing, typing, confirming, guiding)",
    ),
    "pick": (
        "studio.cli.pick",
        "run one pick-and-place in the simulation and print the outcome as JSON",
    ),
    "run": (
        "studio.cli.run",
        "play a scripted session (JSON lines of events) without a browser",
    ),
    "parse": ("studio.cli.parse", "print how one utterance is understood, as JSON"),
    "replay": (
        "studio.cli.replay",
        "run a taught task file, or dry-run an exported URScript program, in the simulation",
    ),
    "export": (
        "studio.cli.export",
        "write a taught task as a URScript program for a real UR-10",
    ),
    "statechart": (
        "studio.cli.statechart",
        "write a taught task (or the whole task model) as an XState state chart",
    ),
    "report": (
        "studio.cli.report",
        "a study's measures from a folder of recordings, as CSV and an HTML page with plots",
    ),
    "joint": ("studio.cli.joint", "run the behavioral-dynamics joint-action experiment headless"),
    "robot": (
        "studio.cli.robot",
        "run the simulated robot as its own process behind an MQTT broker",
    ),
}


def add_task_scene_argument(p: argparse.ArgumentParser) -> None:
    """``--scene`` for a command that reads a taught file: the file names its own scene."""
    p.add_argument(
        "--scene",
        default=None,
        metavar="FILE",
        help="scene file, or a shipped scene's name (default: the scene the task names)",
    )


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="studio",
        description="Teach-in Studio: teach a UR-10 pick-and-place by pointing, talking, confirming and guiding.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text)
        if only is None or name == only:
            importlib.import_module(module_name).add_arguments(sp)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; a reader that closed the pipe ends it quietly, whatever the command."""
    try:
        try:
            code = _main(argv)
        finally:
            sys.stdout.flush()  # a pipe closed early shows here, not in the interpreter's exit
        return code
    except BrokenPipeError:
        return _closed_pipe()


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    chosen = next((a for a in argv if not a.startswith("-")), None)
    only = chosen if chosen in SUBCOMMANDS else None
    parser = build_parser(only="" if only is None else only)
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    warnings.simplefilter("default")
    module = importlib.import_module(SUBCOMMANDS[args.command][0])
    try:
        return int(module.run(args) or 0)
    except CliError as exc:
        return fail(args.command, str(exc), exc.code)
    except KeyboardInterrupt:
        return 130


def _closed_pipe() -> int:
    """The reader went away (``studio parse ... | head``): stop quietly, as a shell tool does
    (exit 141, 128 + SIGPIPE). stdout is pointed at /dev/null so the interpreter's own
    flush at exit has nothing left to fail on."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    os.close(devnull)
    return 141


if __name__ == "__main__":
    sys.exit(main())
