"""Reading any supported human-trace file, and converting it to the canonical CSV.

Formats, recognised by content (not by file name):

- ``canonical-csv``: the first line that is not a ``#`` comment starts with the column ``t``
  (:mod:`ssmcheck.human.canonical_csv`). Already in the cell frame: no skeleton; a transform,
  if given, moves the trace.
- ``vicon-objects``: the first line is ``Objects`` (:mod:`ssmcheck.human.vicon`). Built into
  capsules with a skeleton (default :data:`~ssmcheck.human.skeleton.DEFAULT_SKELETON`) and
  placed with a transform (default :data:`~ssmcheck.human.transform.DEFAULT_TRANSFORM`).
- ``motive-csv``: the first cell is ``Format Version`` (:mod:`ssmcheck.human.motive`);
  ``c3d``: a binary C3D header (:mod:`ssmcheck.human.c3d`); ``ros2-bag``: a bag directory or
  its ``.mcap``/``.db3`` file (:mod:`ssmcheck.human.ros_bag`). Keypoints like Vicon's, built
  with a skeleton, but these recordings have no default placement: the transform
  (mocap -> cell) must be given (:data:`PLACEMENT_REQUIRED`).
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.c3d import is_c3d, read_c3d
from ssmcheck.human.canonical_csv import (
    parse_canonical_csv,
    read_text_file,
    write_canonical_csv,
)
from ssmcheck.human.keypoints import KeypointRecording, keypoints_to_trace
from ssmcheck.human.motive import FIRST_CELL as MOTIVE_FIRST_CELL
from ssmcheck.human.motive import parse_motive_csv
from ssmcheck.human.plausibility import screen
from ssmcheck.human.ros_bag import is_ros2_bag, read_ros2_bag
from ssmcheck.human.skeleton import DEFAULT_SKELETON, Skeleton, load_skeleton
from ssmcheck.human.trace import HumanTrace
from ssmcheck.human.transform import (
    DEFAULT_TRANSFORM,
    RigidTransform,
    load_transform,
    transform_from_mapping,
)
from ssmcheck.human.vicon import ViconExport, parse_vicon_objects
from ssmcheck.io.excerpt import excerpt

CANONICAL = "canonical-csv"
VICON = "vicon-objects"
MOTIVE = "motive-csv"
C3D = "c3d"
ROS2_BAG = "ros2-bag"
FORMATS = (CANONICAL, VICON, MOTIVE, C3D, ROS2_BAG)
PLACEMENT_REQUIRED = (MOTIVE, C3D, ROS2_BAG)
"""Formats without a default mocap -> cell transform: the placement must be given."""

SkeletonLike = Skeleton | str | Path
TransformLike = RigidTransform | Mapping[str, Any] | str | Path


def detect_format(text: str, *, file: str | Path) -> str:
    """``"canonical-csv"``, ``"vicon-objects"`` or ``"motive-csv"`` from a file's text.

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
    if head == MOTIVE_FIRST_CELL:
        return MOTIVE
    hint = (
        "Vicon marker 'Trajectories' exports are not supported; export 'Objects'"
        if head == "Trajectories"
        else "expected a canonical CSV (header 't,...'), a Vicon Nexus 'Objects' or a Motive CSV "
        "export, a C3D file or a ROS 2 bag"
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


def binary_format(path: Path) -> str | None:
    """``"c3d"`` or ``"ros2-bag"`` from a path's first bytes (None: a text format, if any)."""
    if path.is_dir():
        return ROS2_BAG if is_ros2_bag(path, b"") else None
    if not path.is_file():  # missing, FIFO, device: the text reader refuses it (never opened)
        return None
    try:
        with path.open("rb") as handle:
            head = handle.read(16)
    except OSError:
        return None  # reported by the text reader, with the reason
    if is_c3d(head) and head[0] < 0x20:  # a block number, not a printable first character
        return C3D
    if is_ros2_bag(path, head):
        return ROS2_BAG
    return None


def _read_keypoints(path: Path, kind: str, text: str, frame: str | None) -> KeypointRecording:
    if kind == MOTIVE:
        return parse_motive_csv(text, file=path)
    if kind == C3D:
        return read_c3d(path)
    return read_ros2_bag(path, frame=frame)


def read_human_file(
    path: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
    frame: str | None = None,
) -> tuple[str, HumanTrace, ViconExport | KeypointRecording | None]:
    """Format, trace and (keypoint formats) the raw recording. See :func:`load_human_trace`."""
    path = Path(path)
    kind = binary_format(path)
    text = ""
    if kind is None:
        text = read_text_file(path)
        kind = detect_format(text, file=path)
    if frame is not None and kind != ROS2_BAG:
        raise HumanTraceError(
            "a TF root frame applies only to ROS 2 bags",
            file=path,
            field="frame",
            fix="drop the frame option",
        )
    if kind == CANONICAL:
        return kind, screen(_canonical(path, text, skeleton, transform), file=path), None
    if kind in PLACEMENT_REQUIRED and transform is None:
        raise HumanTraceError(
            f"a {kind} recording has no default placement in the cell",
            file=path,
            field="transform",
            fix="give the mocap -> cell transform (--transform FILE, units explicit; see "
            "human_traces/README.md), rpy_deg [0, 0, 0] if it is already in the cell frame",
        )
    recording: ViconExport | KeypointRecording
    if kind == VICON:
        recording = parse_vicon_objects(text, file=path)
    else:
        recording = _read_keypoints(path, kind, text, frame)
    trace = keypoints_to_trace(
        recording, resolve_skeleton(skeleton), resolve_transform(transform, DEFAULT_TRANSFORM)
    )
    return kind, screen(trace, file=path), recording


def _canonical(
    path: Path, text: str, skeleton: SkeletonLike | None, transform: TransformLike | None
) -> HumanTrace:
    if skeleton is not None:
        raise HumanTraceError(
            "a skeleton applies only to keypoint recordings; a canonical CSV already holds "
            "capsules",
            file=path,
            field="skeleton",
            fix="drop the skeleton option",
        )
    trace = parse_canonical_csv(text, file=path)
    if transform is None:
        return trace
    move = resolve_transform(transform, RigidTransform.identity())
    return HumanTrace(
        trace.t,
        trace.segments,
        move.apply(trace.p0),
        move.apply(trace.p1),
        trace.radius,
        source=trace.source,
    )


def load_human_trace(
    path: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
    frame: str | None = None,
) -> HumanTrace:
    """Load a human trace from any supported file (see the module docstring).

    Args:
        path: the file (a ROS 2 bag: its directory); the format is recognised from content.
        skeleton: keypoint formats only: keypoints -> capsules (a :class:`Skeleton` or a YAML
            path); default :data:`~ssmcheck.human.skeleton.DEFAULT_SKELETON`.
        transform: mocap -> cell (a :class:`RigidTransform`, a mapping or a YAML path).
            Vicon default: :data:`~ssmcheck.human.transform.DEFAULT_TRANSFORM`; canonical
            CSV default: none (already in the cell frame); Motive, C3D, ROS 2 bag: required.
        frame: ROS 2 bags with several TF trees: the root frame of the person.

    Returns:
        The trace in the cell frame [m], times [s].

    Raises:
        HumanTraceError: unreadable, unrecognised or malformed file or option (one line,
            naming file, line/field and fix).
    """
    return read_human_file(path, skeleton=skeleton, transform=transform, frame=frame)[1]


def _provenance(
    path: Path,
    kind: str,
    export: ViconExport | KeypointRecording | None,
    skeleton: Skeleton,
    transform: RigidTransform | None,
) -> list[str]:
    lines = [f"source: {path.name} ({kind})"]
    if export is not None:
        timing = "t = (Frame - 1) / rate" if kind == VICON else "t from the file, first frame 0"
        lines.append(f"frame rate: {export.rate:g} Hz, {timing}")
        lines.append(
            "skeleton: "
            + "; ".join(f"{s.name} = {s.p0}->{s.p1} r {s.radius:g} m" for s in skeleton.segments)
        )
        unit = "mm -> m" if kind == VICON else "to m"
        lines.append(f"positions converted {unit} and rounded to 1e-9 m")
        if isinstance(export, KeypointRecording) and export.frame:
            lines.append(f"mocap frame: {export.frame}")
    if transform is not None:
        lines.append(f"transform mocap->cell: {transform.describe()}")
    return lines


def convert_human_trace(
    src: str | Path,
    dst: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
    frame: str | None = None,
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
    kind, trace, export = read_human_file(src, skeleton=skeleton, transform=transform, frame=frame)
    used_skeleton = resolve_skeleton(skeleton)
    if export is not None:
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
    "C3D",
    "CANONICAL",
    "FORMATS",
    "MOTIVE",
    "PLACEMENT_REQUIRED",
    "ROS2_BAG",
    "VICON",
    "binary_format",
    "convert_human_trace",
    "detect_format",
    "load_human_trace",
    "read_human_file",
]
