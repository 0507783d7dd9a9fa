"""Free text made safe for a URScript comment line: the one gate every name passes.

A URScript comment ends at the end of its line, and what follows a line break is code
the controller runs with full privileges (``socket_open``, ``set_digital_out``, ...).
So every piece of text that did not come from the exporter itself (a scene's or a
task's name, a twin id, a file name, a label built from them) goes through
:func:`comment_safe` before it is written, whatever the schemas already refused: a
line break, any other control or format character, and every Unicode line or paragraph
separator become a visible escape (``\\n``, ``\\u2028``), and the text is bounded.
"""

from __future__ import annotations

#: Longest text one comment carries (the rest is cut, with an ellipsis).
COMMENT_LIMIT = 160


def comment_safe(text: str, limit: int = COMMENT_LIMIT) -> str:
    """``text`` on one printable line: every non-printable character escaped, at most
    ``limit`` characters (then ``…``). Printable text passes unchanged."""
    out = "".join(ch if ch.isprintable() else _escape(ch) for ch in str(text))
    return out if len(out) <= limit else out[: limit - 1] + "…"


def _escape(ch: str) -> str:
    """A visible, printable spelling of one non-printable character."""
    return ch.encode("unicode_escape").decode("ascii")


def comment(text: str, limit: int = COMMENT_LIMIT) -> str:
    """A whole comment: ``# `` and the safe text."""
    return "# " + comment_safe(text, limit)
