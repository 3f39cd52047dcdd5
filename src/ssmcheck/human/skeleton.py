"""Skeleton description: which keypoints span which body capsule, and how thick it is.

A capsule segment runs from keypoint ``p0`` to keypoint ``p1`` with a radius [m]; a sphere
is a segment with ``p0 == p1``. A segment is untracked in a frame when any of its keypoints
is. YAML format (all keys optional)::

    segments:                 # replaces the default segments entirely
      torso: {p0: collar, p1: hip, radius: 0.20}
      right_hand: {p0: right_hand, p1: right_hand, radius: 0.06}
    radius:                   # overrides radii of the (default or given) segments
      torso: 0.25
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ssmcheck.errors import HumanTraceError
from ssmcheck.io.excerpt import excerpt
from ssmcheck.yaml_file import read_yaml

SEGMENT_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class SegmentSpec:
    """One body capsule built from keypoints.

    Attributes:
        name: segment name, a Python-identifier-like word (used in CSV column names).
        p0: keypoint at the first end.
        p1: keypoint at the second end (``p0`` again for a sphere).
        radius: capsule radius [m], >= 0.
    """

    name: str
    p0: str
    p1: str
    radius: float

    def __post_init__(self) -> None:
        if not SEGMENT_NAME.match(self.name):
            raise HumanTraceError(
                f"invalid segment name {excerpt(self.name)}",
                field="segments",
                fix="use letters, digits and '_' only, starting with a letter",
            )
        radius = float(self.radius)
        if not np.isfinite(radius) or radius < 0:
            raise HumanTraceError(
                f"radius {excerpt(self.radius)} of segment {excerpt(self.name)} must be finite "
                "and >= 0",
                field=f"segments.{self.name}.radius",
                fix="give a radius in metres, e.g. 0.06",
            )
        object.__setattr__(self, "radius", radius)


@dataclass(frozen=True)
class Skeleton:
    """An ordered set of capsule segments.

    Attributes:
        segments: the segments, in the order they appear in traces.
    """

    segments: tuple[SegmentSpec, ...]

    def __post_init__(self) -> None:
        names = [s.name for s in self.segments]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise HumanTraceError(f"duplicated segment name(s) {dup}", field="segments")

    @property
    def names(self) -> tuple[str, ...]:
        """Segment names, in order."""
        return tuple(s.name for s in self.segments)

    @property
    def keypoints(self) -> tuple[str, ...]:
        """Every keypoint the skeleton needs (first-use order)."""
        return tuple(dict.fromkeys(k for s in self.segments for k in (s.p0, s.p1)))

    @property
    def radii(self) -> np.ndarray:
        """(S,) radii [m]."""
        return np.array([s.radius for s in self.segments], dtype=float)

    def with_radii(self, radii: Mapping[str, float]) -> Skeleton:
        """Copy with some radii [m] replaced; unknown segment names are an error."""
        unknown = sorted(set(radii) - set(self.names))
        if unknown:
            raise HumanTraceError(
                f"radius given for unknown segment(s) {unknown}",
                field="radius",
                fix=f"valid segments: {', '.join(self.names)}",
            )
        return Skeleton(
            tuple(replace(s, radius=radii.get(s.name, s.radius)) for s in self.segments)
        )

    def capsules(self, keypoints: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
        """Segment endpoints from keypoint trajectories.

        Args:
            keypoints: name -> (K, 3) positions [m], NaN rows where untracked.

        Returns:
            p0, p1: (K, S, 3) [m]; both NaN for a segment in a frame where any of its
            keypoints is untracked.

        Raises:
            HumanTraceError: a keypoint the skeleton needs is missing (the valid names are
                listed).
        """
        missing = [k for k in self.keypoints if k not in keypoints]
        if missing:
            raise HumanTraceError(
                f"keypoint(s) {missing} not in the recording",
                field="skeleton",
                fix=f"use keypoints from: {', '.join(keypoints)}",
            )
        if not self.segments:
            n = len(next(iter(keypoints.values()))) if keypoints else 0
            return np.zeros((n, 0, 3)), np.zeros((n, 0, 3))
        p0 = np.stack([np.asarray(keypoints[s.p0], dtype=float) for s in self.segments], axis=1)
        p1 = np.stack([np.asarray(keypoints[s.p1], dtype=float) for s in self.segments], axis=1)
        lost = np.isnan(p0).any(axis=2) | np.isnan(p1).any(axis=2)
        p0[lost] = np.nan
        p1[lost] = np.nan
        return p0, p1


DEFAULT_RADII = {
    "torso": 0.20,
    "head": 0.12,
    "upper_arm": 0.06,
    "forearm": 0.05,
    "hand": 0.06,
}
"""Default radii [m] by body part."""


def _default_skeleton() -> Skeleton:
    r = DEFAULT_RADII
    segs = [
        SegmentSpec("torso", "collar", "hip", r["torso"]),
        SegmentSpec("head", "collar", "head", r["head"]),
    ]
    for side in ("left", "right"):
        segs += [
            SegmentSpec(f"{side}_upper_arm", f"{side}_shoulder", f"{side}_elbow", r["upper_arm"]),
            SegmentSpec(f"{side}_forearm", f"{side}_elbow", f"{side}_hand", r["forearm"]),
            SegmentSpec(f"{side}_hand", f"{side}_hand", f"{side}_hand", r["hand"]),
        ]
    return Skeleton(tuple(segs))


DEFAULT_SKELETON = _default_skeleton()
"""Skeleton for the Vicon keypoints collar, head, hip, {left,right}_{shoulder,elbow,hand}.

torso collar->hip 0.20 m; head collar->head 0.12 m (covers neck and head); upper arm
shoulder->elbow 0.06 m; forearm elbow->hand 0.05 m; hand a 0.06 m sphere at the hand keypoint.
"""


def skeleton_from_mapping(data: Any, *, file: str | Path | None = None) -> Skeleton:
    """Build a skeleton from a YAML mapping (format in the module docstring).

    Raises:
        HumanTraceError: unknown keys, missing fields, bad radii.
    """
    from pydantic import BaseModel, ConfigDict, ValidationError

    class _Segment(BaseModel):
        model_config = ConfigDict(extra="forbid", strict=True)
        p0: str
        p1: str | None = None
        radius: float

    class _Skeleton(BaseModel):
        model_config = ConfigDict(extra="forbid")
        segments: dict[str, _Segment] | None = None
        radius: dict[str, float] | None = None

    try:
        model = _Skeleton.model_validate(data if data is not None else {})
    except ValidationError as error:
        first = error.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "skeleton"
        raise HumanTraceError(
            first["msg"], file=file, field=where, fix="see human_traces/README.md"
        ) from error
    try:
        skeleton = DEFAULT_SKELETON
        if model.segments is not None:
            skeleton = Skeleton(
                tuple(
                    SegmentSpec(name, s.p0, s.p1 if s.p1 is not None else s.p0, s.radius)
                    for name, s in model.segments.items()
                )
            )
        if model.radius:
            skeleton = skeleton.with_radii(model.radius)
    except HumanTraceError as error:
        raise HumanTraceError(error.problem, file=file, field=error.field, fix=error.fix) from error
    return skeleton


def load_skeleton(path: str | Path) -> Skeleton:
    """Read a skeleton YAML file.

    Raises:
        HumanTraceError: unreadable file, invalid YAML or invalid content.
    """
    data = read_yaml(path, error=HumanTraceError, what="skeleton file")
    return skeleton_from_mapping(data, file=path)
