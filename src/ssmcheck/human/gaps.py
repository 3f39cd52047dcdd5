"""Tracking gaps (occlusions) and the policy that decides how they are treated.

The rules are in docs/design.md#verification.

A gap of a segment is a maximal run of consecutive frames in which the segment is untracked.
Its *duration* is the time during which the segment is not observed: from its last tracked
frame before the run to its first tracked frame after it. A run that opens the recording
starts at the first frame, one that closes it ends at the last frame. A gap is *bridged*
when its duration is at most ``GapPolicy.max_bridge`` (and the segment is tracked somewhere);
inside a bridged gap the capsule radius is grown by ``v_h_max * duration``, inside any other
gap the human is unknown (the verifier first allows a grace window after the last
observation, see :meth:`ssmcheck.human.trace.HumanTrace.sample`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ssmcheck.errors import HumanTraceError

TIME_EPS = 1e-9  # [s] tolerance on time comparisons (frame stamps vs query times)


@dataclass(frozen=True)
class GapPolicy:
    """How tracking gaps are treated.

    Attributes:
        v_h_max: maximum human speed assumed inside a gap [m/s] (ISO 13855 hand speed 2.0).
        max_bridge: gaps up to this long [s] are bridged conservatively; longer gaps make the
            human unknown (after the grace window of ``HumanTrace.sample``, if one is given).
    """

    v_h_max: float = 2.0  # [m/s]
    max_bridge: float = 0.1  # [s]

    def __post_init__(self) -> None:
        for name in ("v_h_max", "max_bridge"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise HumanTraceError(
                    f"{name} = {value!r} must be finite and >= 0",
                    field=name,
                    fix="v_h_max in m/s (default 2.0), max_bridge in s (default 0.1)",
                )


@dataclass(frozen=True)
class Gap:
    """One tracking gap, shared by the segments that are lost over exactly the same frames.

    Attributes:
        start: time the segments were last observed (or the first frame) [s].
        end: time they are observed again (or the last frame) [s].
        duration: ``end - start`` [s].
        frames: number of untracked frames.
        first_frame: index of the first untracked frame (0-based into ``HumanTrace.t``).
        last_frame: index of the last untracked frame.
        segments: names of the segments lost.
        bridged: True when bridged conservatively, False when the human is unknown.
    """

    start: float
    end: float
    duration: float
    frames: int
    first_frame: int
    last_frame: int
    segments: tuple[str, ...]
    bridged: bool


def last_tracked(tracked: np.ndarray) -> np.ndarray:
    """(K, S) index of the last tracked frame at or before each frame, -1 if none."""
    k = np.arange(tracked.shape[0])[:, None]
    return np.maximum.accumulate(np.where(tracked, k, -1), axis=0)


def next_tracked(tracked: np.ndarray) -> np.ndarray:
    """(K, S) index of the next tracked frame at or after each frame, K if none."""
    n = tracked.shape[0]
    k = np.arange(n)[:, None]
    rev = np.where(tracked, k, n)[::-1]
    return np.minimum.accumulate(rev, axis=0)[::-1]


def find_gaps(
    t: np.ndarray, tracked: np.ndarray, segments: tuple[str, ...], policy: GapPolicy
) -> list[Gap]:
    """Every gap of every segment, merged across segments lost over the same frames.

    Args:
        t: (K,) frame times [s].
        tracked: (K, S) True where the segment is tracked.
        segments: S segment names.
        policy: the gap policy.

    Returns:
        Gaps sorted by first frame, then by segment order.
    """
    runs: dict[tuple[int, int], list[int]] = {}
    n = len(t)
    for s in range(tracked.shape[1]):
        lost = ~tracked[:, s]
        if not lost.any():
            continue
        edges = np.diff(np.concatenate(([0], lost.astype(np.int8), [0])))
        starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
        for begin, stop in zip(starts, stops, strict=True):
            runs.setdefault((int(begin), int(stop) - 1), []).append(s)
    gaps = []
    for (first, last), segs in sorted(runs.items()):
        start = t[first - 1] if first > 0 else t[0]
        end = t[last + 1] if last + 1 < n else t[-1]
        duration = float(end - start)
        observed_somewhere = first > 0 or last + 1 < n
        gaps.append(
            Gap(
                start=float(start),
                end=float(end),
                duration=duration,
                frames=last - first + 1,
                first_frame=first,
                last_frame=last,
                segments=tuple(segments[s] for s in segs),
                bridged=bool(observed_somewhere and duration <= policy.max_bridge + TIME_EPS),
            )
        )
    return gaps
