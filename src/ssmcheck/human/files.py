"""Reading any supported human-trace file, and converting it to the canonical CSV.

Formats, recognised by content (not by file name):

- ``canonical-csv``: the first line that is not a ``#`` comment starts with the column ``t``
  (:mod:`ssmcheck.human.canonical_csv`). Already in the cell frame: no skeleton; a transform,
  if given, moves the trace.
- ``vicon-objects``: the first line is ``Objects`` (:mod:`ssmcheck.human.vicon`). Built into
  capsules with a skeleton (default :data:`~ssmcheck.human.skeleton.DEFAULT_SKELETON`) and
  placed with a transform (default :data:`~ssmcheck.human.transform.DEFAULT_TRANSFORM`).
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.canonical_csv import (
    parse_canonical_csv,
    read_text_file,
    write_canonical_csv,
)
from ssmcheck.human.plausibility import screen
from ssmcheck.human.skeleton import DEFAULT_SKELETON, Skeleton, load_skeleton
from ssmcheck.human.trace import HumanTrace
from ssmcheck.human.transform import (
    DEFAULT_TRANSFORM,
    RigidTransform,
    load_transform,
    transform_from_mapping,
)
from ssmcheck.human.vicon import ViconExport, parse_vicon_objects, vicon_to_trace
from ssmcheck.io.excerpt import excerpt

CANONICAL = "canonical-csv"
VICON = "vicon-objects"

SkeletonLike = Skeleton | str | Path
TransformLike = RigidTransform | Mapping[str, Any] | str | Path


def detect_format(text: str, *, file: str | Path) -> str:
    """``"canonical-csv"`` or ``"vicon-objects"`` from a file's text.

    Raises:
        HumanTraceError: neither format (the first line is quoted).
    """
    first = ""
    for line in text.splitlines():
        if line.strip() and not line.startswith("#"):
            first = line
            break
    cell = next(csv.reader([first]), [""])
    head = cell[0].strip() if cell else ""
    if head == "Objects":
        return VICON
    if head == "t":
        return CANONICAL
    hint = (
        "Vicon marker 'Trajectories' exports are not supported; export 'Objects'"
        if head == "Trajectories"
        else "expected a canonical CSV (header starting with 't') or a Vicon Nexus 'Objects' export"
    )
    raise HumanTraceError(
        f"unrecognised human trace format, first line {excerpt(first)}", file=file, fix=hint
    )


def resolve_skeleton(skeleton: SkeletonLike | None) -> Skeleton:
    """A skeleton from a value, a YAML path, or None (the default)."""
    if skeleton is None:
        return DEFAULT_SKELETON
    if isinstance(skeleton, Skeleton):
        return skeleton
    return load_skeleton(skeleton)


def resolve_transform(transform: TransformLike | None, default: RigidTransform) -> RigidTransform:
    """A transform from a value, a mapping, a YAML path, or None (``default``)."""
    if transform is None:
        return default
    if isinstance(transform, RigidTransform):
        return transform
    if isinstance(transform, Mapping):
        return transform_from_mapping(transform)
    return load_transform(transform)


def read_human_file(
    path: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
) -> tuple[str, HumanTrace, ViconExport | None]:
    """Format, trace and (for Vicon) the raw export of a file. See :func:`load_human_trace`."""
    text = read_text_file(path)
    kind = detect_format(text, file=path)
    if kind == VICON:
        export = parse_vicon_objects(text, file=path)
        trace = vicon_to_trace(
            export, resolve_skeleton(skeleton), resolve_transform(transform, DEFAULT_TRANSFORM)
        )
        return kind, screen(trace, file=path), export
    if skeleton is not None:
        raise HumanTraceError(
            "a skeleton applies only to Vicon exports; a canonical CSV already holds capsules",
            file=path,
            field="skeleton",
            fix="drop the skeleton option",
        )
    trace = parse_canonical_csv(text, file=path)
    if transform is not None:
        move = resolve_transform(transform, RigidTransform.identity())
        trace = HumanTrace(
            trace.t,
            trace.segments,
            move.apply(trace.p0),
            move.apply(trace.p1),
            trace.radius,
            source=trace.source,
        )
    return kind, screen(trace, file=path), None


def load_human_trace(
    path: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
) -> HumanTrace:
    """Load a human trace from a canonical CSV or a Vicon Nexus "Objects" export.

    Args:
        path: the file; its format is recognised from its content.
        skeleton: Vicon only: keypoints -> capsules (a :class:`Skeleton` or a YAML path);
            default :data:`~ssmcheck.human.skeleton.DEFAULT_SKELETON`.
        transform: mocap -> cell (a :class:`RigidTransform`, a mapping or a YAML path).
            Vicon default: :data:`~ssmcheck.human.transform.DEFAULT_TRANSFORM`; canonical
            CSV default: none (already in the cell frame).

    Returns:
        The trace in the cell frame [m], times [s].

    Raises:
        HumanTraceError: unreadable, unrecognised or malformed file or option (one line,
            naming file, line/field and fix).
    """
    return read_human_file(path, skeleton=skeleton, transform=transform)[1]


def _provenance(
    path: Path,
    kind: str,
    export: ViconExport | None,
    skeleton: Skeleton,
    transform: RigidTransform | None,
) -> list[str]:
    lines = [f"source: {path.name} ({kind})"]
    if export is not None:
        lines.append(f"frame rate: {export.rate:g} Hz, t = (Frame - 1) / rate")
        lines.append(
            "skeleton: "
            + "; ".join(f"{s.name} = {s.p0}->{s.p1} r {s.radius:g} m" for s in skeleton.segments)
        )
        lines.append("positions converted mm -> m and rounded to 1e-9 m")
    if transform is not None:
        lines.append(f"transform mocap->cell: {transform.describe()}")
    return lines


def convert_human_trace(
    src: str | Path,
    dst: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
    overwrite: bool = False,
) -> HumanTrace:
    """Read ``src`` (any supported format) and write it to ``dst`` as canonical CSV.

    ``src`` is never modified; ``dst`` is replaced only with ``overwrite``. Provenance
    (source name, skeleton, transform) is written as ``#`` comments.

    Returns:
        The trace written.

    Raises:
        HumanTraceError: bad input, ``dst`` exists without ``overwrite``, or ``dst`` is ``src``.
    """
    src, dst = Path(src), Path(dst)
    if dst.resolve() == src.resolve() or (dst.exists() and src.exists() and dst.samefile(src)):
        raise HumanTraceError(
            "output is the input file", file=dst, fix="write the canonical CSV to another file"
        )
    if dst.exists() and not overwrite:
        raise HumanTraceError(
            "output file already exists", file=dst, fix="choose another name or pass --force"
        )
    kind, trace, export = read_human_file(src, skeleton=skeleton, transform=transform)
    used_skeleton = resolve_skeleton(skeleton)
    if kind == VICON:
        used_transform: RigidTransform | None = resolve_transform(transform, DEFAULT_TRANSFORM)
    else:
        used_transform = (
            None if transform is None else resolve_transform(transform, RigidTransform.identity())
        )
    write_canonical_csv(
        trace,
        dst,
        comments=_provenance(src, kind, export, used_skeleton, used_transform),
        overwrite=overwrite,
    )
    return trace


__all__ = [
    "CANONICAL",
    "VICON",
    "convert_human_trace",
    "detect_format",
    "load_human_trace",
    "read_human_file",
]
