"""The rich console every command prints through: never wrapped or padded off a terminal.

Off a terminal (a CI log, a pipe, a file) rich would wrap at 80 columns and break summary
lines and table cells; :func:`make_console` gives such output a width no line reaches and soft
wrapping instead. On a terminal it is rich's own console (width, colour, ``NO_COLOR``).
"""

from __future__ import annotations

from rich.console import Console

__all__ = ["UNWRAPPED_WIDTH", "make_console"]

UNWRAPPED_WIDTH = 1000  # [characters] off a terminal: wide enough that no line wraps


def make_console(*, stderr: bool = False) -> Console:
    """A console for stdout (or stderr) that, off a terminal, never wraps or pads lines."""
    console = Console(stderr=stderr)
    if console.is_terminal:
        return console
    return Console(stderr=stderr, width=UNWRAPPED_WIDTH, soft_wrap=True)
