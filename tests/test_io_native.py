"""ssmcheck.io.native.captured_stderr: C++ diagnostics on fd 2 are captured, not printed."""

from __future__ import annotations

import os

from ssmcheck.io.native import captured_stderr


def test_text_written_to_fd_2_is_captured_and_fd_2_restored(capfd) -> None:
    """Bytes written straight to fd 2 (as urdfdom does) land in the capture, not on stderr;
    afterwards fd 2 works as before."""
    with captured_stderr() as native:
        os.write(2, b"Error:   Unable to parse [nan]\n         at line 105 in pose.cpp\n")
    assert native.first_line() == "Unable to parse [nan]"
    assert "pose.cpp" in native.text
    os.write(2, b"after\n")
    assert capfd.readouterr().err == "after\n"


def test_nothing_written_gives_an_empty_first_line() -> None:
    """No output: ``first_line()`` is empty, so callers fall back to the exception text."""
    with captured_stderr() as native:
        pass
    assert native.first_line() == "" and native.text == ""
