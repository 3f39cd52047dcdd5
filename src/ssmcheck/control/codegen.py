"""C code generation of CasADi functions, compiled with gcc and cached on disk.

CasADi's virtual machine interprets a function's instruction list on every call; the same
function generated as C and compiled runs about ten times faster (see NOTES-solvers). The
shared library is cached in ``$SSMCHECK_CACHE_DIR/codegen`` (default
``~/.cache/ssmcheck/codegen``) under the SHA-256 of the generated source and the compiler
command, so a library is built once per function and reused by every later process;
concurrent builders write to temporary names and rename atomically. The C is compiled at
``-O1`` (as fast as ``-O3`` here, and much quicker to build) with ``-ffp-contract=off`` so
that the compiler fuses no multiply-add: every operation rounds as in the virtual machine.

When gcc is missing or the build fails, :func:`compile_function` warns and returns None;
callers then keep the virtual machine.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import warnings
from pathlib import Path

import casadi as ca

COMPILER = "gcc"
FLAGS = ("-O1", "-ffp-contract=off", "-fPIC", "-shared")
BUILD_TIMEOUT = 300.0  # [s]


def cache_dir() -> Path:
    """Folder of the compiled libraries: ``$SSMCHECK_CACHE_DIR/codegen`` or the user cache."""
    root = os.environ.get("SSMCHECK_CACHE_DIR")
    base = Path(root) if root else Path.home() / ".cache" / "ssmcheck"
    return base / "codegen"


def generate_source(function: ca.Function) -> str:
    """The C source CasADi generates for ``function`` (with its entry points)."""
    generator = ca.CodeGenerator(f"{function.name()}.c", {"with_header": False})
    generator.add(function)
    return generator.dump()


def library_path(name: str, source: str, folder: Path | None = None) -> Path:
    """Where the library built from ``source`` is cached: named by the hash of the source
    and of the compiler command."""
    key = hashlib.sha256("\n".join([source, COMPILER, *FLAGS]).encode()).hexdigest()[:24]
    return (folder or cache_dir()) / f"{name}_{key}.so"


def shared_library(name: str, source: str, folder: Path | None = None) -> Path:
    """The shared library built from the C ``source`` (built on first use, then cached).

    Raises:
        OSError: gcc is not on the PATH (or the cache folder cannot be written).
        RuntimeError: gcc failed.
        subprocess.SubprocessError: gcc timed out.
    """
    target = library_path(name, source, folder)
    if not target.exists():
        _build(source, target)
    return target


def compile_function(function: ca.Function, folder: Path | None = None) -> ca.Function | None:
    """``function`` as compiled C (built on first use, then loaded from the cache).

    Returns:
        A :class:`casadi.Function` with the same inputs and outputs, or None (after a
        warning) when gcc is not available or the build or the loading fails.
    """
    try:
        target = shared_library(function.name(), generate_source(function), folder)
        return ca.external(function.name(), str(target))
    except (OSError, RuntimeError, subprocess.SubprocessError) as error:
        warnings.warn(
            f"compiling {function.name()} with {COMPILER} failed ({error}); using CasADi's "
            "virtual machine instead",
            RuntimeWarning,
            stacklevel=2,
        )
        return None


def _build(source: str, target: Path) -> None:
    """Compile ``source`` to the shared library ``target`` (atomic rename into place)."""
    if shutil.which(COMPILER) is None:
        raise OSError(f"{COMPILER} not found on PATH")
    target.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=".build-") as tmp:
        c_file = Path(tmp) / f"{target.stem}.c"
        c_file.write_text(source)
        built = Path(tmp) / target.name
        result = subprocess.run(
            [COMPILER, *FLAGS, "-o", str(built), str(c_file), "-lm"],
            capture_output=True,
            text=True,
            timeout=BUILD_TIMEOUT,
            check=False,
        )
        if result.returncode != 0:
            message = (result.stderr.strip().splitlines() or ["no output"])[-1]
            raise RuntimeError(f"{COMPILER} exit code {result.returncode}: {message}")
        os.replace(built, target)
