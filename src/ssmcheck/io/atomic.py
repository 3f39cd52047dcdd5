"""The one writer of ssmcheck's output files: all or nothing, never through a symlink.

``write_atomic`` writes to a fresh temporary file in the target folder (``tempfile.mkstemp``:
``O_CREAT | O_EXCL``, a random name, so a planted file or symlink is never opened and two
concurrent writers never share one), ``fsync``s it, then ``os.replace``s it onto the target
(which replaces a symlink at the target rather than following it). A failure removes the
temporary file and raises one line (exit 2) naming the file and the fix; the previous file,
if any, is untouched. Readers see the old file or the complete new one, never a part.

API::

    write_atomic(path, "text")                     # str (UTF-8) or bytes
    write_atomic(path, lambda f: table.to_parquet(f))   # or a callable writing to a binary file
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from ssmcheck.errors import UsageError

__all__ = ["OutputError", "check_writable", "write_atomic"]


class OutputError(UsageError):
    """An output file cannot be written (read-only or full folder, missing folder, ...)."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_atomic(
    path: str | Path,
    content: str | bytes | Callable[[BinaryIO], object],
    *,
    field: str | None = None,
    mkdir: bool = False,
) -> Path:
    """Write ``content`` to ``path`` atomically; returns ``path``.

    Args:
        path: the target file.
        content: text (written as UTF-8), bytes, or a callable given the open binary file.
        field: the option or setting that named the file (for the message).
        mkdir: create missing parent folders first.

    Raises:
        OutputError: the folder is missing, read-only or full, or ``path`` is a folder.
    """
    path = Path(path)
    folder = path.parent
    tmp: str | None = None
    try:
        if mkdir:
            folder.mkdir(parents=True, exist_ok=True)
        if path.is_dir():
            raise OutputError(
                "the output is a folder", file=path, field=field, fix="give a file name"
            )
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
        with os.fdopen(fd, "wb") as handle:
            if callable(content):
                content(handle)
            else:
                handle.write(content.encode("utf-8") if isinstance(content, str) else content)
            handle.flush()
            os.fsync(handle.fileno())
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
        tmp = None
        _fsync_folder(folder)
    except OSError as failure:
        raise _output_error(
            failure,
            "cannot write the output",
            path,
            field,
            "check that the folder exists, is writable and has free space",
        ) from failure
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
    return path


def check_writable(folder: str | Path, *, field: str | None = None) -> Path:
    """Create ``folder`` if needed and prove a file can be created in it (before long work).

    Raises:
        OutputError: the folder cannot be created or is read-only.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".ssmcheck-probe.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as failure:
        raise _output_error(
            failure,
            "cannot write into the output folder",
            folder,
            field,
            "choose a writable folder",
        ) from failure
    return folder


def _output_error(
    failure: OSError, problem: str, path: Path, field: str | None, fix: str
) -> OutputError:
    reason = failure.strerror or type(failure).__name__
    return OutputError(f"{problem} ({reason})", file=path, field=field, fix=fix)


def _fsync_folder(folder: Path) -> None:
    """Make the rename durable (best effort: not every file system allows it)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
