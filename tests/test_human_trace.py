"""Tests of HumanTrace queries: sample (offline), measure (causal), predict (human.trace)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from ssmcheck.errors import HumanTraceError
from ssmcheck.human.gaps import GapPolicy
from ssmcheck.human.trace import HumanCapsules, HumanTrace, predict

T = np.round(np.arange(101) * 0.01, 12)  # [s] 0 .. 1 s at 100 Hz
A0, V0 = np.array([1.0, -0.5, 0.8]), np.array([0.4, 0.3, -0.2])  # [m], [m/s]
A1, V1 = np.array([1.2, -0.4, 0.3]), np.array([-0.1, 0.0, 0.6])
R = np.array([0.05, 0.2])  # [m]


def linear_trace(lost: dict[int, list[int]] | None = None) -> HumanTrace:
    """Two segments moving at constant velocity; ``lost``: segment -> untracked frames."""
    p0 = np.stack([A0 + V0 * T[:, None], A1 + V1 * T[:, None]], axis=1)
    p1 = p0 + np.array([0.0, 0.0, 0.3])
    for s, frames in (lost or {}).items():
        p0[frames, s] = np.nan
        p1[frames, s] = np.nan
    return HumanTrace(T, ("arm", "torso"), p0, p1, R)


def truth0(tau: np.ndarray) -> np.ndarray:
    """(T, 2, 3) true p0 of the linear trace at times tau."""
    tau = np.asarray(tau)[:, None, None]
    return np.stack([A0, A1])[None] + np.stack([V0, V1])[None] * tau


# --- sample ------------------------------------------------------------------------------


def test_sample_constant_velocity_exact() -> None:
    """Interpolated positions and velocities of a constant-velocity trace are exact."""
    tau = np.random.default_rng(5).uniform(0.0, 1.0, 300)
    caps = linear_trace().sample(tau)
    assert caps.known.all()
    assert_allclose(caps.p0, truth0(tau), atol=1e-12)
    assert_allclose(caps.p1, truth0(tau) + [0, 0, 0.3], atol=1e-12)
    assert_allclose(caps.v0, np.broadcast_to(np.stack([V0, V1]), (300, 2, 3)), atol=1e-9)
    assert_allclose(caps.radius, np.broadcast_to(R, (300, 2)))


def test_sample_interpolates_linearly_between_two_frames() -> None:
    """Two frames 0.1 s apart: at 0.025 s the point is 1/4 of the way; velocity = chord."""
    p = np.array([[[0.0, 0.0, 0.0]], [[1.0, 2.0, 3.0]]])
    tr = HumanTrace(np.array([0.0, 0.1]), ("a",), p, p, np.array([0.1]))
    caps = tr.sample([0.025])
    assert_allclose(caps.p0[0, 0], [0.25, 0.5, 0.75], atol=1e-15)
    assert_allclose(caps.v0[0, 0], [10.0, 20.0, 30.0], atol=1e-12)


def test_sample_bridged_gap_grows_radius_by_hand() -> None:
    """Segment 0 lost at frames 5-7: seen at 0.04 s and 0.08 s, gap 0.04 s; inside, radius
    0.05 + 2.0 * 0.04 = 0.13 m and position linear between the frames around the gap."""
    t = T[:21]
    p = np.zeros((21, 2, 3))
    p[:, :, 0] = t[:, None] ** 2  # x = t^2, so interpolation differs from the truth
    p[5:8, 0] = np.nan
    tr = HumanTrace(t, ("arm", "torso"), p, p, R)
    caps = tr.sample([0.04, 0.045, 0.055, 0.06, 0.08], GapPolicy(v_h_max=2.0, max_bridge=0.1))
    assert caps.known.all()
    assert_allclose(caps.radius[:, 0], [0.05, 0.13, 0.13, 0.13, 0.05], atol=1e-12)
    assert_allclose(caps.radius[:, 1], 0.2)  # the other segment is untouched
    # x(0.055) = 0.0016 + (0.015 / 0.04) * (0.0064 - 0.0016) = 0.0034
    assert_allclose(caps.p0[2, 0, 0], 0.0034, atol=1e-15)
    # chord velocity across the gap: (0.0064 - 0.0016) / 0.04 = 0.12 m/s
    assert_allclose(caps.v0[1:4, 0, 0], 0.12, atol=1e-12)


def test_sample_long_gap_is_unknown() -> None:
    """Frames 5-15 lost (seen at 0.04 and 0.16 s: 0.12 s > 0.1 s): unknown strictly between,
    known at the frames that saw it; all values NaN while unknown."""
    caps = linear_trace({0: list(range(5, 16))}).sample([0.04, 0.041, 0.1, 0.159, 0.16])
    assert caps.known.tolist() == [True, False, False, False, True]
    assert np.isnan(caps.p0[1:4]).all() and np.isnan(caps.radius[1:4]).all()
    assert_allclose(caps.p0[[0, 4]], truth0([0.04, 0.16]), atol=1e-12)


def test_sample_outside_recording_unknown() -> None:
    """Before t[0] and after t[-1] the human is unknown; the end frames are known."""
    caps = linear_trace().sample([-0.01, 0.0, 1.0, 1.001])
    assert caps.known.tolist() == [False, True, True, False]


def test_sample_leading_gap_holds_first_seen_frame() -> None:
    """Lost at frames 0-1, seen at 0.02 s: at 0 s the capsule is held there, radius
    0.05 + 2.0 * 0.02 = 0.09 m."""
    caps = linear_trace({0: [0, 1]}).sample([0.0, 0.015])
    assert_allclose(caps.p0[:, 0], truth0([0.02, 0.02])[:, 0], atol=1e-12)
    assert_allclose(caps.radius[:, 0], 0.09, atol=1e-12)


def test_sample_trailing_gap_holds_last_seen_frame() -> None:
    """Lost at the last 3 frames (seen at 0.97 s, recording ends at 1.0 s): held, +0.06 m."""
    caps = linear_trace({1: [98, 99, 100]}).sample([1.0])
    assert_allclose(caps.p0[0, 1], truth0([0.97])[0, 1], atol=1e-12)
    assert_allclose(caps.radius[0], [0.05, 0.2 + 0.06], atol=1e-12)


def test_sample_long_gap_grace_window_by_hand() -> None:
    """Segment 0 lost at frames 5-15 (seen at 0.04 s and 0.16 s: long). With grace 0.005 s
    the window is max_bridge + grace = 0.105 s after 0.04 s, i.e. up to 0.145 s (inclusive):
    the capsule is held at its 0.04 s position, velocity zero, marked ``reach``, radius
    0.05 + 2.0 (t - 0.04): 0.06 m at 0.045 s, 0.11 m at 0.07 s, 0.26 m at 0.145 s. After it
    the human is unknown until 0.16 s; the torso is untouched throughout."""
    tr = linear_trace({0: list(range(5, 16))})
    tau = np.array([0.04, 0.045, 0.07, 0.145, 0.146, 0.159, 0.16])
    caps = tr.sample(tau, GapPolicy(v_h_max=2.0, max_bridge=0.1), grace=0.005)
    assert caps.known.tolist() == [True, True, True, True, False, False, True]
    assert caps.reach[:, 0].tolist() == [False, True, True, True, False, False, False]
    assert not caps.reach[:, 1].any()
    assert_allclose(caps.radius[:4, 0], [0.05, 0.06, 0.11, 0.26], atol=1e-12)
    assert_allclose(caps.p0[1:4, 0], truth0([0.04] * 3)[:, 0], atol=1e-12)
    assert_allclose(caps.p1[1:4, 0], truth0([0.04] * 3)[:, 0] + [0, 0, 0.3], atol=1e-12)
    np.testing.assert_array_equal(caps.v0[1:4, 0], 0.0)
    np.testing.assert_array_equal(caps.v1[1:4, 0], 0.0)
    assert_allclose(caps.p0[:4, 1], truth0(tau[:4])[:, 1], atol=1e-12)
    assert_allclose(caps.v0[:4, 1], np.broadcast_to(V1, (4, 3)), atol=1e-9)
    assert_allclose(caps.radius[:4, 1], 0.2, atol=0)
    assert np.isnan(caps.p0[4:6]).all() and np.isnan(caps.radius[4:6]).all()
    assert not caps.reach[4:6].any()


def test_sample_grace_window_of_trailing_and_leading_gaps() -> None:
    """Torso lost from frame 80 to the end (seen at 0.79 s, 0.21 s > 0.1 s): with grace
    0.03 s it is a reach region up to 0.92 s, radius 0.2 + 2.0 * 0.11 = 0.42 m at 0.90 s;
    unknown at 0.93 s. A long gap that opens the recording has no last observation: unknown
    whatever the grace."""
    trailing = linear_trace({1: list(range(80, 101))}).sample([0.90, 0.93], grace=0.03)
    assert trailing.known.tolist() == [True, False]
    assert_allclose(trailing.radius[0], [0.05, 0.42], atol=1e-12)
    assert_allclose(trailing.p0[0, 1], truth0([0.79])[0, 1], atol=1e-12)
    leading = linear_trace({1: list(range(0, 21))}).sample([0.05, 0.2], grace=0.5)
    assert not leading.known.any() and not leading.reach.any()


def test_sample_grace_leaves_bridged_gaps_and_tracked_frames_alone() -> None:
    """A bridged gap (0.04 s) and a gap-free trace sample identically with and without
    grace, and ``reach`` is False everywhere."""
    for lost in ({0: [5, 6, 7]}, None):
        tr = linear_trace(lost)
        tau = np.linspace(0.0, 1.0, 201)
        a, b = tr.sample(tau), tr.sample(tau, grace=0.03)
        for name in ("t", "p0", "p1", "radius", "v0", "v1", "known", "reach", "velocity_t"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        assert not b.reach.any()


def test_sample_grace_validated() -> None:
    """A negative or non-finite grace is refused, naming the field."""
    for bad in (-0.01, float("nan")):
        with pytest.raises(HumanTraceError, match="grace"):
            linear_trace().sample([0.1], grace=bad)


@pytest.mark.parametrize(
    ("latency", "dt", "phase"), [(0.02, 0.01, 0.0), (0.033, 0.01, 0.0037), (0.0, 0.02, 0.011)]
)
def test_grace_covers_what_a_causal_controller_can_know(latency, dt, phase) -> None:
    """Soundness of grace = latency + dt for long gaps: a controller commanding at
    t_k = phase + k dt moves over [t_k, t_k + dt) only when measure(t_k, latency) is known;
    sample(..., grace=latency + dt) is known at every time of every such interval (checked
    on a 1 ms grid), so "stopped while unknown" is satisfiable causally. With grace =
    latency - 1 ms it is not (some moving interval reaches an unknown time)."""
    tr = linear_trace({0: list(range(30, 70))})  # seen at 0.29 s and 0.70 s: long
    policy = GapPolicy()
    t_k = phase + dt * np.arange(int(0.95 / dt))
    moving = np.array([tr.measure(t, latency, policy).known[0] for t in t_k])
    fine = (t_k[moving][:, None] + np.linspace(0.0, dt, 11)[None, :]).ravel()
    assert tr.sample(fine, policy, grace=latency + dt).known.all()
    late = t_k[moving & (t_k > 0.29) & (t_k < 0.70)].max()  # last moving instant in the gap
    assert late + dt == pytest.approx(0.29 + policy.max_bridge + latency + dt, abs=dt + 1e-9)
    assert not tr.sample(fine, policy, grace=max(latency - 0.001, 0.0)).known.all()


# --- measure -----------------------------------------------------------------------------


def test_measure_is_causal() -> None:
    """Changing (or blanking) every frame after t - latency does not change measure()."""
    rng = np.random.default_rng(6)
    base = linear_trace()
    for t, latency in [(0.3, 0.02), (0.555, 0.0301), (1.0, 0.1)]:
        cut = int(np.searchsorted(T, t - latency + 1e-9, side="right"))
        p0, p1 = np.array(base.p0), np.array(base.p1)
        p0[cut:] = rng.normal(size=p0[cut:].shape)
        p1[cut:] = rng.normal(size=p1[cut:].shape)
        p0[cut + 2 :, 0] = np.nan
        p1[cut + 2 :, 0] = np.nan
        other = HumanTrace(T, base.segments, p0, p1, R)
        a, b = base.measure(t, latency), other.measure(t, latency)
        for name in ("t", "p0", "p1", "radius", "v0", "v1", "known", "reach", "velocity_t"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
        assert not a.reach.any()  # measure never marks reach regions (held = last velocity)


def test_measure_uses_latest_frame_and_exact_velocity() -> None:
    """At t = 0.5 s with 33 ms latency the frame of 0.46 s is used (sample and hold); the
    velocity is the verifier's centred one at 0.44 s, the newest frame whose 0.05 s window
    (to 0.465 s) is available at 0.467 s, and exact for a constant-velocity trace."""
    tr = linear_trace()
    m = tr.measure(0.5, 0.033)
    assert m.t.tolist() == [0.46] and m.known.tolist() == [True]
    assert_allclose(m.p0[0], truth0([0.46])[0], atol=1e-12)
    assert_allclose(m.v0[0], np.stack([V0, V1]), atol=1e-9)
    assert_allclose(m.velocity_t[0], [0.44, 0.44], atol=1e-12)
    assert_allclose(m.v1[0], tr.sample([0.44]).v1[0], atol=1e-15)
    assert_allclose(m.radius[0], R)


def test_measure_holds_and_grows_in_short_gap() -> None:
    """Segment 0 lost from 0.45 s; at t - latency = 0.475 s it is held at 0.44 s with radius
    0.05 + 2.0 * (0.475 - 0.44) = 0.12 m; at 0.54 s (0.10 s, inclusive) 0.25 m; at 0.55 s
    (0.11 s) the human is unknown."""
    tr = linear_trace({0: list(range(45, 70))})
    m = tr.measure(0.5, 0.025)
    assert m.known[0] and m.t[0] == 0.47
    assert_allclose(m.p0[0, 0], truth0([0.44])[0, 0], atol=1e-12)
    assert_allclose(m.radius[0], [0.12, 0.2], atol=1e-12)
    assert_allclose(m.p0[0, 1], truth0([0.47])[0, 1], atol=1e-12)
    assert_allclose(tr.measure(0.54, 0.0).radius[0, 0], 0.25, atol=1e-12)
    late = tr.measure(0.55, 0.0)
    assert not late.known[0] and np.isnan(late.p0).all()


def test_measure_held_segment_is_a_reach_region_and_prediction_grows_it() -> None:
    """Same gap as above (segment 0 lost from 0.45 s, measured at 0.5 s with 25 ms latency):
    the held segment has zero velocity, reach True and growth v_h_max = 2 m/s; the tracked
    segment keeps its velocity V1, reach False, growth 0. Predicted 0.1 s past the frame
    stamp (0.47 s), the held radius is 0.12 + 2.0 * 0.1 = 0.32 m and it does not move; the
    tracked one moves by 0.1 V1 with its radius unchanged (0.2 m)."""
    tr = linear_trace({0: list(range(45, 70))})
    m = tr.measure(0.5, 0.025)
    assert m.reach[0].tolist() == [True, False]
    assert_allclose(m.growth[0], [2.0, 0.0])
    assert_allclose(m.v0[0, 0], 0.0) and assert_allclose(m.v1[0, 0], 0.0)
    assert_allclose(m.v0[0, 1], V1, atol=1e-9)
    pred = predict(m, np.array([0.57]))
    assert_allclose(pred.radius[0], [0.32, 0.2], atol=1e-12)
    assert_allclose(pred.p0[0, 0], m.p0[0, 0], atol=1e-12)
    assert_allclose(pred.p0[0, 1], m.p0[0, 1] + 0.1 * V1, atol=1e-9)


def test_measure_unknown_before_start_and_before_first_seen() -> None:
    """No frame yet, or a segment never seen so far: unknown. Seen in fewer frames than a
    complete centred window: known, but no velocity is credited (velocity_t NaN, v = 0)."""
    tr = linear_trace({1: [0, 1, 2]})
    early = tr.measure(0.01, 0.02)
    assert not early.known[0] and early.t[0] == pytest.approx(-0.01)
    assert not tr.measure(0.02, 0.0).known[0]  # torso not seen before 0.03 s
    young = tr.measure(0.04, 0.0)
    assert young.known[0]
    assert np.isnan(young.velocity_t[0, 1]) and not young.v0[0, 1].any()
    assert young.velocity_t[0, 0] == pytest.approx(0.01)  # 0.01 + 0.025 <= 0.04


def test_measure_after_the_recording_is_a_gap() -> None:
    """A causal observer cannot tell the end of a recording from a gap: past the last frame
    (1.0 s) every segment is held there, a reach region grown at v_h_max, until max_bridge
    (0.1 s) has passed; then the human is unknown."""
    tr = linear_trace()
    m = tr.measure(1.05, 0.0)
    assert m.known[0] and m.reach[0].all()
    assert_allclose(m.radius[0], R + 2.0 * 0.05, atol=1e-12)
    assert_allclose(m.p0[0], truth0([1.0])[0], atol=1e-12)
    assert tr.measure(1.2, 0.1).known[0]  # 0.1 s after the last frame: inclusive
    assert not tr.measure(1.111, 0.0).known[0]


# --- predict -----------------------------------------------------------------------------


def test_predict_exact_for_constant_velocity() -> None:
    """measure + constant-velocity prediction reproduces a constant-velocity trace exactly."""
    tr = linear_trace()
    m = tr.measure(0.3, 0.02)
    tau = 0.3 + 0.01 * np.arange(8)
    pred = predict(m, tau)
    assert_allclose(pred.p0, truth0(tau), atol=1e-9)
    assert_allclose(pred.p1, truth0(tau) + [0, 0, 0.3], atol=1e-9)
    assert pred.known.all() and pred.radius.shape == (8, 2)
    assert pred.reach.shape == (8, 2) and not pred.reach.any()
    np.testing.assert_array_equal(pred.t, tau)


def test_predict_needs_one_measurement_and_keeps_unknown() -> None:
    """predict refuses T != 1; an unknown measurement stays unknown (NaN) over the horizon."""
    tr = linear_trace()
    with pytest.raises(HumanTraceError, match="single measurement"):
        predict(tr.sample([0.1, 0.2]), [0.3])
    pred = predict(tr.measure(0.0, 0.05), [0.0, 0.1])
    assert not pred.known.any() and np.isnan(pred.p0).all()


# --- nobody in the cell ------------------------------------------------------------------


def test_empty_trace_known_everywhere() -> None:
    """S = 0 means nobody in the cell: known, empty arrays, for every query (even outside)."""
    tr = HumanTrace(np.array([0.0, 1.0]), (), np.zeros((2, 0, 3)), np.zeros((2, 0, 3)), [])
    caps = tr.sample([-5.0, 0.5, 10.0])
    assert caps.known.all() and caps.p0.shape == (3, 0, 3) and caps.radius.shape == (3, 0)
    m = tr.measure(3.0, 0.1)
    assert m.known.all() and m.p0.shape == (1, 0, 3)
    assert predict(m, [3.0, 3.1]).p0.shape == (2, 0, 3)
    assert tr.gaps() == []


# --- validation --------------------------------------------------------------------------


def test_validation_errors() -> None:
    """Invalid traces are refused with a message on what is wrong."""
    p = np.zeros((3, 1, 3))
    with pytest.raises(HumanTraceError, match="strictly increasing"):
        HumanTrace(np.array([0.0, 0.1, 0.1]), ("a",), p, p, [0.1])
    q = p.copy()
    q[1, 0, 2] = np.nan
    with pytest.raises(HumanTraceError, match="untracked as a whole"):
        HumanTrace(np.array([0.0, 0.1, 0.2]), ("a",), q, p, [0.1])
    with pytest.raises(HumanTraceError, match="radii must be finite and >= 0"):
        HumanTrace(np.array([0.0, 0.1, 0.2]), ("a",), p, p, [-0.1])
    with pytest.raises(HumanTraceError, match="expected"):
        HumanTrace(np.array([0.0, 0.1]), ("a",), p, p, [0.1])
    with pytest.raises(HumanTraceError, match="invalid segment name"):
        HumanTrace(np.array([0.0, 0.1, 0.2]), ("a.b",), p, p, [0.1])
    with pytest.raises(HumanTraceError, match="shape"):
        HumanCapsules([0.0], p[:1], p[:1], [[0.1, 0.2]], p[:1], p[:1], [True])


def test_arrays_read_only() -> None:
    """Trace and capsule arrays cannot be modified in place."""
    tr = linear_trace()
    with pytest.raises(ValueError):
        tr.p0[0, 0, 0] = 1.0
    with pytest.raises(ValueError):
        tr.sample([0.1]).radius[0, 0] = 1.0
