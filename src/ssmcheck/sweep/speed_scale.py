"""Derived trajectory files whose nominal path speed is scaled by a factor ``k`` [-].

The same path at ``k`` times the speed: ``constant`` timing gets ``sdot_hat * k``; ``toppra``
gets speed limits ``* k`` and acceleration limits ``* k**2`` (so the time-optimal profile is the
original one with time divided by ``k``); ``csv`` timing gets a copy of the CSV with every
``t / k``. The derived YAML is written next to the sweep's results (``inputs/``), named by the
SHA-256 of its text, with a copy of its CSV (if any) in the same folder so that the file it
names stays next to it (:mod:`ssmcheck.io.paths`); it is an ordinary input file of the run
(hashed and re-read by the verifier).
"""

from __future__ import annotations

import csv
import hashlib
import io
from pathlib import Path

import yaml

from ssmcheck.errors import TrajectoryError
from ssmcheck.io import confine, project_roots, read_text, write_atomic
from ssmcheck.yaml_file import read_yaml

__all__ = ["scaled_trajectory", "write_derived"]


def scaled_trajectory(
    path: Path, scale: float, inputs_dir: Path
) -> tuple[Path, tuple[tuple[str, str], ...]]:
    """The derived trajectory file of ``path`` at ``scale`` x speed, and the files to write.

    Returns:
        ``(yaml path, ((path, text), ...))``: the files are written with :func:`write_derived`
        (by the client, and again by a worker that does not share the folder).

    Raises:
        TrajectoryError: the file is not a trajectory mapping with a timing.
    """
    document = read_yaml(path, error=TrajectoryError, what="trajectory file")
    if not isinstance(document, dict) or not isinstance(document.get("path"), dict):
        raise TrajectoryError("not a trajectory file", file=path, fix="see trajectories/README.md")
    derived = dict(document)
    derived["path"] = dict(document["path"])
    timing = dict(document.get("timing") or {"kind": "csv"})
    files: list[tuple[str, str]] = []
    csv_name = derived["path"].get("csv")
    if isinstance(csv_name, str):  # a copy next to the derived YAML: it stays in its folder
        csv_file = confine(  # the original's CSV stays in its project, as load_trajectory asks
            csv_name,
            base=Path(path).parent,
            roots=project_roots(path),
            file=path,
            field="path.csv",
            error=TrajectoryError,
            what="CSV",
        )
        text = read_text(csv_file, "trajectory_csv", error=TrajectoryError, what="CSV")
        if timing.get("kind") == "csv":
            text = _scaled_csv(text, scale, csv_file)
        name = f"{_digest(text)}.csv"
        files.append((str(Path(inputs_dir) / name), text))
        derived["path"]["csv"] = name
    kind = timing.get("kind")
    if kind == "constant":
        timing["sdot_hat"] = float(timing["sdot_hat"]) * scale
    elif kind == "toppra":
        for name in ("max_speed", "max_angular_speed", "start_speed", "end_speed"):
            if timing.get(name) is not None:
                timing[name] = float(timing[name]) * scale
        for name in ("max_acceleration", "max_angular_acceleration"):
            if timing.get(name) is not None:
                timing[name] = float(timing[name]) * scale**2
    elif kind != "csv" or not isinstance(csv_name, str):
        raise TrajectoryError(
            f"cannot scale timing kind {kind!r}",
            file=path,
            field="timing.kind",
            fix="use constant, toppra or csv timing",
        )
    derived["timing"] = timing
    header = f"# derived by ssmcheck sweep from {Path(path).resolve()} at speed x {scale!r}\n"
    text = header + yaml.safe_dump(derived, sort_keys=False)
    target = Path(inputs_dir) / f"{Path(path).stem}.x{scale:g}.{_digest(text)[:16]}.yaml"
    files.append((str(target), text))
    return target, tuple(files)


def write_derived(files: tuple[tuple[str, str], ...]) -> None:
    """Write each ``(path, text)`` unless the file already holds exactly that text."""
    for name, text in files:
        path = Path(name)
        data = text.encode("utf-8")
        if path.is_file() and path.read_bytes() == data:
            continue
        write_atomic(path, data, mkdir=True)


def _scaled_csv(text: str, scale: float, path: Path) -> str:
    """The timed CSV ``text`` (of ``path``) with its ``t`` column divided by ``scale``."""
    lines = text.splitlines()
    out = io.StringIO()
    t_column: int | None = None
    for line in lines:
        if not line.strip() or line.lstrip().startswith("#"):
            out.write(line + "\n")
            continue
        row = next(csv.reader([line]))
        if t_column is None:
            names = [c.strip() for c in row]
            if "t" not in names:
                raise TrajectoryError("no t column", file=path, fix="a timed CSV needs t [s]")
            t_column = names.index("t")
        else:
            try:
                row[t_column] = repr(float(row[t_column]) / scale)
            except (ValueError, IndexError) as error:
                raise TrajectoryError("unreadable t value", file=path, field="t") from error
        out.write(",".join(row) + "\n")
    return out.getvalue()


def _digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()
