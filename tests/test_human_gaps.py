"""Tests of gap detection and the gap policy (ssmcheck.human.gaps)."""

from __future__ import annotations

import numpy as np
import pytest

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.gaps import GapPolicy, find_gaps, last_tracked, next_tracked

T = np.arange(30) * 0.01  # [s] 100 Hz


def _mask(lost: dict[int, list[int]], s: int = 3) -> np.ndarray:
    m = np.ones((T.size, s), dtype=bool)
    for seg, frames in lost.items():
        m[frames, seg] = False
    return m


def test_interior_leading_trailing_durations_by_hand() -> None:
    """Durations: interior = next seen - last seen; leading from t[0]; trailing to t[-1]."""
    mask = _mask({0: [0, 1], 1: [10, 11, 12], 2: [27, 28, 29]})
    gaps = find_gaps(T, mask, ("a", "b", "c"), GapPolicy())
    assert [(g.first_frame, g.last_frame, g.segments) for g in gaps] == [
        (0, 1, ("a",)),
        (10, 12, ("b",)),
        (27, 29, ("c",)),
    ]
    # leading: frames 0-1 lost, seen at frame 2 -> 0.02 s; interior: seen 9 and 13 -> 0.04 s;
    # trailing: seen at 26, recording ends at 29 -> 0.03 s.
    np.testing.assert_allclose([g.duration for g in gaps], [0.02, 0.04, 0.03], atol=1e-12)
    np.testing.assert_allclose([g.start for g in gaps], [0.0, 0.09, 0.26], atol=1e-12)
    np.testing.assert_allclose([g.end for g in gaps], [0.02, 0.13, 0.29], atol=1e-12)
    assert [g.frames for g in gaps] == [2, 3, 3]
    assert all(g.bridged for g in gaps)


def test_identical_runs_merge_across_segments() -> None:
    """Segments lost over exactly the same frames share one Gap; overlapping ones do not."""
    mask = _mask({0: [5, 6], 1: [5, 6], 2: [6, 7]})
    gaps = find_gaps(T, mask, ("a", "b", "c"), GapPolicy())
    assert [(g.first_frame, g.segments) for g in gaps] == [(5, ("a", "b")), (6, ("c",))]


def test_bridging_threshold_is_inclusive() -> None:
    """9 lost frames at 100 Hz last 0.10 s (bridged); 10 last 0.11 s (human unknown)."""
    mask = _mask({0: list(range(5, 14)), 1: list(range(5, 15))})
    gaps = find_gaps(T, mask, ("a", "b", "c"), GapPolicy(max_bridge=0.1))
    assert [g.bridged for g in gaps] == [True, False]
    np.testing.assert_allclose([g.duration for g in gaps], [0.10, 0.11], atol=1e-12)


def test_never_tracked_segment_is_not_bridged() -> None:
    """A segment lost in every frame cannot be bridged, whatever max_bridge."""
    mask = _mask({2: list(range(30))})
    (gap,) = find_gaps(T, mask, ("a", "b", "c"), GapPolicy(max_bridge=100.0))
    assert not gap.bridged and gap.frames == 30


def test_last_and_next_tracked_indices() -> None:
    """last_tracked / next_tracked give the nearest tracked frame at or before / after."""
    m = np.array([[False], [True], [False], [False], [True], [False]])
    assert last_tracked(m)[:, 0].tolist() == [-1, 1, 1, 1, 4, 4]
    assert next_tracked(m)[:, 0].tolist() == [1, 1, 4, 4, 4, 6]


@pytest.mark.parametrize("kwargs", [{"v_h_max": -1.0}, {"max_bridge": float("nan")}])
def test_policy_validated(kwargs: dict) -> None:
    """Negative or NaN policy parameters are refused."""
    with pytest.raises(HumanTraceError, match="must be finite and >= 0"):
        GapPolicy(**kwargs)
