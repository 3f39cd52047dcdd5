"""Where a file named inside another file may be: confined paths and globs.

A project (``ssmcheck.yaml``) names robots, trajectories, human traces and their options; a
trajectory names its CSV. Those references come from an untrusted pull request, so each one
must resolve — symlinks followed — inside one of the *roots*: the project folder (or the
referencing file's folder) plus the folders of the project's explicit ``allow_paths:`` list.
Special files are refused everywhere, whatever the roots: anything under ``/proc``, ``/sys``
or ``/dev``, FIFOs, sockets and devices. Every refusal is one line and exit 2.

API::

    refuse_special(path, error=...)                       # raise on /proc, /dev, FIFO, ...
    confine(value, base=folder, roots=(folder,), file=project, field="robot") -> Path
    confined_glob(pattern, base=folder, roots=(folder,), file=project, field=...) -> [Path]
    project_roots(start) -> (folder, *allowed)           # roots for a file inside a project
"""

from __future__ import annotations

import itertools
import os
import stat
from collections.abc import Sequence
from pathlib import Path

from ssmcheck.errors import InputError
from ssmcheck.io.excerpt import excerpt

__all__ = [
    "SPECIAL_ROOTS",
    "confine",
    "confined_glob",
    "inside",
    "project_roots",
    "refuse_special",
    "special_reason",
]

#: Pseudo file systems never read, whatever the roots.
SPECIAL_ROOTS = (Path("/proc"), Path("/sys"), Path("/dev"))
_MAGIC = set("*?[")


def _under(path: Path, root: Path) -> bool:
    return path == root or root in path.parents


def inside(path: Path, roots: Sequence[Path]) -> bool:
    """Whether ``path`` (already resolved) lies in one of ``roots`` (resolved here)."""
    return any(_under(path, Path(root).resolve()) for root in roots)


def special_reason(path: str | Path) -> str | None:
    """Why ``path`` (symlinks followed) may not be read, or ``None``: under ``/proc``,
    ``/sys``, ``/dev``; a FIFO, socket or device; a symlink loop. A missing file passes."""
    path = Path(path)
    try:
        real = path.resolve()
    except (OSError, RuntimeError):
        return "cannot be resolved (symlink loop?)"
    if any(_under(real, root) for root in SPECIAL_ROOTS):
        return f"is a special file ({real.parts[1]})"
    try:
        mode = os.stat(real).st_mode
    except OSError:
        return None
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        return "is not a regular file (FIFO, socket or device)"
    return None


def refuse_special(
    path: str | Path,
    *,
    error: type[InputError] = InputError,
    what: str = "file",
    field: str | None = None,
) -> None:
    """Raise ``error`` naming ``path`` when :func:`special_reason` refuses it."""
    reason = special_reason(path)
    if reason:
        raise error(f"{what} {reason}", file=path, field=field, fix="give a regular file")


def project_roots(start: str | Path) -> tuple[Path, ...]:
    """Roots for files referenced from ``start`` (a file or folder): the folder of the
    nearest ``ssmcheck.yaml`` above it plus that project's ``allow_paths``, else the folder
    of ``start`` itself."""
    start = Path(start).resolve()
    folder = start if start.is_dir() else start.parent
    for candidate in (folder, *folder.parents):
        project = candidate / "ssmcheck.yaml"
        if project.is_file():
            return (candidate, *_allowed(project))
    return (folder,)


def _allowed(project: Path) -> tuple[Path, ...]:
    """The ``allow_paths`` of a project file (resolved against its folder); errors are left
    to the project loader, so here an unreadable list is just empty."""
    from ssmcheck.yaml_file import read_yaml

    try:
        data = read_yaml(project)
    except InputError:
        return ()
    values = data.get("allow_paths") if isinstance(data, dict) else None
    if not isinstance(values, list):
        return ()
    return tuple(
        (project.parent / v).expanduser().resolve() for v in values if isinstance(v, str) and v
    )


def confine(
    value: str | Path,
    *,
    base: Path,
    roots: Sequence[Path],
    file: str | Path | None,
    field: str,
    error: type[InputError] = InputError,
    what: str = "file",
) -> Path:
    """Resolve ``value`` (relative to ``base``) to an existing regular file inside ``roots``.

    Raises:
        error: not found, a folder, a special file, or (symlinks followed) outside every root.
    """
    candidate = (base / Path(value).expanduser()) if value else base
    shown = excerpt(str(value))
    reason = special_reason(candidate)
    if reason:
        raise error(f"{what} {shown} {reason}", file=file, field=field, fix="give a regular file")
    real = candidate.resolve()
    if not inside(real, roots):
        raise error(
            f"{what} {shown} is outside the project",
            file=file,
            field=field,
            fix=f"keep it under {Path(roots[0]).resolve()} or list its folder in allow_paths",
        )
    if not real.is_file():
        raise error(
            f"{what} {shown} not found" if not real.exists() else f"{what} {shown} is a folder",
            file=file,
            field=field,
            fix=f"give a file path relative to {base}",
        )
    return real


def confined_glob(
    pattern: str,
    *,
    base: Path,
    roots: Sequence[Path],
    file: str | Path | None,
    field: str,
    error: type[InputError] = InputError,
) -> list[Path]:
    """The regular files matching ``pattern`` (relative to ``base``), sorted, all inside
    ``roots``; at most ``limit("glob_matches")`` of them.

    The literal folder in front of the first wildcard must lie inside a root and the rest of
    the pattern may not contain ``..``; ``**`` does not descend into symlinked folders
    (pathlib), and a match that resolves outside the roots is refused, not skipped.
    """
    from ssmcheck.io.limits import env_name, limit

    shown = excerpt(pattern)
    parts = Path(pattern).expanduser().parts
    first = next((i for i, p in enumerate(parts) if _MAGIC & set(p)), len(parts))
    if first == len(parts):  # no wildcard: one file
        return [confine(pattern, base=base, roots=roots, file=file, field=field, error=error)]
    rest = parts[first:]
    if ".." in rest:
        raise error(
            f"glob {shown} uses '..' after a wildcard",
            file=file,
            field=field,
            fix="name the folder before the wildcard",
        )
    folder = (base / Path(*parts[:first])).resolve() if first else base.resolve()
    if not inside(folder, roots):
        raise error(
            f"glob {shown} reaches outside the project",
            file=file,
            field=field,
            fix=f"keep globs under {Path(roots[0]).resolve()} or list the folder in allow_paths",
        )
    cap = limit("glob_matches")
    try:
        found = list(itertools.islice(folder.glob(str(Path(*rest))), cap + 1))
    except (ValueError, OSError) as failure:
        raise error(
            f"invalid glob {shown}", file=file, field=field, fix="fix the pattern"
        ) from failure
    if len(found) > cap:
        raise error(
            f"glob {shown} matches more than {cap} files",
            file=file,
            field=field,
            fix=f"narrow the pattern, or raise {env_name('glob_matches')}",
        )
    matches = []
    for path in found:
        if path.is_dir():
            continue
        matches.append(confine(path, base=base, roots=roots, file=file, field=field, error=error))
    return sorted(set(matches))
