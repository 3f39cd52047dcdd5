"""Tests of the regression velocities (ssmcheck.human.velocity)."""

from __future__ import annotations

import numpy as np
from numpy.testing import assert_allclose

from ssmcheck.human.velocity import backward_velocities, frame_velocities, local_slope


def _line(t: np.ndarray, p0: np.ndarray, v: np.ndarray) -> np.ndarray:
    return (p0[None, :] + t[:, None] * v[None, :])[:, None, :]  # (K, 1, 3)


def test_constant_velocity_exact_with_jittered_stamps() -> None:
    """A straight line at constant velocity gives that velocity at every frame, even with
    irregular time stamps and untracked frames."""
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.007, 0.013, 200))
    v = np.array([0.3, -1.2, 0.05])
    x = _line(t, np.array([1.0, 2.0, 3.0]), v)
    tracked = np.ones((200, 1), dtype=bool)
    tracked[[50, 51, 120], 0] = False
    x[~tracked] = np.nan
    vel = frame_velocities(t, x, tracked)
    assert_allclose(vel[tracked[:, 0], 0], np.broadcast_to(v, (197, 3)), rtol=1e-9, atol=1e-9)
    assert np.isnan(vel[~tracked[:, 0]]).all()


def test_constant_acceleration_exact_in_symmetric_window() -> None:
    """For p = a t^2 sampled uniformly, the centred slope at interior frames is 2 a t
    (the linear fit of a parabola over a symmetric window has the tangent's slope)."""
    t = np.arange(100) * 0.01
    a = 1.7
    x = np.zeros((100, 1, 3))
    x[:, 0, 0] = a * t**2
    vel = frame_velocities(t, x, np.ones((100, 1), dtype=bool), window=0.05)
    assert_allclose(vel[2:-2, 0, 0], 2 * a * t[2:-2], atol=1e-11)


def test_noise_variance_five_times_lower_than_central_difference() -> None:
    """With 5 frames, var(slope) = s^2 / sum(dt_i^2) = s^2 / (10 h^2), versus s^2 / (2 h^2)
    for the central difference: a ratio of 5 (checked to +-15 % on 40000 samples)."""
    rng = np.random.default_rng(3)
    h = 0.01
    t = np.arange(40000) * h
    x = rng.normal(0.0, 1e-3, size=(40000, 1, 1))
    vel = frame_velocities(t, x, np.ones((40000, 1), dtype=bool), window=0.05)[2:-2, 0, 0]
    central = (x[3:-1, 0, 0] - x[1:-3, 0, 0]) / (2 * h)  # at the same frames 2..K-3
    ratio = np.var(central) / np.var(vel)
    assert 5 * 0.85 < ratio < 5 * 1.15, ratio
    assert_allclose(np.var(vel), 1e-6 / (10 * h**2), rtol=0.05)


def test_isolated_frame_uses_neighbours_across_gaps() -> None:
    """A tracked frame with no tracked neighbour in the window takes the central difference
    to the nearest tracked samples on either side."""
    t = np.arange(20) * 0.01
    x = _line(t, np.zeros(3), np.array([1.0, 0.0, 0.0]))
    tracked = np.ones((20, 1), dtype=bool)
    tracked[[4, 5, 6, 8, 9, 10], 0] = False
    vel = frame_velocities(t, x, tracked, window=0.05)
    assert_allclose(vel[7, 0], [1.0, 0.0, 0.0], atol=1e-12)


def test_backward_velocity_ignores_the_future() -> None:
    """The causal estimate at frame f does not change when later samples change."""
    rng = np.random.default_rng(4)
    t = np.arange(50) * 0.01
    x = rng.normal(size=(50, 2, 3))
    tracked = np.ones((50, 2), dtype=bool)
    before = backward_velocities(t, x, tracked)
    y = x.copy()
    y[21:] = 99.0
    after = backward_velocities(t, y, tracked)
    assert_allclose(after[:21], before[:21], rtol=0, atol=0)
    assert not np.allclose(after[21:], before[21:])


def test_backward_velocity_of_line_exact_first_frame_nan_and_gap() -> None:
    """Backward slope of a line is exact; the first frame has no velocity (NaN); the first
    frame after a gap uses the backward difference across the gap."""
    t = np.arange(20) * 0.01
    x = _line(t, np.zeros(3), np.array([0.5, 0.25, -2.0]))
    tr = np.ones((20, 1), dtype=bool)
    tr[5:13, 0] = False
    vel = backward_velocities(t, x, tr)
    assert np.isnan(vel[0]).all() and np.isnan(vel[5:13]).all()
    for f in (1, 4, 13, 19):
        assert_allclose(vel[f, 0], [0.5, 0.25, -2.0], atol=1e-12, err_msg=f"frame {f}")


def test_local_slope_window_bounds() -> None:
    """Only samples inside [t_c - back, t_c + ahead] count: a jump outside is not seen."""
    t = np.arange(10) * 0.01
    x = np.zeros((10, 1, 1))
    x[8:] = 5.0
    s = local_slope(t, x, np.ones((10, 1), dtype=bool), np.array([[4]]), 0.02, 0.02)
    assert s[0, 0, 0] == 0.0
