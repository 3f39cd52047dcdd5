"""ssmcheck.io.excerpt: at most 40 printable characters of a user's file, one line (issue 11)."""

from __future__ import annotations

from ssmcheck.errors import InputError
from ssmcheck.io.excerpt import EXCERPT_CHARS, excerpt, sanitize


def test_long_text_is_cut_to_forty_characters() -> None:
    """100 characters give the first 40, quoted, then an ellipsis."""
    assert EXCERPT_CHARS == 40
    assert excerpt("a" * 100) == "'" + "a" * 40 + "…'"
    assert excerpt("short") == "'short'"
    assert excerpt("short", quote=False) == "short"


def test_control_characters_are_escaped_after_cutting() -> None:
    """ESC, newline, bidi override and NUL become visible escapes; the cut counts raw
    characters, so escapes never let more of the text through."""
    assert sanitize("a\x1b[31mb\nc\u202ed\x00") == "a\\x1b[31mb\\x0ac\\u202ed\\x00"
    assert excerpt("\n" * 50) == "'" + "\\x0a" * 40 + "…'"


def test_rich_markup_brackets_are_escaped() -> None:
    """``[red]`` in an excerpt cannot become rich markup."""
    assert excerpt("[red]x") == "'\\[red]x'"


def test_input_error_is_always_one_line_with_a_short_field() -> None:
    """Newlines in any part are escaped; a field longer than 40 characters is cut."""
    error = InputError("bad\nvalue", file="a\nb.csv", field="f" * 100, fix="do\rthis")
    text = str(error)
    assert "\n" not in text and "\r" not in text
    assert text == f"a\\x0ab.csv: {'f' * 40}…: bad\\x0avalue (do\\x0dthis)"
