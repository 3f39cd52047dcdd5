"""Summary of a human-trace file: format, timing, segments, gaps, extent of the motion."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ssmcheck.human.files import SkeletonLike, TransformLike, read_human_file
from ssmcheck.human.gaps import Gap, GapPolicy
from ssmcheck.human.trace import HumanTrace


def union_length(intervals: list[tuple[float, float]]) -> float:
    """Total length [s] of the union of closed intervals ``(start, end)``."""
    total, reach = 0.0, -np.inf
    for start, end in sorted(intervals):
        if end <= reach:
            continue
        total += end - max(start, reach)
        reach = end
    return float(total)


@dataclass(frozen=True)
class TraceSummary:
    """What ``ssmcheck human inspect`` reports.

    Attributes:
        file: the file inspected.
        format: one of :data:`ssmcheck.human.files.FORMATS`.
        frames: number of frames K.
        rate: frame rate [Hz] (keypoint formats: from the file; canonical: median of 1/dt).
        start: first frame time [s].
        end: last frame time [s].
        duration: ``end - start`` [s].
        segments: (name, radius [m]) per segment.
        keypoints: keypoint names of a keypoint recording (empty for canonical CSV).
        untracked_frames: frames in which at least one segment is untracked.
        blank_rows: keypoint formats: frames with an untracked (occluded) keypoint (Vicon:
            plus frames missing from the file); None for canonical CSV.
        policy: the gap policy applied.
        gaps: every gap.
        bridged_count: gaps bridged conservatively.
        bridged_time: length of the union of bridged gaps [s].
        unknown_count: gaps in which the human is unknown.
        unknown_time: length of the union of those gaps [s].
        extent_min: (3,) lowest x, y, z of any tracked endpoint [m] (None without segments).
        extent_max: (3,) highest x, y, z [m].
        envelope_min: (3,) ``extent_min`` grown by the radii [m] (the space the body swept).
        envelope_max: (3,) [m].
        peak_speed: highest endpoint speed in the recording [m/s] (None without velocities).
        peak_speed_segment: segment where it occurs.
        peak_speed_time: time where it occurs [s].
    """

    file: str
    format: str
    frames: int
    rate: float | None
    start: float
    end: float
    duration: float
    segments: tuple[tuple[str, float], ...]
    keypoints: tuple[str, ...]
    untracked_frames: int
    blank_rows: int | None
    policy: GapPolicy
    gaps: tuple[Gap, ...]
    bridged_count: int
    bridged_time: float
    unknown_count: int
    unknown_time: float
    extent_min: tuple[float, float, float] | None
    extent_max: tuple[float, float, float] | None
    envelope_min: tuple[float, float, float] | None
    envelope_max: tuple[float, float, float] | None
    peak_speed: float | None
    peak_speed_segment: str | None
    peak_speed_time: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready mapping (units in the key names' documentation above: SI)."""
        return {
            "file": self.file,
            "format": self.format,
            "frames": self.frames,
            "rate_hz": self.rate,
            "start_s": self.start,
            "end_s": self.end,
            "duration_s": self.duration,
            "segments": [{"name": n, "radius_m": r} for n, r in self.segments],
            "keypoints": list(self.keypoints),
            "untracked_frames": self.untracked_frames,
            "blank_rows": self.blank_rows,
            "gap_policy": {
                "v_h_max_m_per_s": self.policy.v_h_max,
                "max_bridge_s": self.policy.max_bridge,
            },
            "gaps": {
                "count": len(self.gaps),
                "bridged": {"count": self.bridged_count, "total_s": self.bridged_time},
                "unknown": {"count": self.unknown_count, "total_s": self.unknown_time},
                "list": [
                    {
                        "start_s": g.start,
                        "end_s": g.end,
                        "duration_s": g.duration,
                        "frames": g.frames,
                        "first_frame": g.first_frame,
                        "last_frame": g.last_frame,
                        "segments": list(g.segments),
                        "bridged": g.bridged,
                    }
                    for g in self.gaps
                ],
            },
            "extent_m": None
            if self.extent_min is None
            else {"min": list(self.extent_min), "max": list(self.extent_max or ())},
            "envelope_m": None
            if self.envelope_min is None
            else {"min": list(self.envelope_min), "max": list(self.envelope_max or ())},
            "peak_speed": None
            if self.peak_speed is None
            else {
                "m_per_s": self.peak_speed,
                "segment": self.peak_speed_segment,
                "t_s": self.peak_speed_time,
            },
        }


