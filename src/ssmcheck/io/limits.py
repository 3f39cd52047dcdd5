"""Size and work limits for every reader, and bounded reads of user files.

Inputs of ``ssmcheck gate`` come from untrusted pull requests (SECURITY.md), so every read is
bounded: a file larger than its limit is refused (exit 2) before it is read, and at most
``limit + 1`` bytes are ever read (``/proc`` files report size 0 and FIFOs have none).

Each limit has a default and is configurable through an environment variable
``SSMCHECK_LIMIT_<NAME>`` (e.g. ``SSMCHECK_LIMIT_HUMAN=512M``); sizes accept the suffixes
``k``, ``M``, ``G`` (powers of 1024). Limits are read from the environment at each use, so the
CI job — not the pull request — sets them.

API::

    limit("human")                                 -> int      # bytes (or count)
    read_bytes(path, "trajectory", error=TrajectoryError, what="trajectory file") -> bytes
    read_text(path, "human", error=HumanTraceError, what="human trace") -> str
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from ssmcheck.errors import InputError

__all__ = ["LIMITS", "check_work", "env_name", "limit", "read_bytes", "read_text"]

_KIB = 1024
_MIB = 1024 * _KIB

#: name -> (default, unit, what it bounds). Sizes in bytes, counts in items, times in s.
LIMITS: dict[str, tuple[int, str, str]] = {
    "yaml": (4 * _MIB, "bytes", "project, cell, skeleton, transform, joint-limit YAML file"),
    "trajectory": (4 * _MIB, "bytes", "trajectory YAML file"),
    "trajectory_csv": (64 * _MIB, "bytes", "timed trajectory CSV file"),
    "human": (256 * _MIB, "bytes", "human trace file (canonical CSV or Vicon export)"),
    "urdf": (16 * _MIB, "bytes", "URDF file"),
    # 4x the largest collision mesh in example-robot-data (romeo's hands, 3.7 MiB)
    "mesh": (16 * _MIB, "bytes", "one collision mesh file referenced by a URDF"),
    "run": (1024 * _MIB, "bytes", "run file (Parquet)"),
    "json": (64 * _MIB, "bytes", "baseline or capsule-cache JSON file"),
    "glob_matches": (10_000, "files", "files one project glob may match"),
    "vicon_gap": (6000, "frames", "frame numbers one gap of a Vicon export may skip"),
    "sim_time": (3600, "s", "simulated time of one closed-loop run (its timeout)"),
    "sim_steps": (1_000_000, "steps", "control periods of one closed-loop run"),
}

_SUFFIXES = {"k": _KIB, "m": _MIB, "g": 1024 * _MIB}


def env_name(name: str) -> str:
    """The environment variable that overrides limit ``name``."""
    return f"SSMCHECK_LIMIT_{name.upper()}"


def limit(name: str) -> int:
    """The current value of limit ``name`` (default, or the environment override).

    Raises:
        InputError: the override is not a positive integer (with an optional k/M/G suffix).
    """
    default = LIMITS[name][0]
    text = os.environ.get(env_name(name), "").strip()
    if not text:
        return default
    scale = _SUFFIXES.get(text[-1].lower(), 1)
    digits = text[:-1] if scale != 1 else text
    if not digits.isdigit() or int(digits) <= 0:
        raise InputError(
            "not a positive integer",
            field=env_name(name),
            fix="give e.g. 1000, 64M or 2G",
        )
    return int(digits) * scale


def check_work(
    kind: str,
    amount: float,
    *,
    error: type[InputError] = InputError,
    problem: str,
    file: str | Path | None = None,
    field: str | None = None,
    fix: str,
) -> None:
    """Refuse work (``amount`` in the unit of limit ``kind``) above the limit, before doing it.

    The message is ``<problem> (<amount> <unit>) exceeds the limit of <limit> <unit>``.
    """
    cap = limit(kind)
    if not amount <= cap:  # also refuses NaN
        unit = LIMITS[kind][1]
        raise error(
            f"{problem} ({amount:.4g} {unit}) exceeds the limit of {cap} {unit}",
            file=file,
            field=field,
            fix=f"{fix}, or raise {env_name(kind)}",
        )


def _human_size(n: int) -> str:
    for unit, size in (("GiB", 1024 * _MIB), ("MiB", _MIB), ("KiB", _KIB)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n} bytes"


def read_bytes(
    path: str | Path,
    kind: str,
    *,
    error: type[InputError] = InputError,
    what: str = "file",
    field: str | None = None,
) -> bytes:
    """The bytes of a regular file, at most ``limit(kind)`` of them.

    Refuses (``error``, exit 2) a missing file, a folder, a special file (``/proc``, ``/sys``,
    ``/dev``, FIFO, socket, device) and a file above the limit. Never blocks on a FIFO.
    """
    from ssmcheck.io.paths import refuse_special

    path = Path(path)
    refuse_special(path, error=error, what=what, field=field)
    cap = limit(kind)
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except OSError as failure:
        raise _open_error(failure, path, error, what, field) from failure
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind_text = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise error(f"{what} is {kind_text}", file=path, field=field, fix="give a file")
        if info.st_size > cap:
            raise _too_large(path, kind, cap, error, what, field)
        chunks = []
        remaining = cap + 1
        while remaining > 0:
            chunk = os.read(fd, min(remaining, _MIB))
            if not chunk:
                break
            chunks.append(chunk)
            remaining -= len(chunk)
        data = b"".join(chunks)
    except OSError as failure:
        raise _open_error(failure, path, error, what, field) from failure
    finally:
        os.close(fd)
    if len(data) > cap:
        raise _too_large(path, kind, cap, error, what, field)
    return data


def read_text(
    path: str | Path,
    kind: str,
    *,
    error: type[InputError] = InputError,
    what: str = "file",
    field: str | None = None,
) -> str:
    """A bounded UTF-8 text file (byte-order mark dropped); binary content is refused."""
    data = read_bytes(path, kind, error=error, what=what, field=field)
    if b"\x00" in data:
        raise error(
            f"{what} contains NUL bytes (binary, not text)",
            file=path,
            field=field,
            fix="give a UTF-8 text file",
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as failure:
        raise error(
            f"{what} is not UTF-8 text (byte {failure.start})",
            file=path,
            field=field,
            fix="save it as UTF-8",
        ) from failure


def _too_large(path: Path, kind: str, cap: int, error, what: str, field) -> InputError:
    return error(
        f"{what} is larger than the limit of {_human_size(cap)}",
        file=path,
        field=field,
        fix=f"shrink it, or raise {env_name(kind)} in the CI job",
    )


def _open_error(failure: OSError, path: Path, error, what: str, field) -> InputError:
    if failure.errno == errno.EISDIR:
        return error(f"{what} is a folder", file=path, field=field, fix="give a file")
    reason = failure.strerror or type(failure).__name__
    return error(f"cannot read {what} ({reason})", file=path, field=field, fix="check the path")
