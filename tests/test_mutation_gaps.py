"""Rules of the gap policy that the mutation campaign found unstated (issue 17)."""

from __future__ import annotations

import numpy as np
import pytest

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.gaps import TIME_EPS, GapPolicy, find_gaps


def test_zero_speed_and_zero_bridge_are_valid_policies():
    """``v_h_max = 0`` (nobody can move in a gap) and ``max_bridge = 0`` (bridge nothing) are
    valid; only negative or non-finite values are refused, each naming its field."""
    policy = GapPolicy(v_h_max=0.0, max_bridge=0.0)
    assert (policy.v_h_max, policy.max_bridge) == (0.0, 0.0)
    for field in ("v_h_max", "max_bridge"):
        for bad in (-1e-12, np.inf, -np.inf, np.nan):
            with pytest.raises(HumanTraceError, match=field):
                GapPolicy(**{field: bad})


@pytest.mark.parametrize("max_bridge", [0.1, 0.5])
def test_bridging_includes_the_time_tolerance(max_bridge):
    """A gap lasting exactly ``max_bridge + TIME_EPS`` is still bridged (the comparison is
    ``<=`` with the tolerance); one lasting 2 TIME_EPS longer is not."""
    for extra, bridged in ((TIME_EPS, True), (3 * TIME_EPS, False)):
        t = np.array([0.0, 0.5 * max_bridge, max_bridge + extra])
        tracked = np.array([[True], [False], [True]])
        (gap,) = find_gaps(t, tracked, ("a",), GapPolicy(max_bridge=max_bridge))
        assert gap.duration == t[2]
        assert gap.bridged is bridged


def test_default_policy_is_the_documented_one():
    """The default policy is the documented one (GapPolicy docstring): v_h_max = 2.0 m/s, the
    ISO 13855 hand speed, and max_bridge = 0.1 s."""
    assert GapPolicy() == GapPolicy(v_h_max=2.0, max_bridge=0.1)
    assert (GapPolicy().v_h_max, GapPolicy().max_bridge) == (2.0, 0.1)


@pytest.mark.parametrize("seen", [0, 3])
def test_a_segment_seen_in_one_end_frame_only_is_bridged_when_short(seen):
    """Tracked only in the first (or only in the last) of 4 frames at 100 Hz: one gap over the
    other 3 frames, lasting 0.03 s from/to that observation, bridged under max_bridge 0.1 s
    (the segment was observed somewhere)."""
    t = np.arange(4) * 0.01
    tracked = np.zeros((4, 1), dtype=bool)
    tracked[seen] = True
    (gap,) = find_gaps(t, tracked, ("a",), GapPolicy())
    assert (gap.first_frame, gap.last_frame) == ((1, 3) if seen == 0 else (0, 2))
    assert gap.duration == pytest.approx(0.03, abs=1e-15)
    assert gap.bridged
