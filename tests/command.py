"""Running ``studio`` commands from the tests: in-process through ``main(argv)``, or as a process.

In-process is the default: the command's logic, exit code and one-line errors are the
same, without 2–3 s of imports in a fresh interpreter for every call. A subprocess is for
the tests where the process itself is under test: what reaches the terminal from C
libraries (pybullet's banner), exit on a signal, a server's start-up, a wheel install.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Ran:
    """What a command did: the fields tests read of a ``subprocess.CompletedProcess``."""

    args: tuple[str, ...]
    returncode: int
    stdout: str
    stderr: str


@contextlib.contextmanager
def _environment(env: Mapping[str, str] | None) -> Iterator[None]:
    if not env:
        yield
        return
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def studio(
    *argv: str,
    cwd: Path | str | None = None,
    env: Mapping[str, str] | None = None,
    stdin: str = "",
    timeout: float | None = None,  # noqa: ARG001 - the same call as subprocess_studio's
) -> Ran:
    """``studio ARGV`` run by ``studio.cli.main`` in this process, its streams captured."""
    from studio.cli import main

    out, err = io.TextIOWrapper(io.BytesIO(), encoding="utf-8"), io.StringIO()
    code: int | str | None
    with contextlib.ExitStack() as stack:
        stack.enter_context(_environment(env))
        if cwd is not None:
            stack.enter_context(contextlib.chdir(cwd))
        stack.enter_context(contextlib.redirect_stdout(out))
        stack.enter_context(contextlib.redirect_stderr(err))
        saved_stdin = sys.stdin
        sys.stdin = io.StringIO(stdin)
        try:
            code = main(list(argv))
        except SystemExit as exc:  # argparse's usage errors and --help
            code = exc.code
        finally:
            sys.stdin = saved_stdin
    out.flush()
    stdout = out.buffer.getvalue().decode("utf-8")  # type: ignore[attr-defined]
    rc = code if isinstance(code, int) else (0 if code is None else 1)
    return Ran(tuple(argv), rc, stdout, err.getvalue())


def subprocess_studio(
    *argv: str,
    cwd: Path | str | None = None,
    env: Mapping[str, str] | None = None,
    stdin: str = "",
    timeout: float = 240,
) -> subprocess.CompletedProcess[str]:
    """``python -m studio.cli ARGV`` as its own process: where the process is under test."""
    full_env = {**os.environ, "PYTHONPATH": str(REPO), **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *argv],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=full_env,
        input=stdin,
        timeout=timeout,
    )
