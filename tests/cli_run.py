"""Running ``python -m ssmcheck`` in a subprocess for exit-code tests (shared helper)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

IDENTITY_PLACEMENT = "unit: m\nrotation: {rpy_deg: [0, 0, 0]}\ntranslation: [0, 0, 0]\n"


def ssmcheck(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``ssmcheck ARGS`` in a fresh interpreter (text output captured)."""
    return subprocess.run(
        [sys.executable, "-m", "ssmcheck", *args], capture_output=True, text=True, timeout=timeout
    )


def assert_one_line_exit_2(proc: subprocess.CompletedProcess, *needles: str) -> None:
    """Exit 2, one line on stderr containing every needle, no traceback."""
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    for needle in needles:
        assert needle in proc.stderr, (needle, proc.stderr)


def identity_placement(folder: Path) -> Path:
    """A placement file that leaves the recording where it is (metres)."""
    path = folder / "placement.yaml"
    path.write_text(IDENTITY_PLACEMENT)
    return path