def _triple(values: np.ndarray) -> tuple[float, float, float]:
    return (float(values[0]), float(values[1]), float(values[2]))


def summarize_trace(
    trace: HumanTrace,
    *,
    file: str,
    format: str,
    rate: float | None = None,
    keypoints: tuple[str, ...] = (),
    blank_rows: int | None = None,
    policy: GapPolicy | None = None,
) -> TraceSummary:
    """Summary of a trace already loaded (see :class:`TraceSummary`)."""
    policy = policy or GapPolicy()
    gaps = tuple(trace.gaps(policy))
    bridged = [g for g in gaps if g.bridged]
    unknown = [g for g in gaps if not g.bridged]
    ends = np.concatenate([trace.p0, trace.p1], axis=1)  # (K, 2S, 3)
    radii = np.concatenate([trace.radius, trace.radius])
    ext_min = ext_max = env_min = env_max = None
    if trace.tracked.any():
        ext_min = _triple(np.nanmin(ends, axis=(0, 1)))
        ext_max = _triple(np.nanmax(ends, axis=(0, 1)))
        env_min = _triple(np.nanmin(ends - radii[None, :, None], axis=(0, 1)))
        env_max = _triple(np.nanmax(ends + radii[None, :, None], axis=(0, 1)))
    peak = peak_seg = peak_t = None
    if trace.segments:
        v0, v1 = trace.frame_velocities()
        speed = np.fmax(np.linalg.norm(v0, axis=2), np.linalg.norm(v1, axis=2))  # (K, S)
        if np.isfinite(speed).any():
            k, s = np.unravel_index(np.nanargmax(speed), speed.shape)
            peak, peak_seg, peak_t = float(speed[k, s]), trace.segments[s], float(trace.t[k])
    return TraceSummary(
        file=file,
        format=format,
        frames=trace.frame_count,
        rate=rate if rate is not None else trace.rate,
        start=float(trace.t[0]),
        end=float(trace.t[-1]),
        duration=trace.duration,
        segments=tuple((n, float(r)) for n, r in zip(trace.segments, trace.radius, strict=True)),
        keypoints=keypoints,
        untracked_frames=int((~trace.tracked).any(axis=1).sum()),
        blank_rows=blank_rows,
        policy=policy,
        gaps=gaps,
        bridged_count=len(bridged),
        bridged_time=union_length([(g.start, g.end) for g in bridged]),
        unknown_count=len(unknown),
        unknown_time=union_length([(g.start, g.end) for g in unknown]),
        extent_min=ext_min,
        extent_max=ext_max,
        envelope_min=env_min,
        envelope_max=env_max,
        peak_speed=peak,
        peak_speed_segment=peak_seg,
        peak_speed_time=peak_t,
    )


def inspect_human_file(
    path: str | Path,
    *,
    skeleton: SkeletonLike | None = None,
    transform: TransformLike | None = None,
    policy: GapPolicy | None = None,
    frame: str | None = None,
) -> TraceSummary:
    """Load a human-trace file (any format) and summarise it.

    Raises:
        HumanTraceError: the file cannot be loaded.
    """
    kind, trace, export = read_human_file(path, skeleton=skeleton, transform=transform, frame=frame)
    return summarize_trace(
        trace,
        file=str(path),
        format=kind,
        rate=None if export is None else export.rate,
        keypoints=() if export is None else export.keypoints,
        blank_rows=None if export is None else int(export.untracked_rows.sum()),
        policy=policy,
    )
