"""Capture what native (C++) libraries print on file descriptor 2.

urdfdom, assimp and hpp-fcl report problems by printing several lines to the process's
stderr before pinocchio raises; those lines would break the one-line-error rule. Inside
``captured_stderr()`` fd 2 goes to a temporary file; the text is available afterwards as
``capture.text`` so a caller can quote (an excerpt of) its first line.

API::

    with captured_stderr() as capture:
        pin.buildModelFromXML(xml)
    capture.first_line()   # e.g. "Unable to parse component [nan] to a double ..."
"""

from __future__ import annotations

import contextlib
import os
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass

__all__ = ["NativeOutput", "captured_stderr"]


@dataclass
class NativeOutput:
    """Text a native library wrote to stderr while captured."""

    text: str = ""

    def first_line(self) -> str:
        """The first non-empty line with its ``Error:`` label dropped, or ``""``."""
        for line in self.text.splitlines():
            line = line.strip().removeprefix("Error:").strip()
            if line:
                return line
        return ""


@contextlib.contextmanager
def captured_stderr() -> Iterator[NativeOutput]:
    """Redirect fd 2 to a temporary file for the duration of the block."""
    output = NativeOutput()
    try:
        sys.stderr.flush()
    except (OSError, ValueError):
        pass
    saved = os.dup(2)
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield output
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            output.text = sink.read(64 * 1024).decode("utf-8", "replace")
