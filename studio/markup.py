"""Text into viser markdown: the one door through which data reaches the page.

viser renders ``gui.add_markdown`` with raw HTML and no sanitising, so a scene
name such as ``<iframe srcdoc="<script>…">`` runs script in the studio's own
origin (past the Origin guard) and a ``<style>`` can hide every button, Stop
included. Every piece of data shown in a markdown handle (scene and twin
names, colours, parts, prompts, the transcript, task values, study labels,
file names, messages) goes through :func:`text`; the markdown around it is the
studio's own.

:func:`text` makes a string inert in one pass, character by character, so no
escape can be undone by the next: HTML's ``&``, ``<`` and ``>`` become named
entities (with no tag there is no attribute to quote), every punctuation mark that opens markdown inline syntax (GFM tables,
math, links, emphasis, code spans, headings) gets CommonMark's backslash escape, and
control characters (newlines included) become spaces, so a value stays on the
line it was put on.
"""

from __future__ import annotations

from typing import Any

_ENTITIES = {"&": "&amp;", "<": "&lt;", ">": "&gt;"}
#: the punctuation that opens markdown inline syntax wherever it stands: emphasis, code
#: spans, links and images (``[``), GFM tables and strike-through, math, headings.
#: ``_`` is escaped only at a word's edge (inside a word, ``red_cube``, it opens nothing).
_MARKDOWN = frozenset("\\`*[]|~$#")
#: the longest value shown in one place: a scene's text cannot fill the page
MAX_SHOWN = 2000


def _one(ch: str, before: str, after: str) -> str:
    if ch in _ENTITIES:
        return _ENTITIES[ch]
    if ch in _MARKDOWN or (ch == "_" and not (before.isalnum() and after.isalnum())):
        return "\\" + ch
    if ch < " " or "\x7f" <= ch <= "\x9f" or ch in "\u2028\u2029":
        return " "
    return ch


def text(value: Any, limit: int = MAX_SHOWN) -> str:
    """``value`` (any object, shown as ``str``) as literal text inside viser markdown:
    no HTML, no markdown syntax, one line, at most ``limit`` characters of the original."""
    raw = str(value)
    if len(raw) > limit:
        raw = raw[: limit - 1] + "…"
    padded = f" {raw} "
    return "".join(_one(padded[i], padded[i - 1], padded[i + 1]) for i in range(1, len(raw) + 1))
