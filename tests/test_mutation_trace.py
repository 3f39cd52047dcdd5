"""Rules of ``HumanTrace.sample`` (the verifier's query) found unstated by the mutation
campaign (issue 17)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from ssmcheck.human.gaps import TIME_EPS, GapPolicy
from ssmcheck.human.trace import HumanTrace

T = np.round(np.arange(30) * 0.01, 12)  # [s] 100 Hz
P0 = np.array([0.3, -0.2, 0.5])  # [m]
V = np.array([0.4, 0.1, -0.3])  # [m/s]


def one_segment(lost: list[int], t: np.ndarray = T, radius: float = 0.1) -> HumanTrace:
    """One segment moving at constant velocity V, untracked at the frames ``lost``."""
    p0 = P0 + V * t[:, None]
    p0 = p0[:, None, :].copy()
    p0[lost] = np.nan
    return HumanTrace(t, ("arm",), p0, p0 + [0.0, 0.0, 0.2], np.array([radius]))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.booleans(), min_size=30, max_size=30), st.sampled_from([0.03, 0.05, 0.1]))
def test_sample_bridges_exactly_the_gaps_find_gaps_bridges(tracked, max_bridge):
    """Halfway between two frames inside any gap, ``sample`` (no grace) knows the human iff
    :func:`find_gaps` calls the gap bridged (and, for a gap at an end of the recording, the
    held frame has a velocity: not for a frame tracked alone), and the radius there is grown
    by ``v_h_max * duration`` of that gap; between two tracked frames the radius is the
    segment's own."""
    lost = [k for k, ok in enumerate(tracked) if not ok]
    trace = one_segment(lost)
    policy = GapPolicy(v_h_max=1.5, max_bridge=max_bridge)
    frame_v = trace.frame_velocities()[0][:, 0]
    for gap in trace.gaps(policy):
        lo, hi = max(gap.first_frame - 1, 0), min(gap.last_frame + 1, T.size - 1)
        tau = 0.5 * (T[lo] + T[lo + 1]) if hi > lo else T[lo]
        caps = trace.sample([tau], policy)
        held = [f for f in (gap.first_frame - 1, gap.last_frame + 1) if 0 <= f < T.size]
        estimable = len(held) == 2 or np.isfinite(frame_v[held]).all()
        assert bool(caps.known[0]) is bool(gap.bridged and estimable), (gap, tau)
        if caps.known[0]:
            assert caps.radius[0, 0] == pytest.approx(0.1 + 1.5 * gap.duration, abs=1e-12)
    for k in range(T.size - 1):
        if tracked[k] and tracked[k + 1]:
            caps = trace.sample([0.5 * (T[k] + T[k + 1])], policy)
            assert caps.known[0] and caps.radius[0, 0] == 0.1


def test_a_gap_of_exactly_max_bridge_is_bridged_by_sample_too():
    """Seen at 0.04 s and 0.14 s (10 frames lost at 100 Hz, 0.1 s up to rounding): bridged
    under max_bridge = 0.1 s, as find_gaps says; one more lost frame (0.11 s) is not."""
    policy = GapPolicy(max_bridge=0.1)
    assert one_segment(list(range(5, 14))).sample([0.09], policy).known[0]
    assert not one_segment(list(range(5, 15))).sample([0.09], policy).known[0]


@pytest.mark.parametrize(("offset", "known"), [(0.5, True), (2.0, False)])
def test_recording_ends_include_the_time_tolerance(offset, known):
    """A query ``offset * TIME_EPS`` before the first frame or after the last is inside the
    recording for offset 0.5 (the frame's values) and outside for 2 (unknown)."""
    caps = one_segment([]).sample([T[0] - offset * TIME_EPS, T[-1] + offset * TIME_EPS])
    assert caps.known.tolist() == [known, known]
    if known:
        assert_allclose(caps.p0[:, 0], P0 + V * T[[0, -1], None], atol=1e-12)


def test_reach_region_outputs_growth_and_is_dropped_where_the_human_is_unknown():
    """Inside the grace window of a long gap, ``growth`` is v_h_max at the reach segment
    and 0 elsewhere; when another segment is unknown at that time, the whole human is
    unknown and no segment is marked reach (growth 0)."""
    t = T
    p0 = np.stack([P0 + V * t[:, None], P0 + 1.0 + V * t[:, None]], axis=1)
    p0[5:20, 0] = np.nan  # arm: long gap, seen at 0.04 s
    trace = HumanTrace(t, ("arm", "torso"), p0, p0 + 0.2, np.array([0.1, 0.2]))
    policy = GapPolicy(v_h_max=2.0, max_bridge=0.1)
    caps = trace.sample([0.06, 0.03], policy, grace=0.02)
    assert caps.known.tolist() == [True, True]
    assert caps.reach.tolist() == [[True, False], [False, False]]
    assert_allclose(caps.growth, [[2.0, 0.0], [0.0, 0.0]])
    assert_allclose(caps.radius[0], [0.1 + 2.0 * 0.02, 0.2], atol=1e-12)
    p0[8:25, 1] = np.nan  # torso: lost too, long gap seen at 0.07 s
    both = HumanTrace(t, ("arm", "torso"), p0, p0 + 0.2, np.array([0.1, 0.2]))
    caps = both.sample([0.06, 0.12], policy, grace=0.02)
    assert caps.known.tolist() == [True, True]
    # windows: max_bridge + grace = 0.12 s, arm up to 0.16 s, torso up to 0.19 s
    caps = both.sample([0.175], policy, grace=0.02)  # arm past its window, torso inside
    assert not caps.known[0] and not caps.reach.any() and (caps.growth == 0.0).all()
    assert np.isnan(caps.radius).all()


