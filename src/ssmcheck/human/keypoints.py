"""Keypoint recordings: named 3-D points over time, the common form of every mocap importer.

Each importer (Vicon, C3D, OptiTrack Motive CSV, ROS 2 bag) turns its file into a
:class:`KeypointRecording` — times [s], keypoint names, positions [m] in the motion-capture
frame with NaN where the tracker lost a point — and :func:`keypoints_to_trace` builds the
body capsules with a :class:`~ssmcheck.human.skeleton.Skeleton` and places them in the cell
with a :class:`~ssmcheck.human.transform.RigidTransform`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.canonical_csv import parse_number
from ssmcheck.human.skeleton import Skeleton
from ssmcheck.human.trace import HumanTrace
from ssmcheck.human.transform import RigidTransform
from ssmcheck.io.excerpt import excerpt

POSITION_DECIMALS = 9
"""Imported positions are rounded to 1e-9 m (below every export's resolution)."""

LENGTH_UNITS = {
    "m": 1.0,
    "meters": 1.0,
    "metres": 1.0,
    "cm": 1e-2,
    "centimeters": 1e-2,
    "centimetres": 1e-2,
    "mm": 1e-3,
    "millimeters": 1e-3,
    "millimetres": 1e-3,
}
"""Length unit names as mocap files write them (lower case) -> [m]."""


@dataclass(frozen=True, eq=False)
class KeypointRecording:
    """Keypoint positions over time, as read from a mocap file.

    Attributes:
        format: the file format (e.g. ``"c3d"``).
        t: (K,) frame times [s], strictly increasing.
        keypoints: N keypoint names.
        positions: (K, N, 3) positions [m] in the motion-capture frame, NaN where untracked.
        rate: nominal frame rate [Hz] (from the file, or the median of ``1/dt``).
        source: the file.
        frame: the motion-capture frame the positions are expressed in, where the file names
            it (ROS ``frame_id``), else ``""``.
    """

    format: str
    t: np.ndarray
    keypoints: tuple[str, ...]
    positions: np.ndarray
    rate: float
    source: str
    frame: str = ""

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        pos = np.asarray(self.positions, dtype=float)
        where = {"file": self.source}
        if t.ndim != 1 or t.size == 0:
            raise HumanTraceError("the recording has no frames", field="frames", **where)
        if pos.shape != (t.size, len(self.keypoints), 3):
            raise HumanTraceError(
                f"positions have shape {pos.shape}, expected {(t.size, len(self.keypoints), 3)}",
                field="positions",
                **where,
            )
        if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            k = int(np.argmax(~(np.diff(t) > 0))) if t.size > 1 else 0
            raise HumanTraceError(
                f"frame times must be finite and strictly increasing (frame {k + 1})",
                field="time",
                fix="remove repeated or out-of-order frames",
                **where,
            )
        dup = sorted({k for k in self.keypoints if self.keypoints.count(k) > 1})
        if dup:
            raise HumanTraceError(f"keypoint name(s) {dup} appear twice", field="labels", **where)
        bad = ~np.isfinite(pos) & ~np.isnan(pos)
        if bad.any():
            raise HumanTraceError("positions must be finite or NaN", field="positions", **where)
        partial = np.isnan(pos).any(axis=2) != np.isnan(pos).all(axis=2)
        pos = pos.copy()
        pos[partial] = np.nan  # a point with one coordinate lost is lost
        for name, value in (("t", t), ("positions", pos)):
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @property
    def untracked_rows(self) -> np.ndarray:
        """(K,) True for frames in which at least one keypoint is untracked."""
        return np.isnan(self.positions).any(axis=(1, 2))

    def keypoint_positions(self) -> dict[str, np.ndarray]:
        """Keypoint name -> (K, 3) positions [m] in the mocap frame."""
        return {name: self.positions[:, i] for i, name in enumerate(self.keypoints)}


def parse_triple(
    cells: list[str], *, file: str | Path, line: int, what: str, field: str, names: list[str]
) -> np.ndarray | None:
    """Three numbers from three CSV cells, or None when all three are blank (lost object).

    Args:
        cells: the three cells ("" is blank).
        file, line: where they are (for messages).
        what: the quantity, e.g. ``"position of 'RHand'"``.
        field: the three cells' field name for a partially blank triple.
        names: each cell's field name for a cell that is not a number.

    Raises:
        HumanTraceError: partially blank, or a cell that is not a plain finite number.
    """
    blank = [c == "" for c in cells]
    if all(blank):
        return None
    if any(blank):
        raise HumanTraceError(
            f"line {line}: {what} is partially blank",
            file=file,
            field=field,
            fix="a lost object has all its cells blank",
        )
    return np.array(
        [parse_number(c, file=file, line=line, field=n) for c, n in zip(cells, names, strict=True)]
    )


def length_scale(unit: str, *, file: str, field: str) -> float:
    """Metres per ``unit`` (``mm``, ``Millimeters``, ...), or a HumanTraceError naming the field."""
    scale = LENGTH_UNITS.get(unit.strip().lower())
    if scale is None:
        raise HumanTraceError(
            f"unknown length unit {excerpt(unit)}",
            file=file,
            field=field,
            fix="the file must state its length unit as m, cm or mm",
        )
    return scale


def median_rate(t: np.ndarray) -> float:
    """Median frame rate [Hz] of frame times ``t`` [s] (0 for a single frame)."""
    return float(1.0 / np.median(np.diff(t))) if len(t) > 1 else 0.0


class KeypointSource(Protocol):
    """Anything with frame times, a source and keypoint positions (recordings, Vicon exports)."""

    t: np.ndarray
    source: str

    def keypoint_positions(self) -> dict[str, np.ndarray]:
        """Keypoint name -> (K, 3) positions [m] in the mocap frame."""
        ...


def keypoints_to_trace(
    recording: KeypointSource, skeleton: Skeleton, transform: RigidTransform
) -> HumanTrace:
    """Capsule trace in the cell frame from keypoints in the mocap frame.

    Args:
        recording: keypoints over time (any importer; a Vicon export works too).
        skeleton: keypoints -> capsules.
        transform: mocap frame -> cell frame.

    Returns:
        The trace; positions rounded to 1e-9 m (:data:`POSITION_DECIMALS`).

    Raises:
        HumanTraceError: the skeleton needs keypoints the recording does not have (the file
            is named and the available keypoints listed).
    """
    try:
        p0, p1 = skeleton.capsules(recording.keypoint_positions())
    except HumanTraceError as error:
        raise HumanTraceError(
            error.problem, file=recording.source, field=error.field, fix=error.fix
        ) from error
    return HumanTrace(
        t=recording.t,
        segments=skeleton.names,
        p0=np.round(transform.apply(p0), POSITION_DECIMALS),
        p1=np.round(transform.apply(p1), POSITION_DECIMALS),
        radius=skeleton.radii,
        source=recording.source,
    )
