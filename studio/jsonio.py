"""One JSON reader for every document the studio accepts from outside, and one safe writer.

Scenes, task files, autosaves, ``studio run`` script lines, MQTT payloads and
command-line numbers all come through :func:`loads`, so every format refuses the
same things in the same words, once, before any schema or field is looked at:

- ``NaN``, ``Infinity`` and ``-Infinity`` (Python's ``json`` accepts them; they
  are not JSON, and jsonschema counts NaN as a number that passes ``0 < F <= 200``);
- numbers beyond :data:`MAX_MAGNITUDE` (``1e400`` parses to infinity; ``1e308``
  overflows the first sum it is in);
- integers longer than :data:`MAX_INT_DIGITS` digits (Python refuses to convert
  beyond 4,300 digits with a ``ValueError``; long before that, ``float()`` of one
  raises ``OverflowError``);
- nesting deeper than :data:`MAX_DEPTH` (100,000 levels is a ``RecursionError``).

Each refusal is one :class:`JsonInputError`: a ``ValueError`` whose text is a
single line a person can act on.

Every file the studio writes goes through :func:`write_atomic`: a unique temporary
file beside the target, renamed over it, so a crash or a second writer never
leaves half a file (and two writers never share a temporary name).
"""

from __future__ import annotations

import json
import math
import os
import stat
import tempfile
from pathlib import Path
from typing import Any

#: Largest magnitude of any number in an input document. Metres, newtons, seconds,
#: radians and degrees of a work cell are all far below it; a Unix time stamp
#: (about 1.8e9) and a message counter are below it too.
MAX_MAGNITUDE = 1e12
#: Longest integer literal accepted (1e12 has 13 digits).
MAX_INT_DIGITS = 15
#: Deepest nesting of arrays and objects accepted (the formats need at most 6).
MAX_DEPTH = 32


_LIMIT = f"{MAX_MAGNITUDE:.0e}".replace("e+", "e")


class JsonInputError(ValueError):
    """A document that is not JSON the studio accepts; ``str()`` is one line.

    ``reason`` is the why alone; ``line`` and ``column`` say where, when known.
    """

    def __init__(self, reason: str, line: int | None = None, column: int | None = None) -> None:
        self.reason = reason
        self.line = line
        self.column = column
        super().__init__(self.describe())

    def describe(self, with_position: bool = True) -> str:
        """``not valid JSON (line 2, column 12: Expecting value)`` or ``... (NaN is not a number)``."""
        if with_position and self.line is not None:
            return f"not valid JSON (line {self.line}, column {self.column}: {self.reason})"
        return f"not valid JSON ({self.reason})"


def loads(text: str | bytes | bytearray) -> Any:
    """Parse ``text`` with the limits above; raises :class:`JsonInputError`."""
    try:
        data = json.loads(text, parse_constant=_refuse_constant, parse_float=_float, parse_int=_int)
    except json.JSONDecodeError as exc:
        raise JsonInputError(exc.msg, exc.lineno, exc.colno) from None
    except RecursionError:
        raise JsonInputError(f"nested deeper than {MAX_DEPTH} levels") from None
    except UnicodeDecodeError as exc:
        raise JsonInputError(f"not UTF-8 text ({exc.reason})") from None
    if depth(data) > MAX_DEPTH:
        raise JsonInputError(f"nested deeper than {MAX_DEPTH} levels")
    return data


def depth(data: Any) -> int:
    """How deeply arrays and objects nest in ``data`` (a scalar is 0), without recursion."""
    deepest = 0
    stack: list[tuple[Any, int]] = [(data, 0)]
    while stack:
        item, level = stack.pop()
        if isinstance(item, dict):
            children: Any = item.values()
        elif isinstance(item, list):
            children = item
        else:
            continue
        deepest = max(deepest, level + 1)
        if deepest > MAX_DEPTH:
            return deepest
        stack.extend((child, level + 1) for child in children)
    return deepest


def finite_number(value: float) -> bool:
    """Finite and within :data:`MAX_MAGNITUDE` (the bound every input number must keep)."""
    return math.isfinite(value) and abs(value) <= MAX_MAGNITUDE


def parse_number(text: str) -> float:
    """A number typed on a command line (``--move cube=0.5,0.1``), held to the same limits.

    Raises :class:`ValueError` with a one-line reason.
    """
    text = text.strip()
    digits = text.lstrip("+-")
    if digits.isdigit() and len(digits) > MAX_INT_DIGITS:
        raise ValueError(f"{text[:20]}... is too long a number")
    value = float(text)
    if not finite_number(value):
        raise ValueError(f"{text[:20]} is not a finite number within ±{_LIMIT}")
    return value


def _refuse_constant(name: str) -> float:
    raise JsonInputError(f"{name} is not a number")


def _float(text: str) -> float:
    value = float(text)
    if not finite_number(value):
        raise JsonInputError(f"number {text[:20]} is beyond ±{_LIMIT}")
    return value


def _int(text: str) -> int:
    digits = text.lstrip("-")
    if len(digits) > MAX_INT_DIGITS:
        raise JsonInputError(f"an integer of {len(digits)} digits (at most {MAX_INT_DIGITS})")
    value = int(text)
    if abs(value) > MAX_MAGNITUDE:
        raise JsonInputError(f"number {text} is beyond ±{_LIMIT}")
    return value


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` in one step (see the module docstring); ``OSError`` if not."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


class InputFileError(ValueError):
    """A file the studio will not read (not a regular file, or too large); one line."""


def read_bounded(path: str | Path, limit: int) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes.

    Opened without blocking and checked on the open descriptor, so a FIFO named
    like a recording cannot hang the reader, a symlink to ``/dev/zero`` cannot
    fill memory, and nothing changes between the check and the read.
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise InputFileError(f"{path}: cannot open ({exc.strerror})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise InputFileError(f"{path}: not a regular file")
        if info.st_size > limit:
            raise InputFileError(f"{path}: {info.st_size} bytes is more than the {limit} allowed")
        with os.fdopen(os.dup(fd), "rb") as f:
            data = f.read(limit + 1)
    finally:
        os.close(fd)
    if len(data) > limit:
        raise InputFileError(f"{path}: more than the {limit} bytes allowed")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputFileError(f"{path}: not UTF-8 text ({exc.reason})") from None