def test_velocity_between_frames_is_interpolated_between_frame_velocities():
    """An accelerating point x = t^2 [m]: the centred regression over a symmetric 5-frame
    window is exact for a quadratic, 2 t_k m/s at frame k away from the ends, and between
    frames ``sample`` interpolates those linearly, so v(tau) = 2 tau m/s (not the velocity
    of either neighbouring frame)."""
    p = np.zeros((T.size, 1, 3))
    p[:, 0, 0] = T**2
    trace = HumanTrace(T, ("arm",), p, p, np.array([0.1]))
    tau = np.array([0.1025, 0.155, 0.2075])
    caps = trace.sample(tau)
    assert_allclose(caps.v0[:, 0, 0], 2.0 * tau, atol=1e-12)
    assert_allclose(caps.p0[:, 0, 0], [0.1**2 + 0.25 * (0.11**2 - 0.1**2),
                                      0.15**2 + 0.5 * (0.16**2 - 0.15**2),
                                      0.2**2 + 0.75 * (0.21**2 - 0.2**2)], atol=1e-15)  # fmt: skip


def test_a_segment_seen_in_a_single_frame_is_unknown_there():
    """Tracked in frame 10 only: its velocity cannot be estimated (NaN), so at that frame the
    human is unknown (never known with a NaN velocity); the rest of the trace is unaffected."""
    lost = [k for k in range(T.size) if k != 10]
    p0 = np.stack([P0 + V * T[:, None], P0 + 1.0 + V * T[:, None]], axis=1)
    p0[lost, 0] = np.nan
    trace = HumanTrace(T, ("arm", "torso"), p0, p0 + 0.2, np.array([0.1, 0.2]))
    caps = trace.sample([T[10]], GapPolicy(max_bridge=1.0))
    assert not caps.known[0]
    assert np.isnan(caps.v0).all() and np.isnan(caps.p0).all()


@pytest.mark.parametrize("end", [0, -1])
def test_an_end_frame_uses_its_own_values_whatever_its_neighbour(end):
    """At the first (last) frame, tracked while the frame after (before) it is not: the human
    is known there with that frame's position and velocity and the segment's own radius (no
    gap growth), also at the TIME_EPS edge of the recording."""
    neighbour = 1 if end == 0 else T.size - 2
    trace = one_segment([neighbour])
    edge = T[end] + (-TIME_EPS if end == 0 else TIME_EPS)
    caps = trace.sample([T[end], edge], GapPolicy(v_h_max=2.0, max_bridge=0.1))
    assert caps.known.all()
    assert_allclose(caps.p0[:, 0], np.broadcast_to(P0 + V * T[end], (2, 3)), atol=1e-12)
    assert_allclose(caps.radius[:, 0], 0.1, atol=0)
    assert np.isfinite(caps.v0).all()


def test_time_tolerances_are_inclusive_at_the_exact_edge():
    """Each TIME_EPS tolerance includes its edge: a query exactly TIME_EPS before the first
    frame (t = 0) or after the last is inside the recording; exactly TIME_EPS after the last
    observation before a long gap it is that observation; a gap of exactly
    ``max_bridge + TIME_EPS`` is bridged; a query exactly at the end of the grace window
    ``t_last + max_bridge + grace + TIME_EPS`` is still a reach region."""
    policy = GapPolicy(v_h_max=2.0, max_bridge=0.1)
    whole = one_segment([])
    assert whole.sample([T[0] - TIME_EPS, T[-1] + TIME_EPS], policy).known.all()
    long_gap = one_segment(list(range(1, 20)))  # seen at 0 s and 0.2 s
    caps = long_gap.sample([TIME_EPS], policy)
    assert caps.known[0] and caps.radius[0, 0] == 0.1
    assert long_gap.sample([0.05], policy, grace=0.02).reach[0, 0]
    end = policy.max_bridge + 0.02 + TIME_EPS
    assert long_gap.sample([end], policy, grace=0.02).known[0]
    t = np.array([0.0, 0.05, policy.max_bridge + TIME_EPS])
    p = np.array([[P0], [[np.nan] * 3], [P0]])
    tie = HumanTrace(t, ("arm",), p, p, np.array([0.1]))
    assert tie.sample([0.05], policy).known[0]


@pytest.mark.parametrize("times", [[0.1, np.nan], [[0.1, 0.2]], [np.inf]])
def test_query_times_must_be_a_finite_1d_array(times):
    """NaN or infinite query times and a 2-D array of times are refused (HumanTraceError)."""
    from ssmcheck.errors import HumanTraceError

    with pytest.raises(HumanTraceError, match="query times"):
        one_segment([]).sample(times)


def test_an_infinite_grace_is_refused():
    """``grace = inf`` (a long gap never becoming unknown) is refused like a negative one."""
    from ssmcheck.errors import HumanTraceError

    with pytest.raises(HumanTraceError, match="grace"):
        one_segment([]).sample([0.1], grace=np.inf)
