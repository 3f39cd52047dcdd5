"""Short, sanitised excerpts of user text for error messages and reports.

A message may quote at most the offending field of a user's file, never a whole line: at most
:data:`EXCERPT_CHARS` printable characters, control and format characters (newlines, escape
sequences, bidi overrides) shown as ``\\xNN``/``\\uNNNN`` escapes, and rich-console markup
brackets escaped, so neither the terminal nor a report can be steered by a file's content.

API::

    excerpt("abc\\x1b[31m...") -> "'abc\\\\x1b[31m…'"   # quoted, ≤ 40 printable chars
    sanitize(text) -> text with control characters escaped (no length cap), one line
"""

from __future__ import annotations

import unicodedata

__all__ = ["EXCERPT_CHARS", "excerpt", "sanitize"]

EXCERPT_CHARS = 40  # printable characters of a user's file an error message may quote


def _escape(char: str) -> str:
    code = ord(char)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def sanitize(text: object) -> str:
    """``text`` on one line with every control/format/separator character escaped."""
    out = []
    for char in str(text):
        category = unicodedata.category(char)
        if char == " " or not (category.startswith("C") or category in ("Zl", "Zp")):
            out.append(char)
        else:
            out.append(_escape(char))
    return "".join(out)


def excerpt(value: object, limit: int = EXCERPT_CHARS, *, quote: bool = True) -> str:
    """``value`` quoted (unless ``quote=False``), cut to ``limit`` characters (then ``…``),
    sanitised.

    Cutting happens before escaping, so at most ``limit`` characters of the user's text
    appear; escapes only make them visible.
    """
    text = str(value)
    cut = len(text) > limit
    shown = sanitize(text[:limit]).replace("[", "\\[")
    shown += "…" if cut else ""
    return f"'{shown}'" if quote else shown
